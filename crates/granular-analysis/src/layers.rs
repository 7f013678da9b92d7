//! The crate's layers, checked: every `crate::` path in the code of a module names a
//! module of its own layer or of a layer below (the table in the crate docs). Rust
//! does not enforce layers inside a crate; this test does, by reading the sources.

use std::path::Path;

/// The layer of each top-level module: a module may use only modules of the same or a
/// lower number. `error` is shared by every layer; `lib.rs` (the entry points) and this
/// test stand above them all.
const LAYERS: [(&str, u8); 9] = [
    ("error", 0),
    ("theory", 0),
    ("data", 1),
    ("fit", 2),
    ("collapse", 2),
    ("regime", 3),
    ("estimate", 4),
    ("figures", 5),
    ("output", 5),
];

fn layer(module: &str) -> Option<u8> {
    LAYERS.iter().find(|(m, _)| *m == module).map(|(_, l)| *l)
}

/// The code of a source file: comment lines dropped (doc links are not imports).
fn code(text: &str) -> String {
    text.lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The top-level modules a piece of code names after `crate::`, including every
/// entry of a group `crate::{a::X, b}`; and any `super::super::` (which could hide an
/// upward path).
fn named_modules(code: &str) -> Vec<String> {
    let mut out = Vec::new();
    for (i, _) in code.match_indices("crate::") {
        let rest = &code[i + "crate::".len()..];
        if let Some(group) = rest.strip_prefix('{') {
            let mut depth = 1;
            let end = group
                .char_indices()
                .find(|&(_, c)| {
                    depth += i32::from(c == '{') - i32::from(c == '}');
                    depth == 0
                })
                .map_or(group.len(), |(k, _)| k);
            // top-level entries of the group: split on commas outside nested braces
            let (mut level, mut start) = (0, 0);
            let inner = &group[..end];
            for (k, c) in inner.char_indices().chain([(inner.len(), ',')]) {
                match c {
                    '{' => level += 1,
                    '}' => level -= 1,
                    ',' if level == 0 => {
                        out.push(ident(&inner[start..k]));
                        start = k + 1;
                    }
                    _ => {}
                }
            }
        } else {
            out.push(ident(rest));
        }
    }
    if code.contains("super::super") {
        out.push("super::super".into());
    }
    out.retain(|m| !m.is_empty());
    out
}

fn ident(s: &str) -> String {
    s.trim_start()
        .chars()
        .take_while(|c| c.is_alphanumeric() || *c == '_')
        .collect()
}

/// Every `.rs` file under `dir` with its top-level module (its first folder, or its
/// file stem at the top).
fn sources(root: &Path, dir: &Path, out: &mut Vec<(String, String, String)>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .expect("the crate's sources")
        .map(|e| e.expect("a directory entry").path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            sources(root, &p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            let rel = p.strip_prefix(root).expect("under the root");
            let top = rel
                .components()
                .next()
                .map(|c| {
                    c.as_os_str()
                        .to_string_lossy()
                        .trim_end_matches(".rs")
                        .to_string()
                })
                .unwrap_or_default();
            let text = std::fs::read_to_string(&p).expect("a source file");
            out.push((rel.display().to_string(), top, text));
        }
    }
}

#[test]
fn no_module_imports_from_a_layer_above_its_own() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&root, &root, &mut files);
    assert!(files.len() > 40, "found only {} source files", files.len());
    let mut wrong = Vec::new();
    for (path, top, text) in &files {
        if top == "lib" || top == "layers" {
            continue;
        }
        let Some(own) = layer(top) else {
            wrong.push(format!("{path}: module `{top}` has no layer in LAYERS"));
            continue;
        };
        for m in named_modules(&code(text)) {
            match layer(&m) {
                Some(l) if l <= own => {}
                Some(l) => wrong.push(format!("{path} (layer {own}) uses crate::{m} (layer {l})")),
                None => wrong.push(format!("{path} uses `{m}`, which has no layer")),
            }
        }
    }
    assert!(wrong.is_empty(), "upward imports:\n{}", wrong.join("\n"));
}

#[test]
fn the_reader_of_paths_sees_groups_and_ignores_comments() {
    let text = "use crate::data::X;\n// use crate::output::Y;\nuse crate::{fit::{A, B}, regime};\nlet x = crate::estimate::f();";
    assert_eq!(
        named_modules(&code(text)),
        ["data", "fit", "regime", "estimate"]
    );
    assert_eq!(named_modules("use super::super::x;"), ["super::super"]);
    assert_eq!(layer("output"), Some(5));
    assert_eq!(layer("lib"), None);
}
