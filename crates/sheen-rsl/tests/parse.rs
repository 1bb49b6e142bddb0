//! The front end on real shaders and on each construct: the tree it builds
//! (expressions as S-expressions, so precedence reads at a glance), the
//! preprocessor's features, and that positions stay those of the original
//! files.

use sheen_rsl::ast::*;
use sheen_rsl::{parse, CompileOptions, Diagnostics, SourceMap, Span};
use std::path::{Path, PathBuf};

// ---- helpers ---------------------------------------------------------------

fn parse_with(name: &str, src: &str, opts: &CompileOptions) -> (File, Diagnostics, SourceMap) {
    let map = SourceMap::new();
    let f = map.add(name, src);
    let (file, diags) = parse(&map, f, opts);
    (file, diags, map)
}

/// Parses `src`, which must give no diagnostics.
fn parse_ok(src: &str) -> File {
    let (file, diags, map) = parse_with("test.sl", src, &CompileOptions::default());
    assert!(diags.is_empty(), "unexpected diagnostics:\n{}", diags.render(&map));
    file
}

fn shader(file: &File) -> &ShaderDef {
    match file.items.iter().find_map(|i| if let Item::Shader(s) = i { Some(s) } else { None }) {
        Some(s) => s,
        None => panic!("no shader in {file:?}"),
    }
}

/// The statements of `surface s() { BODY }`.
fn body(src: &str) -> Vec<Stmt> {
    shader(&parse_ok(&format!("surface s()\n{{\n{src}\n}}\n"))).body.stmts.clone()
}

/// An expression as an S-expression.
fn sx(e: &Expr) -> String {
    match &e.kind {
        ExprKind::Number(n) => format!("{n}"),
        ExprKind::Str(s) => format!("{s:?}"),
        ExprKind::Ident(n) => n.clone(),
        ExprKind::Index { base, index } => format!("{}[{}]", sx(base), sx(index)),
        ExprKind::Member { base, member } => format!("{}->{}", sx(base), member.name),
        ExprKind::MethodCall { base, method, args } => {
            format!("{}->{}({})", sx(base), method.name, args.iter().map(sx).collect::<Vec<_>>().join(", "))
        }
        ExprKind::Call { name, args } => {
            format!("{}({})", name.name, args.iter().map(sx).collect::<Vec<_>>().join(", "))
        }
        ExprKind::Unary { op, operand } => {
            let op = match op {
                UnaryOp::Neg => "neg",
                UnaryOp::Not => "!",
                UnaryOp::Plus => "plus",
            };
            format!("({op} {})", sx(operand))
        }
        ExprKind::Binary { op, lhs, rhs } => format!("({} {} {})", op.symbol(), sx(lhs), sx(rhs)),
        ExprKind::Ternary { cond, then, otherwise } => {
            format!("(? {} {} {})", sx(cond), sx(then), sx(otherwise))
        }
        ExprKind::Assign { op, target, value } => {
            let op = match op {
                AssignOp::Assign => "=",
                AssignOp::Add => "+=",
                AssignOp::Sub => "-=",
                AssignOp::Mul => "*=",
                AssignOp::Div => "/=",
            };
            format!("({op} {} {})", sx(target), sx(value))
        }
        ExprKind::Cast { ty, space, operand } => match space {
            Some((s, _)) => format!("({} {s:?} {})", ty.name(), sx(operand)),
            None => format!("({} {})", ty.name(), sx(operand)),
        },
        ExprKind::Tuple(items) => format!("(tuple {})", items.iter().map(sx).collect::<Vec<_>>().join(" ")),
        ExprKind::Error => "ERROR".into(),
    }
}

fn stmt_expr(s: &Stmt) -> &Expr {
    match &s.kind {
        StmtKind::Expr(e) => e,
        other => panic!("not an expression statement: {other:?}"),
    }
}

/// The expression `src` as an S-expression (parsed as `x = src;`).
fn ex(src: &str) -> String {
    let stmts = body(&format!("x = {src};"));
    match &stmt_expr(&stmts[0]).kind {
        ExprKind::Assign { value, .. } => sx(value),
        other => panic!("{other:?}"),
    }
}

fn text(map: &SourceMap, span: Span) -> String {
    map.get(span.file).unwrap().text[span.range()].to_string()
}

fn line_of(map: &SourceMap, span: Span) -> (String, usize) {
    let f = map.get(span.file).unwrap();
    (f.name.clone(), f.line_col(span.start as usize).0)
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sheen-rsl-parse-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(path: &Path, text: &str) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, text).unwrap();
}

// ---- real shaders ---------------------------------------------------------------

