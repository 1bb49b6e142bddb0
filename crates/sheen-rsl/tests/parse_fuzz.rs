//! Property test: thousands of mutations of real shaders and of the error
//! cases (bytes deleted, duplicated, overwritten, truncated; fragments of
//! preprocessor and RSL syntax inserted) go through the preprocessor and
//! parser. Each must finish quickly without a panic, every span in the tree
//! and in the diagnostics must lie inside its file, and parsing the same
//! bytes twice must give the same result. The generator is a fixed-seed
//! xorshift, so a failure is reproducible from the printed iteration;
//! `SHEEN_FUZZ_ITERATIONS` and `SHEEN_FUZZ_SEED` make longer or other runs.

use sheen_rsl::ast::*;
use sheen_rsl::{parse, CompileOptions, SourceMap, Span};
use std::path::Path;
use std::time::{Duration, Instant};

struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

const FRAGMENTS: &[&str] = &[
    "(",
    ")",
    "{",
    "}",
    "[",
    "]",
    ";",
    ",",
    "\"",
    "'",
    "/*",
    "*/",
    "//",
    "\\\n",
    "\r",
    "\r\n",
    "\n#",
    "#",
    "##",
    "\n#define A(x) x ## x #x\n",
    "\n#define B B B\n",
    "\n#if 1\n",
    "\n#if\n",
    "\n#elif 0\n",
    "\n#else\n",
    "\n#endif\n",
    "\n#include \"cycle_a.h\"\n",
    "\n#include \"broken.h\"\n",
    "\n#include <\n",
    "\n#undef A\n",
    "A(",
    "B",
    "float ",
    "color \"hsv\" ",
    "point ",
    "matrix ",
    "illuminance(",
    "solar()",
    "gather(",
    "else ",
    "if (",
    "for (",
    "while (",
    "break 2;",
    "return ",
    "extern ",
    "output ",
    "uniform ",
    "surface ",
    "class ",
    "->",
    "?",
    ":",
    "=",
    "+=",
    ".",
    "^",
    "1e",
    "0x",
    "1.5f",
    "\u{201c}",
    "\u{a0}",
    "\u{feff}",
    "\0",
    "\u{fffd}",
];

fn mutate(rng: &mut Rng, src: &[u8]) -> Vec<u8> {
    let mut v = src.to_vec();
    for _ in 0..1 + rng.below(4) {
        let at = rng.below(v.len() + 1);
        match rng.below(6) {
            0 => {
                let end = (at + 1 + rng.below(24)).min(v.len());
                v.drain(at.min(end)..end);
            }
            1 | 2 => {
                let f = FRAGMENTS[rng.below(FRAGMENTS.len())].as_bytes();
                v.splice(at..at, f.iter().copied());
            }
            3 => {
                let end = (at + rng.below(40)).min(v.len());
                let piece = v[at..end].to_vec();
                v.splice(at..at, piece);
            }
            4 => {
                if at < v.len() {
                    v[at] = rng.next() as u8;
                }
            }
            _ => v.truncate(at),
        }
    }
    v
}

fn check_span(map: &SourceMap, s: Span, what: &str) {
    let f = map.get(s.file).unwrap_or_else(|| panic!("{what}: unknown file in {s:?}"));
    assert!(s.start <= s.end && s.end as usize <= f.text.len(), "{what}: {s:?} outside {}", f.name);
}

fn check_expr(map: &SourceMap, e: &Expr) {
    check_span(map, e.span, "expr");
    match &e.kind {
        ExprKind::Index { base, index } => {
            check_expr(map, base);
            check_expr(map, index);
        }
        ExprKind::Member { base, .. } => check_expr(map, base),
        ExprKind::MethodCall { base, args, .. } => {
            check_expr(map, base);
            args.iter().for_each(|a| check_expr(map, a));
        }
        ExprKind::Call { args, .. } | ExprKind::Tuple(args) => args.iter().for_each(|a| check_expr(map, a)),
        ExprKind::Unary { operand, .. } | ExprKind::Cast { operand, .. } => check_expr(map, operand),
        ExprKind::Binary { lhs, rhs, .. } => {
            check_expr(map, lhs);
            check_expr(map, rhs);
        }
        ExprKind::Ternary { cond, then, otherwise } => {
            check_expr(map, cond);
            check_expr(map, then);
            check_expr(map, otherwise);
        }
        ExprKind::Assign { target, value, .. } => {
            check_expr(map, target);
            check_expr(map, value);
        }
        ExprKind::Number(_) | ExprKind::Str(_) | ExprKind::Ident(_) | ExprKind::Error => {}
    }
}

