//! "Constant for a while": the plateau of `sigma(m_ref, t)` after `t1`, measured per
//! case, and the verdict on the paper's statement in words (the rules are in the
//! docs of [`crate::estimate::sigma`], whose estimates these are).
//!
//! Per case the window is chosen once, on the full data ([`crate::fit::flat::scan`]
//! on the usable points at `t >= t1`): its extent is a choice and is not measured
//! again on replicas; its level `sigma / delta^2` is (the same points on every
//! replica), which gives the level its jackknife error.

use super::choices::{Choice, Knob};
use super::claims::{Measured, Verdict, find, pm};
use super::id::EstimateId as I;
use super::id::Key;
use super::pass::Pass;
use super::selection::{Component, CurveRef, Measure, Pick, Rule};
use super::types::{Estimate, Flaw, Part, Range, Status};
use crate::data::CaseData;
use crate::data::text::short;
use crate::fit::LogPoint;
use crate::fit::flat::{self, FlatRule, FlatScan};
use crate::regime::rules::crossover_time_of;
use crate::regime::series::{Qty, Source, size_series, usable, within};

/// `sigma_plateau` and `sigma_plateau_level[<case>]`: per case, the longest flat
/// window of `sigma(m_ref)` after `t1`.
pub(crate) fn plateau(a: &mut Pass<'_>) {
    let cfg = a.cfg;
    let mut e = Estimate::new(
        I::SIGMA_PLATEAU,
        &format!(
            "per step case, the widest window of consecutive usable points of sigma(m_ref, t) at t >= t1(delta, m_ref) (at least {} points) whose power-law slope is within 2 standard errors of 0, with a slope error of at most {} and chi2/dof within the fit rules' limit, in octaves; the estimate is the shortest over the cases whose data after t1 span at least {} octave(s); the windows are chosen on the full data",
            cfg.window.min_points,
            short(cfg.plateau_max_slope_se),
            short(cfg.plateau_min_octaves)
        ),
    );
    declare_choices(&mut e);
    let mut skipped = Vec::new();
    for (case, delta) in a.data.step_cases() {
        e.bounded_by(Key::of_case(I::T1, &case.name));
        match case_plateau(a, case, delta) {
            Ok((mut p, src)) => {
                if let Some((level, rule)) = level_of(a, case, delta, src, &mut p) {
                    a.push(level, rule);
                }
                e.parts.push(p);
            }
            Err(why) => skipped.push(why),
        }
    }
    let shortest = e
        .parts
        .iter()
        .filter(|p| p.status == Status::Ok)
        .map(|p| p.value)
        .reduce(f64::min);
    match shortest {
        Some(v) => e.set(v, f64::NAN),
        None if e.parts.is_empty() => e.insufficient(&skipped.join("; ")),
        None => e.insufficient(&format!(
            "no delta has data spanning {} octave(s) after t1",
            short(cfg.plateau_min_octaves)
        )),
    }
    for s in skipped {
        e.note(format!("no component: {s}"));
    }
    // the windows are a choice on the full data: their extent is not measured again
    a.push(e, Rule::Nothing);
}

/// The choices a plateau depends on beyond its window's points and `t1`: the
/// flatness rule, the fewest points of a window and the point thresholds.
fn declare_choices(e: &mut Estimate) {
    for k in [Knob::PlateauRule, Knob::FitWindow, Knob::PointThresholds] {
        e.depends_on(Choice::Rule(k));
    }
}

