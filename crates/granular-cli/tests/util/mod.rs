//! Helpers shared by the tests that run the `granular` binary.

#![allow(dead_code, clippy::unwrap_used)]

use std::collections::BTreeMap;
use std::path::Path;
use std::process::{Command, Output};

/// The binary under test.
pub const GRANULAR: &str = env!("CARGO_BIN_EXE_granular");

/// Runs `granular ARGS` in `dir`.
pub fn granular(dir: &Path, args: &[&str]) -> Output {
    Command::new(GRANULAR)
        .args(args)
        .current_dir(dir)
        .output()
        .expect("binary runs")
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Every table file of a run directory, by path relative to `tables/`.
pub fn all_tables(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    for case in std::fs::read_dir(dir.join("tables")).unwrap() {
        let case = case.unwrap().path();
        for f in std::fs::read_dir(&case).unwrap() {
            let f = f.unwrap().path();
            let key = format!(
                "{}/{}",
                case.file_name().unwrap().to_string_lossy(),
                f.file_name().unwrap().to_string_lossy()
            );
            out.insert(key, std::fs::read(&f).unwrap());
        }
    }
    assert!(!out.is_empty(), "no tables in {}", dir.display());
    out
}

/// Asserts two run directories have bitwise identical tables.
pub fn assert_same_tables(a: &Path, b: &Path) {
    let (ta, tb) = (all_tables(a), all_tables(b));
    assert_eq!(
        ta.keys().collect::<Vec<_>>(),
        tb.keys().collect::<Vec<_>>(),
        "table files differ between {} and {}",
        a.display(),
        b.display()
    );
    for (k, v) in &ta {
        assert!(
            *v == tb[k],
            "{k} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
}

/// The manifest of a run directory as JSON.
pub fn manifest(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap()
}

/// A small study: 2 cases x `realizations`, N = `n`, t <= `t_max`.
pub fn study(name: &str, n: u64, realizations: u64, t_max: u64) -> String {
    format!(
        r#"version = 1
name = "{name}"
[system]
n = {n}
[dynamics]
law = "step"
r0 = 0.1
delta = [0.01, 0.05]
[ensemble]
realizations = {realizations}
seed = 11
blocks = 4
[observe]
times = {{ kind = "powers_of_two", t_max = {t_max} }}
"#
    )
}

/// A small deterministic generator for test randomness (xorshift64*), so the
/// "random" moments of a test are the same on every run.
#[derive(Debug)]
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed.max(1))
    }
    /// Uniform in [0, 1).
    pub fn next_f64(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d);
        (x >> 11) as f64 / (1u64 << 53) as f64
    }
}
