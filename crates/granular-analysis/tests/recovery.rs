//! The fitting and collapse code recovers known exponents from noisy synthetic data
//! within its reported uncertainty (tolerance: 3 reported standard errors, plus 2% of
//! the value where the synthetic model itself carries corrections to scaling, as
//! stated at each assertion).
#![allow(clippy::unwrap_used)] // tests: a panic is the failure report

mod common;

use common::{Truth, write_study};
use granular_analysis::collapse::{CollapseCurve, ParamRange, optimise};
use granular_analysis::data::Dataset;
use granular_analysis::estimate::{EstimateId as I, Status, estimate_all};
use granular_analysis::fit::{Anchor, LogPoint, WindowRule, select_window};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

fn noisy(rng: &mut ChaCha8Rng, y: f64, rel: f64) -> LogPoint {
    let g: f64 = StandardNormal.sample(rng);
    LogPoint {
        lx: 0.0,
        ly: y.ln() + rel * g,
        sd: rel,
    }
}

/// sigma = m^2.5 t^-3 f(t / m^0.9) with f(z) = 1 + z^3 (a plateau after the power law),
/// 2% multiplicative noise: the collapse sigma m^-eta' vs t m^-c with
/// eta' = 2.5 - 3 * 0.9 = -0.2 and c = 0.9; the early slope is -3.
#[test]
fn sigma_collapse_and_slope_recover_known_exponents() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let rel = 0.02;
    let sizes = [10.0f64, 19.0, 40.0, 76.0, 150.0];
    let mut curves = Vec::new();
    for &m in &sizes {
        let points: Vec<LogPoint> = (0..16)
            .map(|k| {
                let t = 2f64.powi(k);
                let z = t / m.powf(0.9);
                let y = m.powf(2.5) * t.powi(-3) * (1.0 + z.powi(3));
                LogPoint {
                    lx: t.ln(),
                    ..noisy(&mut rng, y, rel)
                }
            })
            .collect();
        curves.push(CollapseCurve {
            label: format!("m={m}"),
            p: m.ln(),
            points,
        });
    }
    let r = optimise(
        &curves,
        &[
            ParamRange::new("c", 0.0, 3.0),
            ParamRange::new("eta", -3.0, 3.0),
        ],
        &|th| (-th[0], -th[1]),
        6,
    )
    .unwrap();
    eprintln!("collapse {:?} ± {:?}, S = {}", r.params, r.se, r.quality.s);
    assert!(
        (r.params[0] - 0.9).abs() <= 3.0 * r.se[0],
        "c = {} ± {}",
        r.params[0],
        r.se[0]
    );
    assert!(
        (r.params[1] + 0.2).abs() <= 3.0 * r.se[1],
        "eta = {} ± {}",
        r.params[1],
        r.se[1]
    );
    assert!(
        r.quality.s < 3.0,
        "a collapse within errors has S of order 1"
    );
    // the power-law regime of the largest size: slope -3 before the plateau (the
    // plateau is the wider straight stretch, so the early regime is asked for by
    // anchoring the window at the first points, as the estimators do for tau and
    // by cutting at delta^2 for sigma)
    let any = select_window(&curves[4].points, &WindowRule::default(), Anchor::Any).unwrap();
    assert!(
        any.fit.slope.abs() < 0.1,
        "the widest stable regime is the plateau"
    );
    let w = select_window(&curves[4].points, &WindowRule::default(), Anchor::Start(2)).unwrap();
    eprintln!(
        "slope {} ± {} on [{}, {}]",
        w.fit.slope, w.fit.slope_se, w.x_lo, w.x_hi
    );
    assert!((w.fit.slope + 3.0).abs() <= 3.0 * w.fit.slope_se);
    assert!(
        w.x_hi < 150f64.powf(0.9),
        "the window stops before the crossover"
    );
}

