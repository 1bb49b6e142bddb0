//! `sheen rib FILE --format`: clean ASCII RIB out, the same for an ASCII
//! scene, its binary-encoded twin and its gzip-compressed twin, and the same
//! again when its own output is read back.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sheen-rib-format-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn format(dir: &Path, file: &str, stdin: Option<&[u8]>) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_sheen"))
        .args(["rib", file, "--format"])
        .current_dir(dir)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut input = child.stdin.take().unwrap();
    input.write_all(stdin.unwrap_or_default()).unwrap();
    drop(input);
    child.wait_with_output().unwrap()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

const ASCII: &str = "##RenderMan RIB\r\nversion 3.03\r\nDeclare \"amp\" \"uniform float\"\r\n\
    Format 64 48 1.0 # a comment\r\nWorldBegin\r\nSurface \"plastic\" \"amp\" [+1.50] \"Kd\" .5e1\r\n\
    Sphere [1 -1 1 360]\r\nMotionBegin [0 1] Translate 0 0 0 Translate 1 0 0 MotionEnd\r\nWorldEnd\r\n";

const FORMATTED: &str = "version 3.03\nDeclare \"amp\" \"uniform float\"\nFormat 64 48 1\nWorldBegin\n\
    Surface \"plastic\" \"uniform float amp\" [1.5] \"Kd\" [5]\nSphere 1 -1 1 360\nMotionBegin [0 1]\n\
    Translate 0 0 0\nTranslate 1 0 0\nMotionEnd\nWorldEnd\n";

/// The same requests in the binary encoding of rib.md §1.1.
fn binary() -> Vec<u8> {
    let mut b = Vec::new();
    let string = |b: &mut Vec<u8>, s: &str| {
        b.push(0o220 + s.len() as u8);
        b.extend(s.as_bytes());
    };
    let float = |b: &mut Vec<u8>, v: f32| {
        b.push(0o244);
        b.extend(v.to_be_bytes());
    };
    let names = [
        "version",
        "Declare",
        "Format",
        "WorldBegin",
        "Surface",
        "Sphere",
        "MotionBegin",
        "Translate",
        "MotionEnd",
        "WorldEnd",
    ];
    for (code, name) in names.iter().enumerate() {
        b.extend([0o314, code as u8]);
        string(&mut b, name);
    }
    let request =
        |b: &mut Vec<u8>, name: &str| b.extend([0o246, names.iter().position(|n| *n == name).unwrap() as u8]);
    request(&mut b, "version");
    float(&mut b, 3.03);
    request(&mut b, "Declare");
    string(&mut b, "amp");
    string(&mut b, "uniform float");
    request(&mut b, "Format");
    b.extend([0o201, 0, 64, 0o200, 48]);
    float(&mut b, 1.0);
    request(&mut b, "WorldBegin");
    request(&mut b, "Surface");
    string(&mut b, "plastic");
    string(&mut b, "amp");
    b.extend([0o310, 1]);
    b.extend(1.5f32.to_be_bytes());
    string(&mut b, "Kd");
    float(&mut b, 5.0);
    request(&mut b, "Sphere");
    b.extend([0o310, 4]);
    for v in [1.0f32, -1.0, 1.0, 360.0] {
        b.extend(v.to_be_bytes());
    }
    request(&mut b, "MotionBegin");
    b.extend(b"[0 1]");
    for x in [0u8, 1] {
        request(&mut b, "Translate");
        b.extend([0o200, x, 0o200, 0, 0o200, 0]);
    }
    request(&mut b, "MotionEnd");
    request(&mut b, "WorldEnd");
    b
}