/// One case's plateau part (value: the flat window's octaves, 0 without one; not a
/// result when the data after `t1` are too short) and the source of its series.
fn case_plateau(a: &Pass<'_>, case: &CaseData, delta: f64) -> Result<(Part, Source), String> {
    let cfg = a.cfg;
    let m = cfg.m_ref();
    let (curve, src) = size_series(case, Qty::Sigma, m, cfg.min_count, 2)
        .ok_or_else(|| format!("{} m={m}: no sigma series", case.name))?;
    let (t1, _) = crossover_time_of(case, src, cfg).map_err(|w| format!("{}: {w}", case.name))?;
    let pts: Vec<LogPoint> = within(&usable(&curve, cfg), t1, f64::INFINITY);
    let rule = FlatRule {
        min_points: cfg.window.min_points,
        k_sigma: 2.0,
        max_slope_se: cfg.plateau_max_slope_se,
        min_span: cfg.plateau_min_octaves * std::f64::consts::LN_2,
    };
    let mut p = Part::new(Some(&case.name), Some(m), 0.0, f64::NAN);
    p.other = vec![
        ("delta".into(), delta),
        ("t1".into(), t1),
        ("points_after_t1".into(), pts.len() as f64),
        ("min_octaves".into(), cfg.plateau_min_octaves),
    ];
    let span = match (pts.first(), pts.last()) {
        (Some(f), Some(l)) => {
            p.other.push(("t_first".into(), f.x()));
            p.other.push(("t_last".into(), l.x()));
            (l.lx - f.lx) / std::f64::consts::LN_2
        }
        _ => 0.0,
    };
    p.other.push(("octaves_after_t1".into(), span));
    if pts.len() < rule.min_points || span < cfg.plateau_min_octaves - 1e-9 {
        p.unreliable(
            Flaw::ShortWindow,
            format!(
                "{} usable point(s) spanning {span:.2} octaves after t1 = {}: too short to show {} octave(s) of plateau",
                pts.len(),
                short(t1),
                short(cfg.plateau_min_octaves)
            ),
        );
    }
    record_scan(&mut p, &pts, &flat::scan(&pts, &rule));
    Ok((p, src))
}

/// The scan's windows in the part: the flat one as its range and points, the
/// flattest resolved one (or the slope of all points) for the words when none is.
fn record_scan(p: &mut Part, pts: &[LogPoint], scan: &FlatScan) {
    if let Some(f) = scan.flattest {
        p.other.push(("flattest_t_lo".into(), f.x_lo));
        p.other.push(("flattest_t_hi".into(), f.x_hi));
        p.other.push(("flattest_slope".into(), f.fit.slope));
        p.other.push(("flattest_slope_se".into(), f.fit.slope_se));
    } else if let Some(f) = crate::fit::wls(pts) {
        p.other.push(("all_slope".into(), f.slope));
        p.other.push(("all_slope_se".into(), f.slope_se));
    }
    let Some(w) = scan.longest else {
        return;
    };
    p.value = w.octaves();
    p.range = Some(Range {
        variable: "t".into(),
        lo: w.x_lo,
        hi: w.x_hi,
        points: w.hi - w.lo + 1,
    });
    p.xs = pts[w.lo..=w.hi].iter().map(LogPoint::x).collect();
    p.quality = Some(w.fit.chi2_dof());
    p.other.push(("slope".into(), w.fit.slope));
    p.other.push(("slope_se".into(), w.fit.slope_se));
}

/// `sigma_plateau_level[<case>]` on the part's flat window (none without one); the
/// level also goes into the part.
fn level_of(
    a: &Pass<'_>,
    case: &CaseData,
    delta: f64,
    src: Source,
    p: &mut Part,
) -> Option<(Estimate, Rule)> {
    p.range.as_ref()?;
    let measure = Measure::Level {
        pick: Pick {
            curve: CurveRef::Sized {
                case: case.name.clone(),
                qty: Qty::Sigma,
                src,
            },
            xs: p.xs.clone(),
        },
        power: 0.0,
        scale: delta * delta,
    };
    let out = measure.evaluate(a.data, a.cfg, &|_| None).ok()?;
    let (level, se) = (out.value(), out.se());
    p.other.push(("level".into(), level));
    p.other.push(("level_se".into(), se));
    let mut e = Estimate::new(
        Key::of_case(I::SIGMA_PLATEAU_LEVEL, &case.name),
        "weighted mean of ln(sigma(m_ref)/delta^2) over the points of the case's flat window after t1 (reported as its exponential)",
    );
    declare_choices(&mut e);
    e.bounded_by(Key::of_case(I::T1, &case.name));
    let mut q = Part::new(Some(&case.name), p.size, level, se);
    q.range = p.range.clone();
    q.xs = p.xs.clone();
    e.parts.push(q);
    e.set(level, se);
    let rule = Rule::Combine(vec![Component {
        measure,
        weight_se: se,
        ok: true,
    }]);
    Some((e, rule))
}