#[test]
fn every_standard_and_benchmark_shader_parses_without_diagnostics() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    for dir in [root.join("../../shaders"), root.join("tests/corpus")] {
        for e in std::fs::read_dir(&dir).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "sl") {
                files.push(p);
            }
        }
    }
    files.sort();
    assert!(files.len() >= 11, "{files:?}");
    for p in files {
        let map = SourceMap::new();
        let f = map.add(p.display().to_string(), std::fs::read_to_string(&p).unwrap());
        let (file, diags) = parse(&map, f, &CompileOptions::default());
        assert!(diags.is_empty(), "{}:\n{}", p.display(), diags.render(&map));
        // An RSL 2.0 class (checked by compile.rs) is not a shader item.
        if file.items.iter().any(|i| matches!(i, Item::Class(_))) {
            continue;
        }
        let s = shader(&file);
        assert_eq!(s.name.name, p.file_stem().unwrap().to_str().unwrap());
        assert!(!s.body.stmts.is_empty());
    }
}

// ---- expressions ---------------------------------------------------------------

#[test]
fn precedence_follows_the_reference_table() {
    assert_eq!(ex("a * b . c"), "(* a (. b c))");
    assert_eq!(ex("a . b * c"), "(* (. a b) c)");
    assert_eq!(ex("a + b ^ c * d"), "(+ a (^ b (* c d)))");
    assert_eq!(ex("a ^ b + c"), "(+ (^ a b) c)");
    assert_eq!(ex("a - b - c"), "(- (- a b) c)");
    assert_eq!(ex("a / b * c"), "(* (/ a b) c)");
    assert_eq!(ex("a < b == c >= d"), "(== (< a b) (>= c d))");
    assert_eq!(ex("a || b && c != d"), "(|| a (&& b (!= c d)))");
    assert_eq!(ex("a + b < c * d"), "(< (+ a b) (* c d))");
}

#[test]
fn unary_operators_and_casts_bind_to_the_next_unary_expression() {
    assert_eq!(ex("-a . b"), "(. (neg a) b)");
    assert_eq!(ex("-a * b"), "(* (neg a) b)");
    assert_eq!(ex("!a && b"), "(&& (! a) b)");
    assert_eq!(ex("+a - -b"), "(- (plus a) (neg b))");
    assert_eq!(ex("float noise(P) * 2"), "(* (float noise(P)) 2)");
    assert_eq!(ex("color noise(P)"), "(color noise(P))");
    assert_eq!(ex("- float a"), "(neg (float a))");
}

#[test]
fn ternary_is_right_associative_and_below_logic() {
    assert_eq!(ex("a ? b : c ? d : e"), "(? a b (? c d e))");
    assert_eq!(ex("a || b ? c + 1 : d"), "(? (|| a b) (+ c 1) d)");
    assert_eq!(ex("a ? b = 1 : c"), "(? a (= b 1) c)");
}

#[test]
fn an_assignment_in_a_condition_is_an_expression_not_an_error() {
    let stmts = body("if (a = b) x = 1;\nwhile ((c = f(c)) > 0) ;");
    let StmtKind::If { cond, .. } = &stmts[0].kind else { panic!() };
    assert_eq!(sx(cond), "(= a b)");
    let StmtKind::While { cond, .. } = &stmts[1].kind else { panic!() };
    assert_eq!(sx(cond), "(> (= c f(c)) 0)");
}

#[test]
fn assignments_chain_to_the_right_and_compound_forms_are_kept() {
    let stmts = body("x = y = z;\nx += 1; x -= 2; x *= 3; x /= a[1];\ny = a ? b : c;");
    let all: Vec<String> = stmts.iter().map(|s| sx(stmt_expr(s))).collect();
    assert_eq!(all, ["(= x (= y z))", "(+= x 1)", "(-= x 2)", "(*= x 3)", "(/= x a[1])", "(= y (? a b c))"]);
}

#[test]
fn space_casts_and_constructors() {
    assert_eq!(ex("point \"world\" (0, 0, 1)"), "(point \"world\" (tuple 0 0 1))");
    assert_eq!(ex("color \"hsv\" (h, s, v)"), "(color \"hsv\" (tuple h s v))");
    assert_eq!(ex("matrix \"shader\" 1"), "(matrix \"shader\" 1)");
    assert_eq!(ex("vector \"shader\" P"), "(vector \"shader\" P)");
    assert_eq!(ex("normal (0, 1, 0)"), "(normal (tuple 0 1 0))");
    assert_eq!(ex("color (1, 0, 0) * 2"), "(* (color (tuple 1 0 0)) 2)");
    // A string after `float` is its operand, not a space.
    assert_eq!(ex("string \"a\""), "(string \"a\")");
}

#[test]
fn tuples_and_parentheses() {
    assert_eq!(ex("(a)"), "a");
    assert_eq!(ex("((a + b)) * c"), "(* (+ a b) c)");
    assert_eq!(ex("(1, 2, 3)"), "(tuple 1 2 3)");
    let sixteen = (1..=16).map(|i| i.to_string()).collect::<Vec<_>>();
    let m = ex(&format!("matrix ({})", sixteen.join(", ")));
    assert_eq!(m, format!("(matrix (tuple {}))", sixteen.join(" ")));
}

