//! Round trip: synthetic CSV files in a temporary run directory -> load -> analyze ->
//! analysis.json + report.md; with and without jackknife replicas.
#![allow(clippy::unwrap_used)] // tests: a panic is the failure report

mod common;

use common::{Truth, write_study};
use granular_analysis::data::Dataset;
use granular_analysis::estimate::EstimateId;
use granular_analysis::estimate::jackknife::UncertaintyMethod;
use granular_analysis::{AnalysisConfig, Replicas, analyze, analyze_dir};

#[test]
fn synthetic_run_directory_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    write_study(dir.path(), &Truth::default(), 7, 1.0);
    let out = analyze_dir(dir.path()).unwrap();
    // analysis.json parses and has every exponent of SPEC §4
    let text = std::fs::read_to_string(dir.path().join("analysis.json")).unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(json["format"], "granular-analysis/1");
    let rows = json["rows"].as_array().unwrap();
    for id in [
        "x1",
        "x2",
        "uc2_slope",
        "sigma_max_slope",
        "m_max_slope",
        "eta",
        "tau",
        "alpha",
        "beta",
        "t1_delta_exponent",
        "t1[delta_0.004]",
        "check_alpha",
        "check_beta",
        "check_sigma_max",
    ] {
        let r = rows
            .iter()
            .find(|r| r["id"] == id)
            .unwrap_or_else(|| panic!("{id}"));
        assert!(r["value"].is_number(), "{id}: {r}");
        assert!(r["uncertainty"].is_number(), "{id}");
        assert_eq!(r["uncertainty_method"], "fit_based", "{id}");
    }
    // the paper's value is a separate column
    let x1 = rows.iter().find(|r| r["id"] == "x1").unwrap();
    assert_eq!(x1["paper_value"], 3.0);
    assert!(x1["fit_range"].as_str().unwrap().contains("t in ["));
    let report = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    assert!(report.contains("## Exponents"));
    assert!(report.contains("## Consistency checks"));
    assert!(report.contains("fit-based"));
    assert!(report.contains("figures/fig01_sigma.png"));
    assert_eq!(out.replicas, 0);
    // no temporary files left behind
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .filter_map(Result::ok)
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty());
}

/// Replicas scattered by sd / sqrt(G - 1) around a noise-free full data set, as the
/// leave-one-block-out tables are: the jackknife error is then of the size of the
/// noise, and the report says the jackknife was used.
#[test]
fn jackknife_replicas_give_jackknife_errors() {
    let g = 6;
    let root = tempfile::tempdir().unwrap();
    let full = root.path().join("run");
    let truth = Truth {
        m_max: 200,
        ..Truth::default()
    };
    write_study(&full, &truth, 1, 0.0);
    let reps: Vec<std::path::PathBuf> = (0..g)
        .map(|i| {
            let d = root.path().join(format!("rep{i}"));
            write_study(&d, &truth, 100 + i as u64, 1.0 / ((g - 1) as f64).sqrt());
            d
        })
        .collect();
    let set = Dataset::open(&full).unwrap();
    let reps: Vec<_> = reps
        .iter()
        .map(|d| Dataset::open(d).unwrap().data)
        .collect();
    let cfg = AnalysisConfig::default();
    let out = analyze(&set, &set.data, Replicas::Data(&reps), &cfg).unwrap();
    assert_eq!(out.replicas, g);
    let x1 = out.row(EstimateId::X1).unwrap();
    assert_eq!(x1.uncertainty_method, UncertaintyMethod::Jackknife);
    assert_eq!(x1.replicas_used, g);
    let se = x1.uncertainty.unwrap();
    assert!(se > 0.0 && se < 0.1, "x1 jackknife se {se}");
    let report = std::fs::read_to_string(full.join("report.md")).unwrap();
    assert!(report.contains("jackknife over 6 replicas"));
}

#[test]
fn malformed_table_is_an_error_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    write_study(
        dir.path(),
        &Truth {
            m_max: 20,
            k_max: 4,
            ..Truth::default()
        },
        1,
        1.0,
    );
    let bad = dir.path().join("tables/delta_0.004/sigma.csv");
    std::fs::write(&bad, "t,m,mean,stderr,count\n1,2,abc,0.1,3\n").unwrap();
    let e = analyze_dir(dir.path()).unwrap_err().to_string();
    assert!(e.contains("sigma.csv") && e.contains("abc"), "{e}");
    std::fs::write(&bad, "t,m,mean,count\n1,2,0.5,3\n").unwrap();
    let e = analyze_dir(dir.path()).unwrap_err().to_string();
    assert!(e.contains("missing column 'stderr'"), "{e}");
    let empty = tempfile::tempdir().unwrap();
    assert!(analyze_dir(empty.path()).is_err());
}

/// A jackknife replica replays the full data's fit ranges and collapse regions, even
/// where a regime rule would fail on the replica itself (here: no <u_c^2> tables, so no
/// t_c): the replica's estimate differs from the full one only through the data.
#[test]
fn replicas_replay_the_full_data_regions() {
    use granular_analysis::estimate::estimate_with;
    let dir = tempfile::tempdir().unwrap();
    write_study(dir.path(), &Truth::default(), 8, 1.0);
    let full = Dataset::open(dir.path()).unwrap().data;
    let cfg = AnalysisConfig::default();
    let plan = estimate_with(&full, &cfg);
    let mut replica = full.clone();
    for c in &mut replica.cases {
        c.uc2 = None;
        c.uc2_binned = None;
    }
    // on its own the replica has no t_c, hence no sigma fits
    let alone = estimate_with(&replica, &cfg);
    assert!(alone.value(EstimateId::X1_SLOPE).is_none());
    let replayed = plan.selection.replay(&replica, &cfg);
    use EstimateId as I;
    for id in [
        I::X1,
        I::X1_SLOPE,
        I::X2_OVER_X1,
        I::LARGE_M_AMPLITUDE,
        I::ALPHA,
        I::TAU,
    ] {
        let a = plan.value(id).unwrap();
        let b = *replayed.get(&id.into()).unwrap();
        assert!((a - b).abs() < 1e-9 * a.abs().max(1.0), "{id}: {a} vs {b}");
    }
}
