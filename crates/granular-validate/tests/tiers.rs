//! The validation suite as tests: the fast tier always, the full tier with `--ignored`
//! (`cargo test --release -p granular-validate -- --ignored`; also `granular validate`).

#![allow(clippy::unwrap_used)]

use granular_ensemble::pool::Silent;
use granular_ensemble::study::ProgramInfo;
use granular_validate::{Tier, run};
use std::sync::atomic::AtomicBool;

fn suite(tier: Tier) {
    let tmp = tempfile::tempdir().unwrap();
    let program = ProgramInfo {
        name: "granular".into(),
        version: "test".into(),
        git_revision: "test".into(),
        build: "test".into(),
        toolchain: "test".into(),
    };
    let cancel = AtomicBool::new(false);
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let report = run(
        tier,
        tmp.path(),
        threads,
        &program,
        &cancel,
        &Silent,
        |_| {},
    )
    .unwrap();
    println!("{}", report.to_markdown());
    assert!(report.checks.len() >= 15);
    for c in &report.checks {
        assert!(
            c.passed,
            "{}: {} measured {} ± {}, exact {}, tolerance {}",
            c.group, c.quantity, c.measured, c.stderr, c.exact, c.tolerance
        );
    }
}

#[test]
fn fast_tier_passes() {
    suite(Tier::Fast);
}

#[test]
#[ignore = "statistical tier: minutes; run with --ignored or `granular validate`"]
fn full_tier_passes() {
    suite(Tier::Full);
}
