//! One name for each thing (issue 19): no two public types of the
//! workspace's library crates share a name, except the Python classes that
//! wrap the Rust type of the same name and meaning.
//!
//! The check reads the sources (`crates/*/src/**/*.rs`): every
//! `pub struct`, `pub enum`, `pub trait`, `pub type` and `pub union` (not
//! `pub(crate)` or `pub(super)`). Crates without a `lib.rs` (the `softskin`
//! binary, whose per-command `Args` are private to it) have no public API
//! and are left out.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

/// Python classes (crate `softskin-py`) that wrap the core type of the same
/// name: the same thing under the same name, in the other language.
const SAME_MEANING: [(&str, &str); 7] = [
    ("softskin-py", "Chain"),
    ("softskin-py", "ChainController"),
    ("softskin-py", "ChainEstimator"),
    ("softskin-py", "Estimate"),
    ("softskin-py", "Estimator"),
    ("softskin-py", "Controller"),
    ("softskin-py", "Command"),
];

/// The public type names declared in `source`.
fn public_types(source: &str) -> Vec<String> {
    let mut names = Vec::new();
    for line in source.lines() {
        let line = line.trim_start();
        let Some(rest) = line.strip_prefix("pub ") else {
            continue;
        };
        for keyword in ["struct ", "enum ", "trait ", "type ", "union "] {
            if let Some(decl) = rest.strip_prefix(keyword) {
                let name: String = decl
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if !name.is_empty() {
                    names.push(name);
                }
            }
        }
    }
    names
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// Names declared by more than one place, with those places
/// (`crate: file`), leaving out the [`SAME_MEANING`] pairs.
fn duplicates(declarations: &[(String, String, String)]) -> BTreeMap<String, Vec<String>> {
    let mut by_name: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for (krate, file, name) in declarations {
        if SAME_MEANING.contains(&(krate.as_str(), name.as_str())) {
            continue;
        }
        by_name
            .entry(name.clone())
            .or_default()
            .push(format!("{krate}: {file}"));
    }
    by_name.retain(|_, places| places.len() > 1);
    by_name
}

#[test]
fn no_two_public_types_share_a_name() {
    let crates = Path::new(env!("CARGO_MANIFEST_DIR")).join("crates");
    let mut declarations = Vec::new();
    let mut dirs: Vec<PathBuf> = fs::read_dir(&crates)
        .expect("crates/")
        .flatten()
        .map(|e| e.path())
        .collect();
    dirs.sort();
    let mut libraries = 0;
    for dir in dirs {
        let src = dir.join("src");
        if !src.join("lib.rs").exists() {
            continue;
        }
        libraries += 1;
        let krate = dir.file_name().unwrap().to_string_lossy().into_owned();
        let mut files = Vec::new();
        rust_files(&src, &mut files);
        for file in files {
            let text = fs::read_to_string(&file).expect("readable source");
            let rel = file.strip_prefix(&dir).unwrap().display().to_string();
            for name in public_types(&text) {
                declarations.push((krate.clone(), rel.clone(), name));
            }
        }
    }
    assert!(libraries >= 8, "found only {libraries} library crates");
    assert!(
        declarations.len() > 100,
        "found only {} types",
        declarations.len()
    );
    let dups = duplicates(&declarations);
    assert!(
        dups.is_empty(),
        "public type names declared more than once (rename one):\n{}",
        dups.iter()
            .map(|(n, places)| format!("  {n}: {}", places.join(", ")))
            .collect::<Vec<_>>()
            .join("\n")
    );
}

#[test]
fn the_check_finds_a_duplicate() {
    let src = "pub struct Settings {}\npub(crate) struct Hidden;\n  pub enum Status { A }\n";
    assert_eq!(public_types(src), ["Settings", "Status"]);
    let decl = |k: &str, n: &str| (k.to_string(), "src/x.rs".to_string(), n.to_string());
    let found = duplicates(&[
        decl("softskin-core", "Settings"),
        decl("softskin-wren", "Settings"),
        decl("softskin-core", "Estimate"),
        decl("softskin-py", "Estimate"),
    ]);
    assert_eq!(found.keys().collect::<Vec<_>>(), ["Settings"]);
}