/// The verdict on "constant for a while": holds when every delta that can test it has
/// a flat window of at least `plateau_min_octaves`, with what each shows in words.
pub(crate) fn verdict(m: &Measured<'_>, all: &[Measured<'_>]) -> Verdict {
    let parts = &m.estimate.parts;
    let testable: Vec<&Part> = parts.iter().filter(|p| p.status == Status::Ok).collect();
    if testable.is_empty() {
        let why: Vec<String> = parts
            .iter()
            .map(|p| format!("{}: {}", p.who(), p.reason.clone().unwrap_or_default()))
            .collect();
        return Verdict::NotTestable {
            why: if why.is_empty() {
                m.estimate
                    .reason
                    .clone()
                    .unwrap_or_else(|| "no sigma series".into())
            } else {
                why.join("; ")
            },
        };
    }
    let long = |p: &Part| p.get("min_octaves").is_some_and(|o| p.value >= o - 1e-9);
    let mut lines: Vec<String> = testable.iter().map(|p| words(p, all)).collect();
    for p in parts.iter().filter(|p| p.status != Status::Ok) {
        lines.push(format!(
            "delta = {}: not testable ({})",
            short(p.get("delta").unwrap_or(f64::NAN)),
            p.reason.clone().unwrap_or_default()
        ));
    }
    let finding = lines.join("; ");
    if testable.iter().all(|p| long(p)) {
        Verdict::Holds { finding }
    } else {
        Verdict::Fails { finding }
    }
}

