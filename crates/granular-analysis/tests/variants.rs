//! The coarse-graining variants enter the systematic errors: a synthetic study whose
//! one variant moves one estimate by a known amount shows that shift in the
//! systematic error, in the record of what moved it and in the report's table "which
//! choice moves what".
#![allow(clippy::unwrap_used)] // tests: a panic is the failure report

mod common;

use common::{Truth, manifest_with, write_study};
use granular_analysis::data::Dataset;
use granular_analysis::estimate::EstimateId as I;
use granular_analysis::estimate::systematic::ChoiceKind;
use granular_analysis::{AnalysisConfig, analyze_loaded};
use granular_observe::table::Table;
use granular_observe::table_id::TableId;

/// The variant multiplies `W_f(m, t)` by `m^SHIFT`: the same collapse at
/// `eta + SHIFT`, and nothing else of the study changes.
const SHIFT: f64 = 0.5;
const VARIANT: &str = "successor_centre_of_mass";

#[test]
fn a_variant_that_tilts_w_f_shifts_eta_by_the_tilt() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("synthetic");
    let truth = Truth::default();
    write_study(&dir, &truth, 7, 1.0);
    let extra = "[observe.variants]\nsuccessor = [\"centre_of_mass\"]\n";
    let m = manifest_with(&truth.deltas, truth.k_max, 1000, extra);
    std::fs::write(
        dir.join("manifest.json"),
        serde_json::to_string_pretty(&m).unwrap(),
    )
    .unwrap();
    for &delta in &truth.deltas {
        let case = dir.join("tables").join(format!("delta_{delta}"));
        let file = TableId::Fragmentation.file_name();
        let mut t = Table::from_csv(&std::fs::read_to_string(case.join(&file)).unwrap()).unwrap();
        let (mc, mean, se) = (1, 2, 3);
        for r in &mut t.rows {
            let f = r[mc].powf(SHIFT);
            r[mean] *= f;
            r[se] *= f;
        }
        let vdir = case.join("variants").join(VARIANT);
        std::fs::create_dir_all(&vdir).unwrap();
        std::fs::write(vdir.join(&file), t.to_csv()).unwrap();
    }
    let set = Dataset::open(&dir).unwrap();
    assert_eq!(set.data.variants().len(), 1);
    let out = analyze_loaded(&set, &AnalysisConfig::default()).unwrap();

    let eta = out.row(I::ETA).unwrap();
    let shift = eta
        .systematic_shifts
        .iter()
        .find(|s| s.choice == VARIANT)
        .unwrap();
    assert_eq!(shift.kind, ChoiceKind::CoarseGraining);
    // the collapse optimum moves with the tilt, to the minimiser's tolerance
    assert!((shift.shift - SHIFT).abs() < 0.01, "eta moved by {}", shift.shift);
    // the systematic error is the largest shift of all, and names it
    let largest = eta
        .systematic_shifts
        .iter()
        .map(|s| s.shift.abs())
        .fold(0.0, f64::max);
    assert_eq!(eta.systematic, Some(largest));
    assert!(largest >= shift.shift.abs());
    let rule_max = eta
        .systematic_shifts
        .iter()
        .filter(|s| s.kind == ChoiceKind::Rule)
        .map(|s| s.shift.abs())
        .fold(0.0, f64::max);
    // on this study the rules move eta by a few thousandths: the variant dominates
    assert!(rule_max < 0.1 * SHIFT, "a rule moved eta by {rule_max}");
    assert_eq!(eta.systematic_by.as_deref(), Some(VARIANT));
    // the varied choice is not among those no variant varies; the fixed ones are
    let successor = "the successor rule (most particles)";
    assert!(!eta.systematic_unvaried.iter().any(|c| c == successor));
    assert!(eta.systematic_unvaried.iter().any(|c| c == "the cluster separator (one empty box)"));
    // the table "which choice moves what" has eta, with this variant's shift
    let row = out.moves.rows.iter().find(|r| r.id == I::ETA.into()).unwrap();
    let cell = row.coarse[0].as_ref().unwrap();
    assert_eq!(out.moves.choices[0].name, VARIANT);
    assert_eq!(cell.shift, shift.shift);
    if let (Some(u), Some(s)) = (eta.uncertainty, cell.sigmas) {
        assert!((s - shift.shift / u).abs() < 1e-12);
    }
    // sigma is not a rate: the variant leaves x1 exactly where it was
    let x1 = out.row(I::X1).unwrap();
    let x1_shift = x1.systematic_shifts.iter().find(|s| s.choice == VARIANT);
    assert_eq!(x1_shift.map(|s| s.shift), Some(0.0));
    // t1 reads sigma alone, which no variant here changes, and no rule moves it: its
    // systematic error of zero names what it depends on
    let key = granular_analysis::estimate::Key::of_case(I::T1, "delta_0.004");
    let t1 = out.row(key.clone()).unwrap();
    assert_eq!(t1.systematic, Some(0.0));
    assert_eq!(t1.systematic_by, None);
    for needed in [
        "the reference size m_ref = 19",
        "the delta^2 level of t1 (sigma < delta^2 for good)",
    ] {
        assert!(t1.systematic_unvaried.iter().any(|c| c == needed), "{needed}");
    }
    let unmoved = out.moves.unmoved.iter().find(|u| u.id == key).unwrap();
    assert_eq!(unmoved.unvaried, t1.systematic_unvaried);
    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(report.contains(
        "no rule or coarse-graining variant moves it; it depends on the reference size m_ref = 19"
    ));
    assert!(report.contains("## Which choice moves what"));
    assert!(report.contains(&format!("`{VARIANT}`")));
}