/// N(m,t) = t^-4/3 f(m / t^2/3) with the sticky-gas f (SPEC §5 table), 3% noise:
/// the 2-D collapse t^a N vs m t^-b gives a = 4/3, b = 2/3.
#[test]
fn sticky_mass_collapse_recovers_four_thirds_and_two_thirds() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let rel = 0.03;
    let mut curves = Vec::new();
    for k in 4..12 {
        let t = 2f64.powi(k);
        let points: Vec<LogPoint> = (0..40)
            .filter_map(|i| {
                let m = (1.2f64.powi(i)).round();
                let z = m / t.powf(2.0 / 3.0);
                let f = Some(granular_analysis::theory::sticky_mass_scaling(z))
                    .filter(|f| z <= 6.0 && f.is_finite())?;
                Some(LogPoint {
                    lx: m.ln(),
                    ..noisy(&mut rng, t.powf(-4.0 / 3.0) * f, rel)
                })
            })
            .collect::<Vec<_>>();
        let mut points = points;
        points.dedup_by(|a, b| a.lx == b.lx);
        curves.push(CollapseCurve {
            label: format!("t={t}"),
            p: t.ln(),
            points,
        });
    }
    let r = optimise(
        &curves,
        &[
            ParamRange::new("a", 0.0, 4.0),
            ParamRange::new("b", 0.05, 2.0),
        ],
        &|th| (-th[1], th[0]),
        6,
    )
    .unwrap();
    eprintln!("collapse {:?} ± {:?}", r.params, r.se);
    assert!((r.params[0] - 4.0 / 3.0).abs() <= 3.0 * r.se[0]);
    assert!((r.params[1] - 2.0 / 3.0).abs() <= 3.0 * r.se[1]);
}

/// The full estimator chain on a synthetic run directory with exponents that are not
/// the paper's (x1 = 2.7, x2 = 2.4, eta = 0.8, tau = 1.6).
#[test]
fn estimate_all_recovers_the_synthetic_exponents() {
    let dir = tempfile::tempdir().unwrap();
    let truth = Truth::default();
    write_study(dir.path(), &truth, 3, 1.0);
    let data = Dataset::open(dir.path()).unwrap().data;
    let est = estimate_all(&data);
    let check = |id: I, want: f64, rel_tol: f64| {
        let e = est.get(id).unwrap();
        let v = e.value.unwrap_or_else(|| panic!("{id}: {:?}", e.reason));
        let se = e.fit_se.unwrap_or(0.0);
        eprintln!("{id}: {v} ± {se} (truth {want})");
        assert!(
            (v - want).abs() <= 3.0 * se + rel_tol * want.abs(),
            "{id} = {v} ± {se}, truth {want}"
        );
    };
    // collapse and fit estimates on exact scaling forms: 3 SE + 0.5%
    check(I::X1, truth.x1, 0.005);
    check(I::X2_OVER_X1, truth.c(), 0.005);
    check(I::X2, truth.x2, 0.005);
    check(I::ETA, truth.eta, 0.005);
    check(I::UC2_SLOPE, -2.0 / 3.0, 0.005);
    check(I::X1_SLOPE, truth.x1, 0.005);
    // N(m,t) of the synthetic model has a sticky cutoff that breaks the small-m forms
    // by ~1%: 3 SE + 2%
    check(I::ALPHA, 1.0 + truth.x1 / (2.0 * truth.x2), 0.02);
    check(I::BETA, 1.0 / truth.x2, 0.02);
    check(I::TAU, truth.tau, 0.02);
    check(I::LARGE_M_AMPLITUDE, 4.0 / 3.0, 0.02);
    check(I::LARGE_M_EXPONENT, 2.0 / 3.0, 0.02);
    // sigma_max bends towards the delta^2/2 plateau before the crossing: 3 SE + 3%
    check(I::SIGMA_MAX_SLOPE, 2.0 * truth.x2 / 3.0 - truth.x1, 0.03);
    check(I::T1_DELTA_EXPONENT, -2.0 / truth.x1, 0.03);
    check(I::ETA, truth.eta, 0.005);
    // nothing is taken from the paper: the estimates differ from its values
    assert!((est.value(I::X1).unwrap() - 3.0).abs() > 0.2);
    // the primary exponents are results, not just numbers
    for id in [
        I::X1,
        I::X2_OVER_X1,
        I::X2,
        I::UC2_SLOPE,
        I::ETA,
        I::ALPHA,
        I::TAU,
        I::BETA,
        I::LARGE_M_AMPLITUDE,
        I::LARGE_M_EXPONENT,
    ] {
        let e = est.get(id).unwrap();
        assert_eq!(e.status, Status::Ok, "{id}: {:?}", e.reason);
    }
}

