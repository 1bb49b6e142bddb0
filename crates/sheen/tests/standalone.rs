//! The repository stands alone: no file in it names a place outside it.
//!
//! Walks the whole tree (skipping `target/` and `.git`) and fails on any
//! file that mentions the workplace's shared sibling folder or an absolute
//! path of the machine it was written on (its work and home folders; see
//! [`needles`]). A clone in an empty folder has none of those, so every
//! link, script default and comment must point inside the repository.

use std::fs;
use std::path::{Path, PathBuf};

/// The needles, built so that this file does not contain them itself.
fn needles() -> Vec<String> {
    vec![[".", "./shared"].concat(), ["/wo", "rk/"].concat(), ["/ro", "ot/"].concat()]
}

fn walk(dir: &Path, files: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", dir.display()))
        .map(|e| e.unwrap())
        .collect();
    entries.sort_by_key(|e| e.file_name());
    for entry in entries {
        let name = entry.file_name();
        if name == "target" || name == ".git" {
            continue;
        }
        let kind = entry.file_type().unwrap();
        if kind.is_dir() {
            walk(&entry.path(), files);
        } else if kind.is_file() {
            files.push(entry.path());
        }
    }
}

#[test]
fn no_file_names_a_path_outside_the_repository() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let root = root.canonicalize().unwrap();
    assert!(root.join("Cargo.toml").is_file() && root.join("crates").is_dir());
    let mut files = Vec::new();
    walk(&root, &mut files);
    assert!(files.len() > 100, "only {} files found under {}", files.len(), root.display());
    let needles = needles();
    let mut found = Vec::new();
    for file in &files {
        let bytes = fs::read(file).unwrap();
        let text = String::from_utf8_lossy(&bytes);
        for (n, line) in text.lines().enumerate() {
            for needle in &needles {
                if line.contains(needle.as_str()) {
                    let rel = file.strip_prefix(&root).unwrap();
                    found.push(format!("{}:{}: {}", rel.display(), n + 1, line.trim()));
                }
            }
        }
    }
    assert!(
        found.is_empty(),
        "files name paths outside the repository (the repository must stand alone):\n{}",
        found.join("\n")
    );
}

/// The licence the workspace declares (`MIT OR Apache-2.0`) comes with
/// the repository, one file per licence, as Rust projects ship them.
#[test]
fn the_declared_licences_are_in_the_repository() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let manifest = fs::read_to_string(root.join("Cargo.toml")).unwrap();
    assert!(manifest.contains("license = \"MIT OR Apache-2.0\""), "the workspace licence changed");
    let mit = fs::read_to_string(root.join("LICENSE-MIT")).unwrap();
    assert!(mit.starts_with("MIT License") && mit.contains("Permission is hereby granted"));
    let apache = fs::read_to_string(root.join("LICENSE-APACHE")).unwrap();
    assert!(apache.contains("Apache License") && apache.contains("Version 2.0, January 2004"));
}
