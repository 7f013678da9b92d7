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
        match rest.strip_prefix('{') {
            Some(group) => out.extend(group_entries(group)),
            None => out.push(ident(rest)),
        }
    }
    if code.contains("super::super") {
        out.push("super::super".into());
    }
    out.retain(|m| !m.is_empty());
    out
}

/// The first identifier of each top-level entry of a group `{a::X, b::{Y, Z}, c}`
/// (`group` starts after the opening brace): split on commas outside nested braces, up
/// to the group's closing brace.
fn group_entries(group: &str) -> Vec<String> {
    let mut depth = 1;
    let end = group
        .char_indices()
        .find(|&(_, c)| {
            depth += i32::from(c == '{') - i32::from(c == '}');
            depth == 0
        })
        .map_or(group.len(), |(k, _)| k);
    let inner = &group[..end];
    let (mut level, mut start, mut out) = (0, 0, Vec::new());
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

/// What each top-level module uses of the others (its own layer's included), from the
/// `crate::` paths of its files.
fn imports() -> std::collections::BTreeMap<String, std::collections::BTreeSet<String>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&root, &root, &mut files);
    let mut uses: std::collections::BTreeMap<_, std::collections::BTreeSet<_>> = LAYERS
        .iter()
        .map(|(m, _)| ((*m).to_string(), Default::default()))
        .collect();
    for (_, top, text) in &files {
        if let Some(set) = uses.get_mut(top) {
            set.extend(named_modules(&code(text)).into_iter().filter(|m| m != top));
        }
    }
    uses
}

/// The picture of the layers in ARCHITECTURE.md: the lines `layer N  module  uses a, b`
/// (or `uses nothing`) of the block after the line holding `MARK`.
const MARK: &str = "<!-- the analysis layers, drawn from the code: src/layers.rs checks them -->";

fn drawn_layers(doc: &str) -> Vec<(u8, String, std::collections::BTreeSet<String>)> {
    let after = doc.split_once(MARK).map_or("", |(_, rest)| rest);
    let mut out = Vec::new();
    for line in after.lines().skip_while(|l| !l.starts_with("```")).skip(1) {
        if line.starts_with("```") {
            break;
        }
        let words: Vec<&str> = line.split_whitespace().collect();
        if let ["layer", n, module, "uses", list @ ..] = words.as_slice() {
            let used = list
                .join(" ")
                .split(',')
                .map(|m| m.trim().to_string())
                .filter(|m| !m.is_empty() && m != "nothing")
                .collect();
            out.push((n.parse().unwrap_or(u8::MAX), (*module).to_string(), used));
        }
    }
    out
}

#[test]
fn architecture_md_draws_the_layers_as_the_code_has_them() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../ARCHITECTURE.md");
    let doc = std::fs::read_to_string(&path).expect("ARCHITECTURE.md at the workspace root");
    let drawn = drawn_layers(&doc);
    let code = imports();
    let mut wrong = Vec::new();
    for (module, uses) in &code {
        let want = layer(module).unwrap_or(u8::MAX);
        let list: Vec<_> = uses.iter().map(String::as_str).collect();
        let list = if list.is_empty() {
            "nothing".into()
        } else {
            list.join(", ")
        };
        let line = format!("layer {want}  {module}  uses {list}");
        match drawn.iter().find(|(_, m, _)| m == module) {
            None => wrong.push(format!("not drawn: {line}")),
            Some((n, _, drawn_uses)) if *n != want || drawn_uses != uses => {
                wrong.push(format!("drawn otherwise: {line}"));
            }
            Some(_) => {}
        }
    }
    for (_, m, _) in &drawn {
        if !code.contains_key(m) {
            wrong.push(format!("{m} is drawn but is no module"));
        }
    }
    assert!(
        wrong.is_empty(),
        "ARCHITECTURE.md's picture of the layers is out of date:\n{}",
        wrong.join("\n")
    );
}