/// What one case's data show after `t1`, in words.
fn words(p: &Part, all: &[Measured<'_>]) -> String {
    let get = |n: &str| p.get(n).unwrap_or(f64::NAN);
    let delta = format!("delta = {}", short(get("delta")));
    let min = get("min_octaves");
    let Some(r) = &p.range else {
        return format!(
            "{delta}: no window after t1 = {} is constant within errors with a slope error of at most the limit; {}",
            short(get("t1")),
            flattest(p)
        );
    };
    let case = p.case.clone().unwrap_or_default();
    let row = find(all, &Key::of_case(I::SIGMA_PLATEAU_LEVEL, &case));
    let level = row.and_then(|l| l.estimate.value).unwrap_or(get("level"));
    let level_se = row.and_then(|l| l.stat).or(p.get("level_se"));
    let inverse = 1.0 / level;
    let over = if inverse >= 10.0 {
        format!("{inverse:.0}")
    } else {
        format!("{inverse:.1}")
    };
    let words = format!(
        "{delta}: constant within errors for {:.1} octaves at sigma = delta^2/{over} ({} delta^2) from t = {} to {} (slope {})",
        p.value,
        pm(Some(level), level_se),
        short(r.lo),
        short(r.hi),
        pm(p.get("slope"), p.get("slope_se"))
    );
    if p.value >= min - 1e-9 {
        words
    } else {
        format!(
            "{words}, shorter than {} octave(s); {}",
            short(min),
            flattest(p)
        )
    }
}

/// The flattest resolved window of a part in words (or the slope of all its points).
fn flattest(p: &Part) -> String {
    let get = |n: &str| p.get(n).unwrap_or(f64::NAN);
    let min = short(get("min_octaves"));
    match (p.get("flattest_slope"), p.get("flattest_slope_se")) {
        (Some(s), Some(se)) => format!(
            "the flattest resolved window of at least {min} octave(s), t = {} to {}, has slope {} ({:.1} σ from 0)",
            short(get("flattest_t_lo")),
            short(get("flattest_t_hi")),
            pm(Some(s), Some(se)),
            (s / se).abs()
        ),
        _ => format!(
            "no straight resolved window of {min} octave(s); over t = {} to {} the slope is {}",
            short(get("t_first")),
            short(get("t_last")),
            pm(p.get("all_slope"), p.get("all_slope_se"))
        ),
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::data::{SizeRow, SizeTable, StudyData};
    use crate::estimate::estimate_with;
    use crate::regime::AnalysisConfig;
    use granular_core::restitution::Law;

    const DELTA: f64 = 0.01;

    /// One step case whose sigma(m = 19) is `sigma(t)` at 8 times per octave from
    /// t = 1 to 2^14 (2% errors), with `<u_c^2> = 1` (compact from the start).
    fn study(sigma: impl Fn(f64) -> f64) -> StudyData {
        let row = |t: f64, mean: f64| SizeRow {
            t,
            m: 19.0,
            mean,
            stderr: 0.02 * mean,
            count: 1000.0,
            span: None,
        };
        let times: Vec<f64> = (0..=112).map(|k| 2f64.powf(f64::from(k) / 8.0)).collect();
        let mut case = CaseData::empty(
            "delta_0.01",
            Law::Step {
                r0: 0.1,
                delta: DELTA,
            },
        );
        case.sigma = Some(SizeTable {
            rows: times.iter().map(|&t| row(t, sigma(t))).collect(),
        });
        case.uc2 = Some(SizeTable {
            rows: times.iter().map(|&t| row(t, 1.0)).collect(),
        });
        StudyData {
            cases: vec![case],
            dt: None,
            schedule_dt: None,
        }
    }

    /// The plateau estimate and its verdict.
    fn plateau_of(data: &StudyData) -> (Estimate, Option<Estimate>, Verdict) {
        let est = estimate_with(data, &AnalysisConfig::default());
        let all: Vec<Measured<'_>> = est
            .items
            .iter()
            .map(|e| Measured {
                estimate: e,
                stat: e.fit_se,
                syst: None,
            })
            .collect();
        let e = est.get(I::SIGMA_PLATEAU).unwrap();
        let m = all.iter().find(|m| m.key() == &e.key).unwrap();
        let verdict = verdict(m, &all);
        let level = est
            .get(Key::of_case(I::SIGMA_PLATEAU_LEVEL, "delta_0.01"))
            .cloned();
        (e.clone(), level, verdict)
    }

    #[test]
    fn a_known_plateau_is_recovered_with_its_ends_and_level() {
        // t^-3 through delta^2 at t1 = 100, constant from t = 128 to 1024 (3 octaves)
        // at 100 / 128^3 = 0.477 delta^2, then t^-2
        let a = 100.0;
        let level = a / 128f64.powi(3);
        let sigma = |t: f64| {
            if t <= 128.0 {
                a * t.powi(-3)
            } else if t <= 1024.0 {
                level
            } else {
                level * (1024.0 / t).powi(2)
            }
        };
        let (e, lv, verdict) = plateau_of(&study(sigma));
        let p = &e.parts[0];
        let r = p.range.as_ref().unwrap();
        assert!((r.lo / 128.0 - 1.0).abs() < 1e-9, "start {}", r.lo);
        assert!((r.hi / 1024.0 - 1.0).abs() < 1e-9, "end {}", r.hi);
        assert!((e.value.unwrap() - 3.0).abs() < 1e-9);
        let lv = lv.unwrap().value.unwrap();
        assert!(
            (lv / (level / (DELTA * DELTA)) - 1.0).abs() < 1e-6,
            "level {lv}"
        );
        assert!(
            matches!(&verdict, Verdict::Holds { finding } if finding.contains("3.0 octaves")),
            "{verdict:?}"
        );
    }

    #[test]
    fn a_pure_power_law_after_t1_has_no_plateau() {
        let (e, lv, verdict) = plateau_of(&study(|t: f64| 100.0 * t.powf(-2.2)));
        assert!(e.parts[0].range.is_none(), "{:?}", e.parts[0].range);
        assert_eq!(e.value, Some(0.0));
        assert!(lv.is_none());
        assert!(
            matches!(&verdict, Verdict::Fails { finding } if finding.contains("no window")),
            "{verdict:?}"
        );
    }
}
