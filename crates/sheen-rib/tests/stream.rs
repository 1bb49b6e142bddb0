//! The requests that steer the stream: conditional branches, recorded
//! blocks read again, files and generated RIB read in the middle of a
//! stream (with cycles and runaway nesting stopped), and `ErrorHandler`.

mod common;

use common::Recorder;
use sheen_diag::{render, CollectingReporter, SourceMap};
use sheen_rib::{ErrorHandler, Reader};

/// `text` read into a recorder (`record` asks for blocks to be recorded),
/// and the rendered diagnostics.
fn read(text: &str, record: bool) -> (Recorder, String) {
    let map = SourceMap::new();
    let rep = CollectingReporter::default();
    let mut rec = Recorder { record, ..Recorder::default() };
    Reader::new().read_bytes("t.rib", text.as_bytes(), &map, &mut rec, &rep);
    let diags = rep.take().iter().map(|d| render(&map, d)).collect();
    (rec, diags)
}

#[test]
fn requests_in_a_branch_not_taken_are_read_but_not_passed_on() {
    let (rec, diags) = read(
        "IfBegin \"no\" Surface \"a\" Declare \"k\" \"color\" Sphere [1 2] IfEnd\n\
         IfBegin \"yes\" Surface \"b\" \"k\" 1 Else Surface \"c\" IfEnd",
        false,
    );
    assert_eq!(rec.surfaces, ["b", "c"]);
    // The declaration in the branch not taken was not made.
    assert_eq!(rec.params[0].get("k").unwrap().decl, None);
    // Its requests were still read: the malformed `Sphere` is reported.
    assert!(
        diags.starts_with(
            "error: `Sphere` expects 4 numbers (radius zmin zmax thetamax), but this array has 2 numbers\n"
        ),
        "{diags}"
    );
}

#[test]
fn recorded_blocks_are_handed_over_and_read_again() {
    let text = "ObjectBegin 1 Surface \"inside\" ArchiveBegin \"nested\" ArchiveEnd ObjectEnd\n\
                Surface \"after\" ObjectInstance 1 ObjectInstance 1\n\
                ArchiveBegin \"a\" ArchiveBegin \"b\" Surface \"deep\" ArchiveEnd ArchiveEnd ReadArchive \"a\"";
    let (rec, diags) = read(text, true);
    assert_eq!(diags, "");
    let names: Vec<(&str, &str, usize)> =
        rec.recordings.iter().map(|(n, r)| (n.as_str(), r.label(), r.len())).collect();
    // The archive inside the object is part of its recording, defined
    // again by each instance; replaying `a` defines `b`.
    let nested = ("nested", "archive `nested`", 0);
    assert_eq!(
        names,
        [("1", "object 1", 3), nested, nested, ("a", "archive `a`", 3), ("b", "archive `b`", 1)]
    );
    assert_eq!(rec.surfaces, ["after", "inside", "inside"]);
    // Not recorded, the blocks pass as they are.
    let (rec, _) = read(text, false);
    assert!(rec.recordings.is_empty());
    assert_eq!(rec.surfaces, ["inside", "after", "deep"]);
}

#[test]
fn a_block_left_open_is_closed_at_the_end_of_its_file() {
    let (rec, diags) = read("Sides 1\nObjectBegin 7\nSurface \"x\"\n", true);
    assert_eq!(rec.recordings.len(), 1);
    assert_eq!(
        diags,
        "error: this `ObjectBegin` is never closed by an `ObjectEnd` in its file\n  --> t.rib:2:1\n  |\n\
         2 | ObjectBegin 7\n  | ^^^^^^^^^^^ opened here\n\n"
    );
}

#[test]
fn a_recording_read_inside_itself_is_stopped() {
    let (rec, diags) =
        read("ObjectBegin 1\nSurface \"once\"\nObjectInstance 1\nObjectEnd\nObjectInstance 1\n", true);
    assert_eq!(rec.surfaces, ["once"]);
    assert_eq!(
        diags,
        "error: reading object 1 here would read it inside itself (object 1 → object 1); skipping it\n  --> t.rib:3:1\n  |\n\
         3 | ObjectInstance 1\n  | ^^^^^^^^^^^^^^\n\n"
    );
}

#[test]
fn runaway_nesting_is_stopped() {
    // Object i instances object i + 1: 50 deep.
    let mut text = String::new();
    for i in 0..50 {
        text += &format!("ObjectBegin {i} Surface \"s{i}\" ObjectInstance {} ObjectEnd\n", i + 1);
    }
    text += "ObjectBegin 50 ObjectEnd ObjectInstance 0\n";
    let (rec, diags) = read(&text, true);
    assert_eq!(rec.surfaces.len(), 40);
    assert_eq!(
        diags.lines().next().unwrap(),
        "error: archives and objects are read more than 40 deep here; skipping object 40"
    );
}

#[test]
fn generated_rib_is_read_in_place_under_its_own_name() {
    let (rec, diags) =
        read("Surface \"a\" ReadArchive \"bytes:Surface \\\"gen\\\" Sides 9 9\" Surface \"b\"", false);
    assert_eq!(rec.surfaces, ["a", "gen", "b"]);
    assert!(
        diags.starts_with("error: `Sides` has more arguments than it takes\n  --> generated.rib:1:23\n"),
        "{diags}"
    );
}