#[test]
fn texture_channel_select_and_keyword_named_builtins_are_calls() {
    assert_eq!(ex("float texture(\"map\"[1], s, t)"), "(float texture(\"map\"[1], s, t))");
    assert_eq!(ex("color texture(name[2])"), "(color texture(name[2]))");
    assert_eq!(ex("shadow(map, Ps, \"samples\", 16)"), "shadow(map, Ps, \"samples\", 16)");
    let names = [
        "texture",
        "environment",
        "shadow",
        "bump",
        "occlusion",
        "textureinfo",
        "atmosphere",
        "displacement",
        "lightsource",
        "surface",
        "incident",
        "opposite",
        "attribute",
        "option",
        "rendererinfo",
    ];
    for n in names {
        assert_eq!(ex(&format!("{n}(\"a\", v)")), format!("{n}(\"a\", v)"));
    }
    // As statements too (message passing with an output argument).
    let stmts = body("surface(\"Kd\", kd);\ndisplacement(\"amp\", a);");
    assert_eq!(sx(stmt_expr(&stmts[0])), "surface(\"Kd\", kd)");
    assert_eq!(sx(stmt_expr(&stmts[1])), "displacement(\"amp\", a)");
}

#[test]
fn literals() {
    assert_eq!(ex("1."), "1");
    assert_eq!(ex(".5"), "0.5");
    assert_eq!(ex("1.5e-3"), "0.0015");
    assert_eq!(ex("2E4"), "20000");
    assert_eq!(ex("2.5f + 3L"), "(+ 2.5 3)");
    assert_eq!(ex("0x1F"), "31");
    assert_eq!(ex("\"a\" \"b\"\n  \"c\""), "\"abc\"");
    let stmts = body(r#"x = "tab\there \"q\" back\\slash \101\n";"#);
    match &stmt_expr(&stmts[0]).kind {
        ExprKind::Assign { value, .. } => {
            assert_eq!(value.kind, ExprKind::Str("tab\there \"q\" back\\slash A\n".into()))
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn spans_cover_the_text_of_each_node() {
    let src = "surface s()\n{\n    Ci = (Cs + 1) * max(0, N . L);\n    float a[3] = {1, 2, 3}, b;\n}\n";
    let (file, diags, map) = parse_with("t.sl", src, &CompileOptions::default());
    assert!(diags.is_empty());
    let s = shader(&file);
    assert_eq!(text(&map, s.span), src.trim_end());
    assert_eq!(text(&map, s.body.stmts[0].span), "Ci = (Cs + 1) * max(0, N . L);");
    let ExprKind::Assign { value, .. } = &stmt_expr(&s.body.stmts[0]).kind else { panic!() };
    assert_eq!(text(&map, value.span), "(Cs + 1) * max(0, N . L)");
    let ExprKind::Binary { lhs, rhs, .. } = &value.kind else { panic!() };
    assert_eq!(text(&map, lhs.span), "(Cs + 1)");
    assert_eq!(text(&map, rhs.span), "max(0, N . L)");
    let StmtKind::VarDecl { ty, vars, .. } = &s.body.stmts[1].kind else { panic!() };
    assert_eq!(text(&map, ty.span), "float");
    assert_eq!(text(&map, vars[0].span), "a[3] = {1, 2, 3}");
    assert_eq!(text(&map, vars[1].span), "b");
    assert_eq!(text(&map, s.body.stmts[1].span), "float a[3] = {1, 2, 3}, b;");
}

// ---- items and statements ---------------------------------------------------------

#[test]
fn shader_kinds() {
    let src = "surface a() {}\ndisplacement b() {}\nlight c() {}\nvolume d() {}\nimager e() {}\n\
               transformation f() {}\natmosphere g() {}\n";
    let kinds: Vec<(ShaderKind, String)> = parse_ok(src)
        .items
        .iter()
        .map(|i| match i {
            Item::Shader(s) => (s.kind, s.name.name.clone()),
            other => panic!("{other:?}"),
        })
        .collect();
    use ShaderKind::*;
    let expected = [Surface, Displacement, Light, Volume, Imager, Transformation, Volume];
    assert_eq!(kinds.iter().map(|k| k.0).collect::<Vec<_>>(), expected);
    assert_eq!(kinds[6].1, "g");
}

#[test]
fn formal_groups_with_qualifiers_arrays_and_defaults() {
    let file = parse_ok(
        "surface s(float Ka = 1, Kd = 0.5; output varying color Ct = 0;\n\
         uniform string map = \"\"; float w[3] = {1, 2, 3}; point p[] = {(0,0,0)};\n\
         float nodefault; color c = 1, float f = 2;)\n{}\n",
    );
    let p = &shader(&file).params;
    let names: Vec<&str> = p.iter().map(|f| f.name.name.as_str()).collect();
    assert_eq!(names, ["Ka", "Kd", "Ct", "map", "w", "p", "nodefault", "c", "f"]);
    assert!(p[2].output && !p[0].output && !p[3].output);
    assert_eq!(p[2].ty.detail, Some(Detail::Varying));
    assert_eq!(p[2].ty.ty, BaseType::Color);
    assert_eq!(p[3].ty.detail, Some(Detail::Uniform));
    assert_eq!(p[1].ty.ty, BaseType::Float);
    assert!(matches!(p[4].array, Some(ArraySize::Fixed(3, _))));
    assert!(matches!(&p[4].default, Some(Init::List(v, _)) if v.len() == 3));
    assert!(matches!(p[5].array, Some(ArraySize::Open(_))));
    assert!(p[6].default.is_none());
    assert!(matches!(&p[1].default, Some(Init::Expr(e)) if e.kind == ExprKind::Number(0.5)));
    // PRMan's `,` between groups that start with a type.
    assert_eq!((p[7].ty.ty, p[8].ty.ty), (BaseType::Color, BaseType::Float));
}

#[test]
fn functions_at_file_scope_and_nested_with_or_without_return_type() {
    let file = parse_ok(
        "float biasFunc(float t; float a;) { return pow(t, -(log(a) / log(2))); }\n\
         helper(output float x) { x = 1; }\n\
         void nothing() { return; }\n\
         surface s()\n{\n    color local(color c) { return c * 2; }\n    bump(float k; output point q) { q += k; }\n    Ci = local(Cs);\n}\n",
    );
    let funcs: Vec<&FunctionDef> =
        file.items.iter().filter_map(|i| if let Item::Function(f) = i { Some(f) } else { None }).collect();
    assert_eq!(funcs.len(), 3);
    assert_eq!(funcs[0].ret.as_ref().map(|t| t.ty), Some(BaseType::Float));
    assert_eq!(funcs[0].params.len(), 2);
    assert!(funcs[1].ret.is_none());
    assert!(funcs[1].params[0].output);
    assert_eq!(funcs[2].ret.as_ref().map(|t| t.ty), Some(BaseType::Void));
    assert!(matches!(funcs[2].body.stmts[0].kind, StmtKind::Return(None)));
    let stmts = &shader(&file).body.stmts;
    let StmtKind::Function(local) = &stmts[0].kind else { panic!("{:?}", stmts[0]) };
    assert_eq!(
        (local.name.name.as_str(), local.ret.as_ref().map(|t| t.ty)),
        ("local", Some(BaseType::Color))
    );
    let StmtKind::Function(b) = &stmts[1].kind else { panic!("{:?}", stmts[1]) };
    assert!(b.ret.is_none() && b.params[1].output);
    assert_eq!(sx(stmt_expr(&stmts[2])), "(= Ci local(Cs))");
}

#[test]
fn declarations_loops_and_jumps() {
    let stmts = body(
        "extern point P;\nuniform float i = 0, j;\nvarying color c[2];\n\
         for (float k = 0; k < 3; k += 1) { if (k > 1) break 2; else continue; }\n\
         for (;;) break;\nwhile (i < 10) i += 1;\n;\nreturn;\n",
    );
    let StmtKind::VarDecl { is_extern: true, ty, vars } = &stmts[0].kind else { panic!("{:?}", stmts[0]) };
    assert_eq!((ty.ty, vars[0].name.name.as_str()), (BaseType::Point, "P"));
    let StmtKind::VarDecl { is_extern: false, ty, vars } = &stmts[1].kind else { panic!() };
    assert_eq!(ty.detail, Some(Detail::Uniform));
    assert_eq!(vars.len(), 2);
    assert!(vars[1].init.is_none());
    let StmtKind::VarDecl { ty, vars, .. } = &stmts[2].kind else { panic!() };
    assert_eq!(ty.detail, Some(Detail::Varying));
    assert!(matches!(vars[0].array, Some(ArraySize::Fixed(2, _))));
    let StmtKind::For { init: Some(init), cond: Some(cond), step: Some(step), body } = &stmts[3].kind else {
        panic!("{:?}", stmts[3])
    };
    assert!(matches!(&init.kind, StmtKind::VarDecl { vars, .. } if vars[0].name.name == "k"));
    assert_eq!((sx(cond), sx(step)), ("(< k 3)".into(), "(+= k 1)".into()));
    let StmtKind::Block(b) = &body.kind else { panic!() };
    let StmtKind::If { then, otherwise: Some(otherwise), .. } = &b.stmts[0].kind else { panic!() };
    assert_eq!(then.kind, StmtKind::Break { levels: Some(2) });
    assert_eq!(otherwise.kind, StmtKind::Continue { levels: None });
    assert!(matches!(&stmts[4].kind, StmtKind::For { init: None, cond: None, step: None, .. }));
    assert!(matches!(&stmts[5].kind, StmtKind::While { .. }));
    assert_eq!(stmts[6].kind, StmtKind::Empty);
    assert_eq!(stmts[7].kind, StmtKind::Return(None));
}

#[test]
fn lighting_constructs_keep_their_arguments_as_written() {
    let stmts = body(
        "illuminance(P) C += Cl;\nilluminance(\"-rim\", P, N, PI/2) { C += Cl; }\n\
         illuminate(from, A, angle) Cl = 1;\nsolar() Cl = 1;\nsolar(D, 0) Cl = 1;\n\
         gather(\"illuminance\", P, R, 0, 4, \"surface:Ci\", hit) C += hit; else C += 1;\n",
    );
    let args = |s: &Stmt| -> Vec<String> {
        match &s.kind {
            StmtKind::Illuminance { args, .. }
            | StmtKind::Illuminate { args, .. }
            | StmtKind::Solar { args, .. }
            | StmtKind::Gather { args, .. } => args.iter().map(sx).collect(),
            other => panic!("{other:?}"),
        }
    };
    assert_eq!(args(&stmts[0]), ["P"]);
    assert_eq!(args(&stmts[1]), ["\"-rim\"", "P", "N", "(/ PI 2)"]);
    assert!(matches!(stmts[2].kind, StmtKind::Illuminate { .. }));
    assert_eq!(args(&stmts[2]).len(), 3);
    assert!(args(&stmts[3]).is_empty());
    assert_eq!(args(&stmts[4]), ["D", "0"]);
    let StmtKind::Gather { args, otherwise: Some(_), .. } = &stmts[5].kind else { panic!() };
    assert_eq!(args.len(), 7);
}

#[test]
fn the_corrected_seed_listings_parse_cleanly() {
    let file = parse_ok(
        "float biasFunc(float t;float a;)\n{\n    return pow(t,-(log(a)/log(2)));\n}\n\
         color bdiff (float bias;)\n{\n    color C = 0;\n    extern point P;\n    extern normal N;\n\
         illuminance (P, N, PI/2)\n        {\n        extern vector L;\n        vector Ln = normalize(L);\n\
         float cos_theta_i = Ln.N;\n        C += biasFunc(cos_theta_i,bias);\n    }\n    return C;\n}\n",
    );
    assert_eq!(file.items.len(), 2);
}

// ---- error recovery shape --------------------------------------------------------

#[test]
fn a_cut_off_line_becomes_two_statements() {
    let src = "surface s()\n{\n    float Kr = eta + (1-eta)*\n    Kr = 2*f(Kr);\n    Ci = Kr;\n}\n";
    let (file, diags, map) = parse_with("t.sl", src, &CompileOptions::default());
    assert_eq!(diags.error_count(), 1, "{}", diags.render(&map));
    let stmts = &shader(&file).body.stmts;
    assert_eq!(stmts.len(), 3);
    let StmtKind::VarDecl { vars, .. } = &stmts[0].kind else { panic!() };
    let Some(Init::Expr(init)) = &vars[0].init else { panic!() };
    assert_eq!(sx(init), "(+ eta (* (- 1 eta) ERROR))");
    assert_eq!(text(&map, stmts[0].span), "float Kr = eta + (1-eta)*");
    assert_eq!(sx(stmt_expr(&stmts[1])), "(= Kr (* 2 f(Kr)))");
    assert_eq!(text(&map, stmts[1].span), "Kr = 2*f(Kr);");
}

#[test]
fn a_parenthesis_opening_a_body_is_read_as_a_block() {
    let src = "surface s()\n{\n    illuminance (P)\n    (\n        float a = 1;\n        Ci += a;\n    }\n    Oi = Os;\n}\n";
    let (file, diags, map) = parse_with("t.sl", src, &CompileOptions::default());
    assert_eq!(diags.error_count(), 1, "{}", diags.render(&map));
    let stmts = &shader(&file).body.stmts;
    assert_eq!(stmts.len(), 2);
    let StmtKind::Illuminance { body, .. } = &stmts[0].kind else { panic!() };
    let StmtKind::Block(b) = &body.kind else { panic!() };
    assert_eq!(b.stmts.len(), 2);
}

#[test]
fn a_missing_semicolon_before_a_new_line_keeps_the_next_statement() {
    let src = "surface s()\n{\n    float a = 1\n    Ci = a;\n}\n";
    let (file, diags, _) = parse_with("t.sl", src, &CompileOptions::default());
    assert_eq!(diags.error_count(), 1);
    let stmts = &shader(&file).body.stmts;
    assert_eq!(sx(stmt_expr(&stmts[1])), "(= Ci a)");
}

// ---- preprocessor ----------------------------------------------------------------

#[test]
fn object_and_function_macros() {
    let stmts = body(
        "#define KD 0.5\n#define SQR(x) ((x) * (x))\n#define MIX(a, b, t) ((a) * (1 - (t)) + (b) * (t))\n\
         #define EMPTY()  42\n#define F(x) x\n\
         x = KD;\nx = SQR(a + 1);\nx = SQR(SQR(a));\nx = MIX(0, f(1, 2), u);\nx = EMPTY();\nx = F;\nx = F (b);\n",
    );
    let v: Vec<String> = stmts.iter().map(|s| sx(stmt_expr(s))).collect();
    assert_eq!(
        v,
        [
            "(= x 0.5)",
            "(= x (* (+ a 1) (+ a 1)))",
            "(= x (* (* a a) (* a a)))",
            "(= x (+ (* 0 (- 1 u)) (* f(1, 2) u)))",
            "(= x 42)",
            "(= x F)",
            "(= x b)",
        ]
    );
}

#[test]
fn stringizing_and_pasting() {
    let stmts = body(
        "#define STR(x) #x\n#define GLUE(a, b) a ## b\n#define PARAM(n) Param_ ## n\n\
         s = STR(a + \"b\\n\");\nx = GLUE(K, d);\nx = GLUE(1, 2);\nx = PARAM(3);\nx = GLUE(, y);\nx GLUE(+, =) 1;\n",
    );
    let v: Vec<String> = stmts.iter().map(|s| sx(stmt_expr(s))).collect();
    assert_eq!(
        v,
        ["(= s \"a + \\\"b\\\\n\\\"\")", "(= x Kd)", "(= x 12)", "(= x Param_3)", "(= x y)", "(+= x 1)"]
    );
}

#[test]
fn undef_and_redefinition() {
    let stmts = body("#define X 1\nx = X;\n#undef X\nx = X;\n#define X 2\nx = X;\n");
    let v: Vec<String> = stmts.iter().map(|s| sx(stmt_expr(s))).collect();
    assert_eq!(v, ["(= x 1)", "(= x X)", "(= x 2)"]);
}

#[test]
fn recursive_macros_expand_once() {
    let stmts = body(
        "#define X X + 1\n#define A B\n#define B A\n#define f(y) f(y) * 2\nx = X;\nx = A;\nx = f(f(3));\n",
    );
    let v: Vec<String> = stmts.iter().map(|s| sx(stmt_expr(s))).collect();
    assert_eq!(v, ["(= x (+ X 1))", "(= x A)", "(= x (* f((* f(3) 2)) 2))"]);
}

/// The name of the one shader the file defines.
fn chosen(src: &str, opts: &CompileOptions) -> String {
    let (file, diags, map) = parse_with("t.sl", src, opts);
    assert!(diags.is_empty(), "{}", diags.render(&map));
    assert_eq!(file.items.len(), 1, "{file:?}");
    shader(&file).name.name.clone()
}

#[test]
fn conditionals_with_c_expressions() {
    let o = CompileOptions::default();
    let pick = |cond: &str| {
        chosen(&format!("#if {cond}\nsurface yes() {{}}\n#else\nsurface no() {{}}\n#endif\n"), &o)
    };
    assert_eq!(pick("2 * 3 + 1 == 7"), "yes");
    assert_eq!(pick("(10 % 4) == 2 && (1 << 3) == 8 && (6 & 3) == 2 && (4 | 1) == 5 && (5 ^ 1) == 4"), "yes");
    assert_eq!(pick("1.5 > 1 && 7 / 2 == 3 && 7.0 / 2 == 3.5"), "yes");
    assert_eq!(pick("-1 < 0 && ~0 == -1 && !0"), "yes");
    assert_eq!(pick("0 ? 1 : 2 == 2"), "yes");
    assert_eq!(pick("0 && 1 / 0"), "no");
    assert_eq!(pick("UNDEFINED_NAME"), "no");
    assert_eq!(pick("0x10 == 16"), "yes");
    assert_eq!(pick("SHEEN == 1"), "yes");
    assert_eq!(pick("defined(SHEEN) && defined SHEEN && !defined(PRMAN)"), "yes");
}

#[test]
fn ifdef_ifndef_elif_and_nesting() {
    let o = CompileOptions::default();
    let src = "#define B 2\n#ifdef A\nsurface a() {}\n#elif B == 1\nsurface b1() {}\n#elif B == 2\n\
               #ifndef C\nsurface b2() {}\n#else\nsurface c() {}\n#endif\n#else\nsurface z() {}\n#endif\n";
    assert_eq!(chosen(src, &o), "b2");
    // Skipped groups may hold anything, even unknown directives and bad conditions.
    let src = "#if 0\n#frobnicate\n#if garbage (((\n@@@ \"unclosed\n#endif\n#else\nsurface ok() {}\n#endif\n";
    assert_eq!(chosen(src, &o), "ok");
}

#[test]
fn command_line_defines() {
    let o = CompileOptions {
        defines: vec![
            ("FANCY".into(), "1".into()),
            ("KD".into(), "0.25".into()),
            ("SQ(x)".into(), "x*x".into()),
        ],
        ..Default::default()
    };
    let src = "#ifdef FANCY\nsurface fancy() { x = KD; y = SQ(3); }\n#endif\n";
    let (file, diags, map) = parse_with("t.sl", src, &o);
    assert!(diags.is_empty(), "{}", diags.render(&map));
    let s = shader(&file);
    assert_eq!(s.name.name, "fancy");
    assert_eq!(sx(stmt_expr(&s.body.stmts[0])), "(= x 0.25)");
    assert_eq!(sx(stmt_expr(&s.body.stmts[1])), "(= y (* 3 3))");
}

#[test]
fn includes_search_the_including_directory_then_the_include_dirs_in_order() {
    let d = temp_dir("search");
    write(&d.join("src/lib/common.h"), "#define WHO local\n#include \"sub.h\"\n");
    write(&d.join("src/lib/sub.h"), "#define SUB from_lib_dir\n");
    write(&d.join("inc1/common.h"), "#define WHO inc1\n");
    write(&d.join("inc1/only.h"), "#define ONLY inc1\n");
    write(&d.join("inc2/only.h"), "#define ONLY inc2\n");
    write(&d.join("inc2/angle.h"), "#define ANGLE inc2\n");
    let root = d.join("src/lib/main.sl");
    let src = "#include \"common.h\"\n#include \"only.h\"\n#include <angle.h>\nsurface s() { a = WHO; b = SUB; c = ONLY; e = ANGLE; }\n";
    write(&root, src);
    let opts = CompileOptions { include_dirs: vec![d.join("inc1"), d.join("inc2")], ..Default::default() };
    let (file, diags, map) = parse_with(&root.display().to_string(), src, &opts);
    assert!(diags.is_empty(), "{}", diags.render(&map));
    let v: Vec<String> = shader(&file).body.stmts.iter().map(|s| sx(stmt_expr(s))).collect();
    assert_eq!(v, ["(= a local)", "(= b from_lib_dir)", "(= c inc1)", "(= e inc2)"]);
}

#[test]
fn a_missing_include_names_the_places_searched() {
    let d = temp_dir("missing");
    let root = d.join("main.sl");
    let src = "#include <nowhere.h>\nsurface s() {}\n";
    let opts = CompileOptions { include_dirs: vec![d.join("inc")], ..Default::default() };
    let (file, diags, map) = parse_with(&root.display().to_string(), src, &opts);
    assert_eq!(diags.error_count(), 1);
    let d0 = &diags.list[0];
    assert_eq!(d0.message, "cannot find the include file `nowhere.h`");
    assert_eq!(
        d0.notes,
        [format!("looked in `{}`, `{}`, Sheen's standard headers", d.display(), d.join("inc").display())]
    );
    assert_eq!(text(&map, d0.primary.as_ref().unwrap().0), "<nowhere.h>");
    assert_eq!(shader(&file).name.name, "s");
}

#[test]
fn positions_after_includes_and_macros_are_in_the_original_files() {
    let d = temp_dir("positions");
    write(&d.join("lib.h"), "// a header\nfloat gain(float x)\n{\n    return x * 2;\n}\n");
    let root = d.join("main.sl");
    let src = "#include \"lib.h\"\n#define TWICE(v) gain(v)\n\nsurface s()\n{\n    Ci = TWICE(Cs);\n    Oi = Os;\n}\n";
    let (file, diags, map) = parse_with(&root.display().to_string(), src, &CompileOptions::default());
    assert!(diags.is_empty(), "{}", diags.render(&map));
    let Item::Function(f) = &file.items[0] else { panic!() };
    let (name, line) = line_of(&map, f.name.span);
    assert!(name.ends_with("lib.h"), "{name}");
    assert_eq!(line, 2);
    assert_eq!(line_of(&map, f.body.stmts[0].span).1, 4);
    let s = shader(&file);
    assert_eq!(line_of(&map, s.name.span), (root.display().to_string(), 4));
    // The macro's tokens point at the invocation; the argument at itself.
    let ExprKind::Assign { value, .. } = &stmt_expr(&s.body.stmts[0]).kind else { panic!() };
    assert_eq!(text(&map, value.span), "TWICE(Cs)");
    let ExprKind::Call { args, .. } = &value.kind else { panic!() };
    assert_eq!(text(&map, args[0].span), "Cs");
    assert_eq!(line_of(&map, s.body.stmts[1].span).1, 7);
}

#[test]
fn an_error_in_a_macro_expansion_points_at_the_invocation_and_names_the_macro() {
    let src = "#define BAD (1 + )\nsurface s()\n{\n    Ci = BAD;\n}\n";
    let (_, diags, map) = parse_with("m.sl", src, &CompileOptions::default());
    assert_eq!(diags.error_count(), 1, "{}", diags.render(&map));
    let d = &diags.list[0];
    assert_eq!(text(&map, d.primary.as_ref().unwrap().0), "BAD");
    assert_eq!(line_of(&map, d.primary.as_ref().unwrap().0).1, 4);
    assert_eq!(d.notes, ["this code comes from the macro `BAD` (defined at m.sl:1:9)"]);
}

#[test]
fn line_continuations_crlf_and_bare_cr() {
    let stmts = body("#define LONG 1 + \\\n    2 + \\\r\n    3\nx = LONG;\ny = 4 \\\n + 5;");
    let v: Vec<String> = stmts.iter().map(|s| sx(stmt_expr(s))).collect();
    assert_eq!(v, ["(= x (+ (+ 1 2) 3))", "(= y (+ 4 5))"]);
    for eol in ["\r\n", "\r"] {
        let src = ["#define K 2", "surface s()", "{", "    Ci = K;", "    Oi = Os", "}", ""].join(eol);
        let (file, diags, map) = parse_with("e.sl", &src, &CompileOptions::default());
        assert_eq!(shader(&file).body.stmts.len(), 2);
        // The forgotten `;` is reported at the end of line 5, not elsewhere.
        assert_eq!(diags.error_count(), 1);
        assert_eq!(map.location(diags.list[0].primary.as_ref().unwrap().0), "e.sl:5:12");
    }
}

#[test]
fn line_pragma_error_and_warning_directives() {
    let src = "#pragma annotation \"x\" \"y\"\n#line 100 \"other.sl\"\n# 7 \"gcc-style.sl\"\n\
               #warning old shader\nsurface s()\n{\n    Ci = 1 +;\n}\n";
    let (_, diags, map) = parse_with("l.sl", src, &CompileOptions::default());
    let msgs: Vec<(&str, String)> = diags
        .list
        .iter()
        .map(|d| (d.message.as_str(), map.location(d.primary.as_ref().unwrap().0)))
        .collect();
    // `#line` does not move positions: they stay those of the real file.
    assert_eq!(
        msgs,
        [("old shader", "l.sl:4:1".into()), ("expected an expression, found `;`", "l.sl:7:13".into())]
    );
    assert!(!diags.list[0].is_error());
    let (_, diags, _) =
        parse_with("e.sl", "#error  stop here  \nsurface s() {}\n", &CompileOptions::default());
    assert_eq!(diags.list.len(), 1);
    assert!(diags.list[0].is_error());
    assert_eq!(diags.list[0].message, "stop here");
}

/// Idioms of published shaders, all in one file: macro libraries in the
/// style of rmannotes, `uniform` formals, message passing, space casts in
/// arguments, categories, arrays, multi-line macro calls, CRLF line ends.
const IDIOMS: &str = r#"/** idioms.sl -- constructs seen in real shader libraries **/
#pragma annotation "gadgettype" "floatslider"
#ifndef PI
#define PI 3.14159265
#endif
#define pulse(a,b,fuzz,x) (smoothstep((a)-(fuzz),(a),(x)) - \
                           smoothstep((b)-(fuzz),(b),(x)))
#define repeat(x,freq)    (mod((x) * (freq), 1.0))
#define MINFILTERWIDTH 1.0e-6
#define filterwidth(x)  max(abs(Du(x)*du) + abs(Dv(x)*dv), MINFILTERWIDTH)

float fBm(point p; uniform float octaves, lacunarity, gain)
{
    varying float sum = 0, amp = 1;
    varying point pp = p;
    uniform float i;
    for (i = 0; i < octaves; i += 1) {
        sum += amp * snoise(pp);
        amp *= gain; pp *= lacunarity;
    }
    return sum;
}

void accumulate(output color total; color c) { total += c; }

surface idioms(float Ka = 1, Kd = .5, Ks = .5, roughness = .1;
               color specularcolor = color "rgb" (1, 1, 1);
               string texturename = "", mapname = "";
               uniform float sides[4] = {1, 2, 3, 4};
               output varying float __nondiffuse = 0;
               float freq = 4, fuzz = 0.025)
{
    extern float du, dv;
    normal Nf = faceforward (normalize(N), I);
    vector V = -normalize(I);
    point PP = transform ("shader", P);
    color Ct = Cs, C = 0;
    float ss = repeat(s, freq), tt = repeat(t, freq);
    float fw = filterwidth(ss);
    float mask = pulse(0.35, 0.65, fuzz + fw, ss) *
                 pulse(0.35, 0.65, fuzz, tt);
    if (texturename != "")
        Ct = color texture (texturename[0], s, t, "blur", 0.01, "filter", "gaussian");
    else if (mapname != "") Ct *= float texture(mapname);
    illuminance ("-specular", P, Nf, PI/2) {
        float nonspec = 0;
        lightsource("__nonspecular", nonspec);
        if (nonspec < 1)
            accumulate(C, Cl * (normalize(L) . Nf));
    }
    float i = 0;
    while (i < 3 && mask > 0) { i = i + 1; if (i == 2) break; else continue; }
    color hsv = color "hsv" (fBm(PP, 4, 2, .5), 1, 1);
    Ct = mix(Ct, hsv, mask) * spline("catmull-rom", tt, 0, 0.2, 0.8, 1);
    setxcomp(PP, 1); PP = point "world" (xcomp(PP), 0, 0);
    surface("Kd", Kd);
    Oi = Os;
    Ci = Os * (Ct * (Ka * ambient() + Kd * diffuse(Nf) + C)
               + specularcolor * Ks * specular(Nf, V, roughness));
    Ci = (i > 1) ? Ci : -Ci;
}
"#;

#[test]
fn idioms_of_published_shaders_parse_cleanly() {
    for text in [IDIOMS.to_string(), IDIOMS.replace('\n', "\r\n")] {
        let file = parse_ok(&text);
        assert_eq!(file.items.len(), 3);
        let s = shader(&file);
        assert_eq!(s.params.len(), 11);
        assert_eq!(s.body.stmts.len(), 20);
    }
}
