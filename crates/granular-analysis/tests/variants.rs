//! The coarse-graining variants enter the systematic errors: a synthetic study whose
//! one variant moves one estimate by a known amount shows that shift in the
//! systematic error, in the record of what moved it and in the report's table "which
//! choice moves what"; a study without variants analyses as it did, and a variant
//! the study lists but the run has no tables of is said to be not measured; a bad
//! variant table is a one-line error naming its file.
#![allow(clippy::unwrap_used)] // tests: a panic is the failure report

mod common;

use std::path::Path;

use common::{Truth, manifest_with, write_study};
use granular_analysis::data::Dataset;
use granular_analysis::estimate::EstimateId as I;
use granular_analysis::estimate::systematic::ChoiceKind;
use granular_analysis::estimate::{Key, estimate_with};
use granular_analysis::{AnalysisConfig, AnalysisOutput, analyze_loaded};
use granular_observe::table::Table;
use granular_observe::table_id::TableId;

/// The variant multiplies `W_f(m, t)` by `m^SHIFT`: the same collapse at
/// `eta + SHIFT`, and nothing else of the study changes.
const SHIFT: f64 = 0.5;
const VARIANT: &str = "successor_centre_of_mass";
const LISTS_IT: &str = "[observe.variants]\nsuccessor = [\"centre_of_mass\"]\n";

/// The synthetic study in `dir`, its manifest with `extra` after `[observe]`.
fn study(dir: &Path, extra: &str) -> Truth {
    let truth = Truth::default();
    write_study(dir, &truth, 7, 1.0);
    let m = manifest_with(&truth.deltas, truth.k_max, 1000, extra);
    std::fs::write(
        dir.join("manifest.json"),
        serde_json::to_string_pretty(&m).unwrap(),
    )
    .unwrap();
    truth
}

/// The variant's `fragmentation.csv` of every case: the nominal one, each row's
/// `W_f` (and its error) multiplied by `m^SHIFT`.
fn write_tilted_variant(dir: &Path, truth: &Truth) {
    for &delta in &truth.deltas {
        let case = dir.join("tables").join(format!("delta_{delta}"));
        let file = TableId::Fragmentation.file_name();
        let mut t = Table::from_csv(&std::fs::read_to_string(case.join(&file)).unwrap()).unwrap();
        let (mc, mean, se) = (
            t.column_index("m").unwrap(),
            t.column_index("mean").unwrap(),
            t.column_index("stderr").unwrap(),
        );
        for r in &mut t.rows {
            let f = r[mc].powf(SHIFT);
            r[mean] *= f;
            r[se] *= f;
        }
        let vdir = case.join("variants").join(VARIANT);
        std::fs::create_dir_all(&vdir).unwrap();
        std::fs::write(vdir.join(&file), t.to_csv()).unwrap();
    }
}

fn analyse(dir: &Path) -> AnalysisOutput {
    let set = Dataset::open(dir).unwrap();
    analyze_loaded(&set, &AnalysisConfig::default()).unwrap()
}

/// The nominal part of every row: what the variants must leave alone.
fn nominal(out: &AnalysisOutput) -> Vec<String> {
    (out.rows.iter())
        .map(|r| {
            format!(
                "{} {:?} {:?} {:?} {:?}",
                r.id, r.value, r.uncertainty, r.status, r.parts
            )
        })
        .collect()
}