#[test]
fn archive_files_report_in_their_own_name_and_cycles_are_stopped() {
    let dir = std::env::temp_dir().join(format!("sheen-rib-stream-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (a, b) = (dir.join("a.rib"), dir.join("b.rib"));
    std::fs::write(&a, format!("Surface \"in a\"\nReadArchive \"{}\"\n", b.display())).unwrap();
    std::fs::write(&b, format!("Surface \"in b\"\nSides 1 2\nReadArchive \"{}\"\n", a.display())).unwrap();
    let (rec, diags) = read(&format!("ReadArchive \"{}\"\nSurface \"main\"", a.display()), false);
    assert_eq!(rec.surfaces, ["in a", "in b", "main"]);
    let (a, b) = (a.display().to_string(), b.display().to_string());
    assert_eq!(
        diags,
        format!(
            "error: `Sides` has more arguments than it takes\n  --> {b}:2:9\n  |\n2 | Sides 1 2\n  |         ^\n  |\n  \
             = usage: Sides sides\n\n\
             error: reading `{a}` here would read it inside itself (`{a}` → `{b}` → `{a}`); skipping it\n  --> {b}:3:13\n  |\n\
             3 | ReadArchive \"{a}\"\n  |             {}\n\n",
            "^".repeat(a.len() + 2)
        )
    );
    let (_, diags) = read("ReadArchive \"/nonexistent/x.rib\"", false);
    assert!(
        diags.starts_with("error: cannot read `/nonexistent/x.rib`: no such file\n  --> t.rib:1:13\n"),
        "{diags}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn error_handler_ignore_keeps_warnings_quiet_and_abort_stops() {
    let (rec, diags) = read("ErrorHandler \"ignore\" Sphre 1 Surface \"a\" Sides \"x\"", false);
    assert_eq!((rec.handlers, rec.surfaces), (vec![ErrorHandler::Ignore], vec!["a".to_string()]));
    assert!(diags.starts_with("error: `Sides` expects an integer for sides, not a string\n"), "{diags}");
    assert!(!diags.contains("warning"));
    // Under "abort" the first error, the reader's or the consumer's, ends
    // the reading.
    let (rec, diags) =
        read("ErrorHandler \"abort\" Sphre 1 Surface \"a\" Sides \"x\" Surface \"b\" Sides 1 2", false);
    assert_eq!(rec.surfaces, ["a"]);
    assert_eq!(diags.matches("error").count(), 1, "{diags}");
    assert!(diags.contains("warning: unknown request `Sphre`"));
    let (rec, _) = read("ErrorHandler \"abort\" Surface \"fail\" Surface \"b\"", false);
    assert_eq!(rec.surfaces, ["fail"]);
    let (rec, diags) = read("ErrorHandler \"stop\" Surface \"a\"", false);
    assert_eq!((rec.handlers.len(), rec.surfaces.len()), (0, 1));
    assert!(diags.starts_with(
        "error: unknown error handler `stop`; expected \"print\", \"printonce\", \"abort\" or \"ignore\"\n"
    ));
}

/// PRMan's "printonce": each distinct message once, however often the
/// problem comes back.
#[test]
fn error_handler_printonce_reports_each_message_once() {
    let (rec, diags) = read("ErrorHandler \"printonce\" Sphre 1\nSphre 2\nSides \"x\"\nSides \"x\"", false);
    assert_eq!(rec.handlers, vec![ErrorHandler::PrintOnce]);
    assert_eq!(diags.matches("warning: unknown request `Sphre`").count(), 1, "{diags}");
    assert_eq!(diags.matches("error: `Sides` expects an integer").count(), 1, "{diags}");
    assert!(diags.contains("--> t.rib:1:26"), "{diags}");
    // Under "print" both are reported.
    let (_, diags) = read("Sides \"x\"\nSides \"x\"", false);
    assert_eq!(diags.matches("error: `Sides` expects an integer").count(), 2, "{diags}");
}

#[test]
fn a_file_that_reads_itself_is_a_cycle_the_first_time() {
    let dir = std::env::temp_dir().join(format!("sheen-rib-self-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("self.rib");
    std::fs::write(&path, format!("Surface \"top\"\nReadArchive \"{}\"\n", path.display())).unwrap();
    let map = SourceMap::new();
    let rep = CollectingReporter::default();
    let mut rec = Recorder::default();
    Reader::new().read_file(&path, &map, &mut rec, &rep);
    let diags: Vec<String> = rep.take().iter().map(|d| render(&map, d)).collect();
    // Read once, not once more inside itself before the cycle is seen.
    assert_eq!(rec.surfaces, ["top"]);
    let key = std::fs::canonicalize(&path).unwrap().display().to_string();
    assert_eq!(diags.len(), 1, "{diags:?}");
    assert!(
        diags[0].starts_with(&format!(
            "error: reading `{key}` here would read it inside itself (`{key}` → `{key}`); skipping it\n"
        )),
        "{diags:?}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