fn check_init(map: &SourceMap, i: &Option<Init>) {
    match i {
        Some(Init::Expr(e)) => check_expr(map, e),
        Some(Init::List(v, s)) => {
            check_span(map, *s, "init list");
            v.iter().for_each(|e| check_expr(map, e));
        }
        None => {}
    }
}

fn check_function(map: &SourceMap, f: &FunctionDef) {
    check_span(map, f.span, "function");
    f.params.iter().for_each(|p| check_init(map, &p.default));
    check_block(map, &f.body);
}

fn check_block(map: &SourceMap, b: &Block) {
    check_span(map, b.span, "block");
    b.stmts.iter().for_each(|s| check_stmt(map, s));
}

fn check_stmt(map: &SourceMap, s: &Stmt) {
    check_span(map, s.span, "stmt");
    match &s.kind {
        StmtKind::VarDecl { vars, .. } => vars.iter().for_each(|d| check_init(map, &d.init)),
        StmtKind::Function(f) => check_function(map, f),
        StmtKind::Expr(e) | StmtKind::Return(Some(e)) => check_expr(map, e),
        StmtKind::If { cond, then, otherwise } => {
            check_expr(map, cond);
            check_stmt(map, then);
            otherwise.iter().for_each(|o| check_stmt(map, o));
        }
        StmtKind::While { cond, body } => {
            check_expr(map, cond);
            check_stmt(map, body);
        }
        StmtKind::For { init, cond, step, body } => {
            init.iter().for_each(|i| check_stmt(map, i));
            cond.iter().chain(step).for_each(|e| check_expr(map, e));
            check_stmt(map, body);
        }
        StmtKind::Illuminance { args, body }
        | StmtKind::Illuminate { args, body }
        | StmtKind::Solar { args, body } => {
            args.iter().for_each(|a| check_expr(map, a));
            check_stmt(map, body);
        }
        StmtKind::Gather { args, body, otherwise } => {
            args.iter().for_each(|a| check_expr(map, a));
            check_stmt(map, body);
            otherwise.iter().for_each(|o| check_stmt(map, o));
        }
        StmtKind::Block(b) => check_block(map, b),
        StmtKind::Return(None)
        | StmtKind::Break { .. }
        | StmtKind::Continue { .. }
        | StmtKind::Empty
        | StmtKind::Error => {}
    }
}

#[test]
fn mutated_shaders_never_panic_and_stay_consistent() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    std::env::set_current_dir(root).unwrap();
    let mut seeds = Vec::new();
    for dir in [root.join("../../shaders"), root.join("tests/corpus"), root.join("tests/errors")] {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "sl") {
                seeds.push(std::fs::read(&p).unwrap());
            }
        }
    }
    seeds.sort();
    let opts = CompileOptions { include_dirs: vec!["tests/errors".into()], ..Default::default() };
    let env =
        |name: &str, default: u64| std::env::var(name).ok().and_then(|v| v.parse().ok()).unwrap_or(default);
    let iterations = env("SHEEN_FUZZ_ITERATIONS", 20_000);
    let mut rng = Rng(env("SHEEN_FUZZ_SEED", 0x5eed_1234_abcd_ef01) | 1);
    for iteration in 0..iterations {
        let seed = &seeds[rng.below(seeds.len())];
        let input = mutate(&mut rng, seed);
        let map = SourceMap::new();
        let f = map.add_bytes("fuzz.sl", &input);
        let t = Instant::now();
        let (file, diags) = parse(&map, f, &opts);
        assert!(t.elapsed() < Duration::from_secs(5), "iteration {iteration} took {:?}", t.elapsed());
        for d in &diags.list {
            if let Some((s, _)) = &d.primary {
                check_span(&map, *s, "diagnostic");
            }
            assert!(!d.message.is_empty());
        }
        for item in &file.items {
            match item {
                Item::Shader(s) => {
                    check_span(&map, s.span, "shader");
                    s.params.iter().for_each(|p| check_init(&map, &p.default));
                    check_block(&map, &s.body);
                }
                Item::Function(fd) => check_function(&map, fd),
                Item::Class(c) => {
                    check_span(&map, c.span, "class");
                    c.params.iter().for_each(|p| check_init(&map, &p.default));
                    c.methods.iter().for_each(|m| check_function(&map, &m.def));
                }
                Item::Error(s) => check_span(&map, *s, "item"),
            }
        }
        if iteration % 10 == 0 {
            let map2 = SourceMap::new();
            let f2 = map2.add_bytes("fuzz.sl", &input);
            let (file2, diags2) = parse(&map2, f2, &opts);
            assert_eq!(file2, file, "iteration {iteration}: not deterministic");
            assert_eq!(diags2.render(&map2), diags.render(&map), "iteration {iteration}");
        }
    }
}
