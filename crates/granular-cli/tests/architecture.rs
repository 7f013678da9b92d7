//! ARCHITECTURE.md is true of the tree: its picture of the crates is what their
//! manifests say, and every source file of every crate is named in the crate's part of
//! the file tree (by its path, or by its name under its folder's path).
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is the failure report

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

const MARK: &str = "<!-- the crates, drawn from their manifests: crates/granular-cli/tests/architecture.rs checks them -->";

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn architecture() -> String {
    std::fs::read_to_string(workspace().join("ARCHITECTURE.md")).expect("ARCHITECTURE.md")
}

fn crates() -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(workspace().join("crates"))
        .expect("crates/")
        .map(|e| {
            e.expect("an entry")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .filter(|n| n.starts_with("granular-"))
        .collect();
    names.sort();
    names
}

/// The workspace crates a crate's `[dependencies]` name.
fn dependencies(name: &str) -> BTreeSet<String> {
    let manifest = workspace().join("crates").join(name).join("Cargo.toml");
    let text = std::fs::read_to_string(manifest).expect("a Cargo.toml");
    let mut section = "";
    let mut out = BTreeSet::new();
    for line in text.lines().map(str::trim) {
        if line.starts_with('[') {
            section = line;
        } else if section == "[dependencies]" && line.starts_with("granular-") {
            out.insert(line.split([' ', '=', '.']).next().unwrap().to_string());
        }
    }
    out
}

/// The lines `crate  uses a, b` (or `uses nothing`) of the block after `MARK`.
fn drawn(doc: &str) -> BTreeMap<String, BTreeSet<String>> {
    let after = doc.split_once(MARK).map_or("", |(_, rest)| rest);
    let mut out = BTreeMap::new();
    for line in after.lines().skip_while(|l| !l.starts_with("```")).skip(1) {
        if line.starts_with("```") {
            break;
        }
        if let Some((name, list)) = line.split_once(" uses ") {
            let uses = list
                .split(',')
                .map(|m| m.trim().to_string())
                .filter(|m| !m.is_empty() && m != "nothing")
                .collect();
            out.insert(name.trim().to_string(), uses);
        }
    }
    out
}

#[test]
fn the_picture_of_the_crates_is_what_their_manifests_say() {
    let drawn = drawn(&architecture());
    let mut wrong = Vec::new();
    for name in crates() {
        let deps = dependencies(&name);
        let list: Vec<_> = deps.iter().map(String::as_str).collect();
        match drawn.get(&name) {
            Some(uses) if *uses == deps => {}
            _ => wrong.push(format!("{name} uses {}", list.join(", "))),
        }
    }
    for name in drawn.keys() {
        if !crates().contains(name) {
            wrong.push(format!("{name} is drawn but is no crate"));
        }
    }
    assert!(
        wrong.is_empty(),
        "ARCHITECTURE.md's crates are out of date:\n{}",
        wrong.join("\n")
    );
}

/// Every source file of a crate, relative to the crate (`src/engine/heap.rs`).
fn sources(dir: &Path, root: &Path, out: &mut Vec<String>) {
    for entry in std::fs::read_dir(dir).expect("a directory") {
        let path = entry.expect("an entry").path();
        let rel = path
            .strip_prefix(root)
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        let skip = ["target", "tests/bad-input", "__pycache__", ".pytest_cache"];
        if skip
            .iter()
            .any(|s| rel == *s || rel.ends_with(&format!("/{s}")))
        {
            continue;
        }
        if path.is_dir() {
            sources(&path, root, out);
        } else if ["rs", "py", "pyi"]
            .iter()
            .any(|x| path.extension().is_some_and(|e| e == *x))
        {
            out.push(rel);
        }
    }
}

/// A crate's part of the file tree: from its line `  granular-x/` to the next crate's.
fn part<'a>(doc: &'a str, name: &str) -> &'a str {
    let head = format!("\n  {name}/");
    let Some(start) = doc.find(&head) else {
        return "";
    };
    let rest = &doc[start + head.len()..];
    let end = [rest.find("\n  granular-"), rest.find("\n```")]
        .into_iter()
        .flatten()
        .min()
        .unwrap_or(rest.len());
    &rest[..end]
}

#[test]
fn every_source_file_is_named_in_the_file_tree() {
    let doc = architecture();
    let mut missing = Vec::new();
    for name in crates() {
        let root = workspace().join("crates").join(&name);
        let mut files = Vec::new();
        sources(&root, &root, &mut files);
        let text = part(&doc, &name);
        for file in files {
            let (folder, base) = file.rsplit_once('/').unwrap_or(("", &file));
            let named = text.contains(&file)
                || (text.contains(&format!("{folder}/")) && text.contains(base));
            if !named {
                missing.push(format!("crates/{name}/{file}"));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "not in ARCHITECTURE.md's file tree:\n{}",
        missing.join("\n")
    );
}
