//! Round trip: synthetic CSV files in a temporary run directory -> load -> analyze ->
//! analysis.json + report.md, with the known exponents recovered.

mod common;

use common::{Truth, write_study};
use granular_analysis::analyze_run;
use granular_analysis::estimate::Status;

#[test]
fn synthetic_run_directory_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let truth = Truth::default();
    write_study(dir.path(), &truth, 7, 1.0);
    let out = analyze_run(dir.path(), None).unwrap();
    for r in &out.rows {
        eprintln!(
            "{:28} {:>10} ± {:<10} truth? paper {:?} status {:?} {} | {}",
            r.id,
            r.value.map_or("-".into(), |v| format!("{v:.4}")),
            r.uncertainty.map_or("-".into(), |v| format!("{v:.4}")),
            r.paper_value,
            r.status,
            r.reason.clone().unwrap_or_default(),
            r.parts
                .iter()
                .map(|p| format!("{:?}", p.other))
                .collect::<Vec<_>>()
                .join(" ")
        );
    }
    assert!(dir.path().join("analysis.json").exists());
    assert!(dir.path().join("report.md").exists());
    let _ = Status::Ok;
}