/// Regression (quick1: `x1 (slope)` = 0.52 over t in [1, 9]): the power-law window of
/// sigma was the early transient, where clusters are not yet compact and sigma follows
/// the cooling gas. Fits now start at the coherence time t_c(m) and end at t1.
#[test]
fn sigma_fits_exclude_the_early_transient() {
    let dir = tempfile::tempdir().unwrap();
    let truth = Truth::default();
    assert!(truth.transient);
    write_study(dir.path(), &truth, 3, 1.0);
    let data = Dataset::open(dir.path()).unwrap().data;
    let est = estimate_all(&data);
    let e = est.get(I::X1_SLOPE).unwrap();
    assert!(!e.parts.is_empty());
    for p in &e.parts {
        let r = p.range.as_ref().unwrap();
        let tc = p.get("t_c").unwrap();
        assert!(
            r.lo >= tc,
            "{}: window starts at {} before t_c = {tc}",
            p.who(),
            r.lo
        );
        assert!(
            tc > 4.0,
            "the synthetic transient lasts until t ~ 8, t_c = {tc}"
        );
        assert!(
            (p.value - truth.x1).abs() < 4.0 * p.se + 0.05 * truth.x1,
            "{}: {} ± {}",
            p.who(),
            p.value,
            p.se
        );
    }
    let v = e.value.unwrap();
    assert!(
        (v - truth.x1).abs() < 3.0 * e.fit_se.unwrap() + 0.03 * truth.x1,
        "{v}"
    );
}

/// Regression (quick1: large-m collapse a = 0.84, b = 0.45 over m in [1, 383]): the
/// region was every size at every time, including the random-occupation distribution
/// before clusters form. It now starts at t_c and at max(5, 2 m*).
#[test]
fn large_m_collapse_excludes_the_transient_and_small_sizes() {
    let dir = tempfile::tempdir().unwrap();
    write_study(dir.path(), &Truth::default(), 4, 1.0);
    let data = Dataset::open(dir.path()).unwrap().data;
    let est = estimate_all(&data);
    let a = est.get(I::LARGE_M_AMPLITUDE).unwrap();
    let b = est.get(I::LARGE_M_EXPONENT).unwrap();
    for p in &a.parts {
        for r in &p.regions {
            assert!(r.param > 4.0, "time {} is in the transient", r.param);
            assert!(
                r.lo >= 5.0 * (1.0 - 1e-9),
                "sizes from {} at t = {}",
                r.lo,
                r.param
            );
        }
    }
    assert!((a.value.unwrap() - 4.0 / 3.0).abs() < 3.0 * a.fit_se.unwrap() + 0.02);
    assert!((b.value.unwrap() - 2.0 / 3.0).abs() < 3.0 * b.fit_se.unwrap() + 0.01);
}

/// With two deltas a delta collapse compares two curves, which always match by a
/// shift: the value is reported but marked unreliable, with the reason.
#[test]
fn two_deltas_make_the_delta_collapses_unreliable() {
    let dir = tempfile::tempdir().unwrap();
    let truth = Truth {
        deltas: vec![0.004, 0.008],
        ..Truth::default()
    };
    write_study(dir.path(), &truth, 5, 1.0);
    let data = Dataset::open(dir.path()).unwrap().data;
    let est = estimate_all(&data);
    for id in [I::X1, I::BETA, I::T1_DELTA_EXPONENT] {
        let e = est.get(id).unwrap();
        assert!(e.value.is_some(), "{id}");
        assert_eq!(e.status, Status::Unreliable, "{id}");
        let why = e.reason.clone().unwrap_or_default();
        assert!(
            why.contains("two") || why.contains("2 curves"),
            "{id}: {why}"
        );
    }
}

