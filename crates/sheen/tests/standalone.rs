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
        let kind = entry.file_type().unwrap();
        // Build output (`target`, and the `target-*` folders .gitignore also
        // leaves out) and git's own files are not the repository's text.
        if (kind.is_dir() && name.to_string_lossy().starts_with("target")) || name == ".git" {
            continue;
        }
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

/// Comments cite the implementer's notes (`rib.md`, `rsl.md`, `reyes.md`,
/// `raytrace.md`) by section; the notes live outside the repository, so
/// `docs/references.md` says what each cited section is about. Every
/// section cited anywhere in the tree must be listed there.
#[test]
fn every_cited_reference_section_is_listed() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().unwrap();
    let listing = fs::read_to_string(root.join("docs/references.md")).unwrap();
    // Each listed section, as "note §number", from the tables under each
    // note's heading.
    let mut listed = std::collections::HashSet::new();
    let mut note = String::new();
    for line in listing.lines() {
        if let Some(rest) = line.strip_prefix("## `") {
            note = rest.split('`').next().unwrap().to_string();
        } else if let Some(rest) = line.strip_prefix("| §") {
            listed.insert(format!("{note} §{}", rest.split(' ').next().unwrap()));
        }
    }
    let mut files = Vec::new();
    walk(&root, &mut files);
    let mut missing = std::collections::BTreeSet::new();
    for file in &files {
        let text = String::from_utf8_lossy(&fs::read(file).unwrap()).into_owned();
        for name in ["rib.md", "rsl.md", "reyes.md", "raytrace.md"] {
            for (at, _) in text.match_indices(name) {
                // "rib.md §8.8", "rib.md`, §8.8": the section number that follows.
                let after = &text[at + name.len()..];
                let after = after.trim_start_matches(['`', ',', ' ']);
                let Some(number) = after.strip_prefix('§') else { continue };
                let number: String = number.chars().take_while(|c| c.is_ascii_digit() || *c == '.').collect();
                let cited = format!("{name} §{}", number.trim_end_matches('.'));
                if !listed.contains(&cited) {
                    missing.insert(format!("{cited} ({})", file.strip_prefix(&root).unwrap().display()));
                }
            }
        }
    }
    assert!(
        missing.is_empty(),
        "sections cited but not in docs/references.md:\n{}",
        missing.into_iter().collect::<Vec<_>>().join("\n")
    );
}