#[test]
fn a_variant_that_tilts_w_f_shifts_eta_by_the_tilt() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("synthetic");
    let truth = study(&dir, LISTS_IT);
    write_tilted_variant(&dir, &truth);
    let set = Dataset::open(&dir).unwrap();
    assert_eq!(set.data.variants().len(), 1);
    let out = analyze_loaded(&set, &AnalysisConfig::default()).unwrap();

    // the nominal estimates are those of the study without its variants
    let mut bare = set.data.clone();
    for c in &mut bare.cases {
        c.variants.clear();
    }
    let cfg = AnalysisConfig::default();
    let (with, without) = (estimate_with(&set.data, &cfg), estimate_with(&bare, &cfg));
    let values = |e: &granular_analysis::Estimates| -> Vec<String> {
        (e.items.iter())
            .map(|x| format!("{} {:?} {:?}", x.key, x.value, x.status))
            .collect()
    };
    assert_eq!(values(&with), values(&without));

    let eta = out.row(I::ETA).unwrap();
    let shift = (eta.systematic_shifts.iter())
        .find(|s| s.choice == VARIANT)
        .unwrap();
    assert_eq!(shift.kind, ChoiceKind::CoarseGraining);
    // the collapse optimum moves with the tilt, to the minimiser's tolerance
    assert!(
        (shift.shift - SHIFT).abs() < 0.01,
        "eta moved by {}",
        shift.shift
    );
    // the systematic error is the largest shift of all, and names it
    let largest = (eta.systematic_shifts.iter())
        .map(|s| s.shift.abs())
        .fold(0.0, f64::max);
    assert_eq!(eta.systematic, Some(largest));
    let rule_max = (eta.systematic_shifts.iter())
        .filter(|s| s.kind == ChoiceKind::Rule)
        .map(|s| s.shift.abs())
        .fold(0.0, f64::max);
    // on this study the rules move eta by a few thousandths: the variant dominates
    assert!(rule_max < 0.1 * SHIFT, "a rule moved eta by {rule_max}");
    assert_eq!(eta.systematic_by.as_deref(), Some(VARIANT));
    // the varied choice is not among those no variant varies; the fixed ones are
    let successor = "the successor rule (most particles)";
    assert!(eta.systematic_depends.iter().any(|c| c == successor));
    assert!(!eta.systematic_unvaried.iter().any(|c| c == successor));
    let separator = "the cluster separator (one empty box)";
    assert!(eta.systematic_unvaried.iter().any(|c| c == separator));
    // the table "which choice moves what" has eta, with this variant's shift
    let row = (out.moves.rows.iter())
        .find(|r| r.id == I::ETA.into())
        .unwrap();
    let cell = row.coarse[0].as_ref().unwrap();
    assert_eq!(out.moves.choices[0].name, VARIANT);
    assert!(out.moves.choices[0].measured);
    assert_eq!(cell.shift, shift.shift);
    if let (Some(u), Some(s)) = (eta.uncertainty, cell.sigmas) {
        assert!((s - shift.shift / u).abs() < 1e-12);
    }
    // sigma is not a rate: the variant leaves x1 exactly where it was
    let x1 = out.row(I::X1).unwrap();
    let x1_shift = x1.systematic_shifts.iter().find(|s| s.choice == VARIANT);
    assert_eq!(x1_shift.map(|s| s.shift), Some(0.0));
    // t1 reads sigma alone: the variant leaves it, the rules that define t1 (level,
    // knee, m_ref) vary what it depends on; the cluster separator no variant varies
    let t1 = out.row(Key::of_case(I::T1, "delta_0.004")).unwrap();
    let t1_shift = t1.systematic_shifts.iter().find(|s| s.choice == VARIANT);
    assert_eq!(t1_shift.map(|s| s.shift), Some(0.0));
    assert!(t1.systematic_unvaried.iter().any(|c| c == separator));
    for varied in ["the reference size m_ref = 19", "the definition of t1"] {
        assert!(
            (t1.systematic_depends.iter()).any(|c| c.starts_with(varied)),
            "{varied}"
        );
        assert!(
            !(t1.systematic_unvaried.iter()).any(|c| c.starts_with(varied)),
            "{varied}"
        );
    }
    // every estimate with a value depends on some choice the analysis can name
    for r in out.rows.iter().filter(|r| r.value.is_some()) {
        assert!(!r.systematic_depends.is_empty(), "{}", r.id);
    }
    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(report.contains("## Which choice moves what"));
    assert!(report.contains(&format!("`{VARIANT}`")));
    let json = std::fs::read_to_string(dir.join("analysis.json")).unwrap();
    assert!(json.contains("\"systematic_depends\""));
    assert!(json.contains(&format!("\"name\": \"{VARIANT}\"")));
}

/// A study without variants analyses as it did: the same rows as the study listing a
/// variant of which the run has no tables, whose systematic errors come from the rules
/// alone and which says the variant was not measured (never a shift of zero).
#[test]
fn without_variant_tables_the_estimates_are_the_nominal_ones_and_say_so() {
    let root = tempfile::tempdir().unwrap();
    let plain = root.path().join("plain");
    study(&plain, "");
    let listed = root.path().join("listed");
    study(&listed, LISTS_IT);
    let (a, b) = (analyse(&plain), analyse(&listed));
    assert_eq!(nominal(&a), nominal(&b));
    for (x, y) in a.rows.iter().zip(&b.rows) {
        assert_eq!(x.systematic, y.systematic, "{}", x.id);
        assert_eq!(x.systematic_shifts, y.systematic_shifts, "{}", x.id);
        assert!(
            (x.systematic_shifts.iter()).all(|s| s.kind == ChoiceKind::Rule),
            "{}",
            x.id
        );
    }
    assert!(a.moves.choices.is_empty() && a.moves.rows.is_empty());
    let report = std::fs::read_to_string(plain.join("report.md")).unwrap();
    assert!(report.contains("No coarse-graining variants in this study"));
    let v = &b.moves.choices[0];
    assert_eq!(v.name, VARIANT);
    assert!(!v.measured);
    assert_eq!(v.not_measured.len(), b.cases.len());
    let report = std::fs::read_to_string(listed.join("report.md")).unwrap();
    assert!(report.contains("not measured: the run has none of its tables"));
}

/// A variant table without its `mean` column: the analysis stops with one line that
/// names the file.
#[test]
fn a_bad_variant_table_is_a_one_line_error_naming_it() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("synthetic");
    let truth = study(&dir, LISTS_IT);
    let vdir = (dir.join("tables"))
        .join(format!("delta_{}", truth.deltas[0]))
        .join("variants")
        .join(VARIANT);
    std::fs::create_dir_all(&vdir).unwrap();
    let file = vdir.join(TableId::Fragmentation.file_name());
    std::fs::write(&file, "t,m,stderr,count\n1,2,0.1,10\n").unwrap();
    let err = Dataset::open(&dir).unwrap_err().to_string();
    assert!(!err.contains('\n'), "{err}");
    assert!(err.contains(&file.display().to_string()), "{err}");
    assert!(err.contains("mean"), "{err}");
}