/// A fit on a range shorter than a decade, or a collapse minimum at the edge of its
/// search box, is not a result (regression: such numbers were printed as results).
#[test]
fn short_ranges_and_edge_minima_are_unreliable() {
    let dir = tempfile::tempdir().unwrap();
    // t <= 256: sigma's power law has at most t_c .. t1 < a decade for the large deltas
    let truth = Truth {
        k_max: 8,
        ..Truth::default()
    };
    write_study(dir.path(), &truth, 6, 1.0);
    let data = Dataset::open(dir.path()).unwrap().data;
    let est = estimate_all(&data);
    for e in &est.items {
        for p in &e.parts {
            if let Some(r) = &p.range {
                let decades = (r.hi / r.lo).log10();
                if p.quality.is_some() && p.get("amplitude_ln").is_some() && decades < 0.99 {
                    assert_eq!(p.status, Status::Unreliable, "{} {}", e.key, p.who());
                }
            }
        }
        if e.status == Status::Ok {
            assert!(
                e.parts.iter().any(|p| p.status == Status::Ok) || e.parts.is_empty(),
                "{} is ok without an ok component",
                e.key
            );
        }
    }
}

/// Thin data: a single delta, few times. Exponents that need more say why.
#[test]
fn thin_data_give_reasons_not_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let truth = Truth {
        deltas: vec![0.004],
        k_max: 3,
        m_max: 30,
        samples: 2.0e4,
        ..Truth::default()
    };
    write_study(dir.path(), &truth, 1, 1.0);
    let data = Dataset::open(dir.path()).unwrap().data;
    let est = estimate_all(&data);
    for id in [I::X1, I::BETA, I::DELTA_SIZE_EXPONENT] {
        let e = est.get(id).unwrap();
        assert_eq!(e.status, Status::InsufficientData, "{id}");
        assert!(e.value.is_none());
        let why = e.reason.clone().unwrap_or_default();
        assert!(why.contains("at least two deltas"), "{id}: {why}");
    }
    let t1 = est.get(I::T1_DELTA_EXPONENT).unwrap();
    assert!(t1.value.is_none() && t1.reason.is_some());
    // every estimate without a value has a reason
    for e in &est.items {
        if e.value.is_none() {
            assert!(
                e.reason.as_deref().is_some_and(|r| !r.is_empty()),
                "{}",
                e.key
            );
        }
    }
}

/// Regression (quick preset: x2/x1 = 0.64706 ± 0.00076, pinned): the fit-based error
/// of a collapse is honest. Over 40 independent noisy copies of a sigma-like family
/// observed at powers of two (the coarse schedule that pinned the old measure to its
/// kinks), the scatter of the estimates matches the reported errors within a factor
/// 2, and the truth lies within 3 reported errors of nearly every estimate.
#[test]
fn collapse_errors_match_the_scatter_of_the_estimates() {
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    let rel = 0.03;
    let (c_true, eta) = (0.9, -0.2);
    let mut est = Vec::new();
    let mut errs = Vec::new();
    for _ in 0..40 {
        let curves: Vec<CollapseCurve> = [10.0f64, 19.0, 40.0, 76.0, 150.0]
            .iter()
            .map(|&m| CollapseCurve {
                label: format!("m={m}"),
                p: m.ln(),
                points: (2..14)
                    .map(|k| {
                        let t = 2f64.powi(k);
                        let z = t / m.powf(c_true);
                        let y = m.powf(2.5) * t.powi(-3) * (1.0 + z.powi(3));
                        LogPoint {
                            lx: t.ln(),
                            ..noisy(&mut rng, y, rel)
                        }
                    })
                    .collect(),
            })
            .collect();
        let r = optimise(
            &curves,
            &[ParamRange::new("c", 0.0, 3.0)],
            &|th| (-th[0], -eta),
            6,
        )
        .unwrap();
        est.push(r.params[0]);
        errs.push(r.se[0]);
    }
    let n = est.len() as f64;
    let mean = est.iter().sum::<f64>() / n;
    let sd = (est.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    let se = errs.iter().sum::<f64>() / n;
    let inside = est
        .iter()
        .zip(&errs)
        .filter(|(v, s)| (*v - c_true).abs() <= 3.0 * *s)
        .count();
    eprintln!("c = {mean} (scatter {sd}), mean reported error {se}, {inside}/40 within 3 se");
    assert!(
        (mean - c_true).abs() < 3.0 * sd / n.sqrt() + 0.005,
        "biased: {mean}"
    );
    assert!(
        sd / se > 0.5 && sd / se < 2.0,
        "scatter {sd} vs reported {se}"
    );
    assert!(inside >= 36, "{inside}/40 within 3 errors");
}