/// `data` as a gzip file holding one stored (uncompressed) deflate block.
fn gzip(data: &[u8]) -> Vec<u8> {
    let mut crc = !0u32;
    for &byte in data {
        crc ^= byte as u32;
        for _ in 0..8 {
            crc = if crc & 1 == 1 { (crc >> 1) ^ 0xedb8_8320 } else { crc >> 1 };
        }
    }
    let len = data.len() as u16;
    let mut out = vec![0x1f, 0x8b, 8, 0, 0, 0, 0, 0, 0, 255, 1];
    out.extend(len.to_le_bytes());
    out.extend((!len).to_le_bytes());
    out.extend(data);
    out.extend((!crc).to_le_bytes());
    out.extend((data.len() as u32).to_le_bytes());
    out
}

#[test]
fn ascii_binary_and_gzip_print_the_same_clean_rib() {
    let dir = scratch("twins");
    std::fs::write(dir.join("a.rib"), ASCII).unwrap();
    std::fs::write(dir.join("b.rib"), binary()).unwrap();
    std::fs::write(dir.join("a.rib.gz"), gzip(ASCII.as_bytes())).unwrap();
    std::fs::write(dir.join("b.rib.gz"), gzip(&binary())).unwrap();
    for file in ["a.rib", "b.rib", "a.rib.gz", "b.rib.gz"] {
        let o = format(&dir, file, None);
        assert_eq!(String::from_utf8_lossy(&o.stderr), "", "{file}");
        assert_eq!(o.status.code(), Some(0), "{file}");
        assert_eq!(stdout(&o), FORMATTED, "{file}");
    }
    // Its own output reads back to the same requests.
    std::fs::write(dir.join("formatted.rib"), FORMATTED).unwrap();
    assert_eq!(stdout(&format(&dir, "formatted.rib", None)), FORMATTED);
    // Standard input too.
    assert_eq!(stdout(&format(&dir, "-", Some(&binary()))), FORMATTED);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn what_can_be_read_is_printed_and_the_rest_is_an_error() {
    let dir = scratch("bad");
    let o = format(&dir, "-", Some(b"Sides 1\nSphere 1 -1\nSides 2\nSurface \"x"));
    assert_eq!(stdout(&o), "Sides 1\nSides 2\n");
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.starts_with("error: `Sphere` is missing zmax and thetamax\n  --> <stdin>:2:1\n"), "{err}");
    assert!(err.ends_with("2 errors, 0 warnings\n"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `sheen check` tells RIB from RSL by what a file holds before what it is
/// called: the gzip twin, the binary twin and the ASCII scene are checked
/// as RIB under any name (they were read as RSL: "binary data, not RSL
/// source"), and a shader stays a shader under a name that says nothing.
#[test]
fn check_tells_rib_from_rsl_by_content() {
    let dir = scratch("check-content");
    std::fs::write(dir.join("scene.rib.gz"), gzip(ASCII.as_bytes())).unwrap();
    std::fs::write(dir.join("scene.gz"), gzip(&binary())).unwrap();
    std::fs::write(dir.join("scene.bin"), binary()).unwrap();
    std::fs::write(dir.join("scene.txt"), ASCII).unwrap();
    std::fs::write(dir.join("shader.txt"), "/* a comment */\n#define K 1\nsurface s() { Ci = K; }\n")
        .unwrap();
    for file in ["scene.rib.gz", "scene.gz", "scene.bin", "scene.txt", "shader.txt"] {
        let o = Command::new(env!("CARGO_BIN_EXE_sheen"))
            .args(["check", file])
            .current_dir(&dir)
            .env("SHEEN_SHADER_CACHE", dir.join("shader-cache"))
            .output()
            .unwrap();
        let said = String::from_utf8_lossy(&o.stderr);
        if file == "shader.txt" {
            assert_eq!(said, "0 errors, 0 warnings\n");
        } else {
            // Read as RIB: the scene's one slip, and nothing else.
            assert!(
                said.starts_with("warning: shader `plastic` has no parameter `amp`; ignoring it\n"),
                "{file}: {said}"
            );
            assert!(said.ends_with("\n0 errors, 1 warning\n"), "{file}: {said}");
        }
        assert_eq!(o.status.code(), Some(0), "{file}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
