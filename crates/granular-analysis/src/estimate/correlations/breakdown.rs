//! The Porod breakdown time `t_P` (`docs/correlations.md` §3): per case the time after
//! which the occupation length `L_phi(t)` exceeds [`BREAKDOWN_BOXES`] boxes at every
//! later observation, its ratio to `t1`, the line of `ln t_P` against `ln delta`, and
//! that line's slope against `t1`'s (`check_porod_t1_exponent`, the same realizations).
//!
//! **Every grid.** A study with several correlation grids gets `t_P` on each:
//! `porod_breakdown[<case>]` is the nominal grid's, `porod_breakdown[<case>:B<boxes>]`
//! a further grid's (the level is three boxes of that grid), with the grid's own line
//! `porod_breakdown_delta_exponent[B<boxes>]` and check
//! `check_porod_t1_exponent[B<boxes>]`. A `t_P` that is a property of the gas keeps
//! its value from grid to grid; one tied to the grid's resolution moves with `B`.
//!
//! **Interpolation.** `L_phi` is observed at discrete times, and `t_P` lies between
//! the last observation below the level and the next one (the bracket): it is placed
//! by log-log interpolation. The jackknife cannot see the error of that placing (every
//! replica has the same observation times), so it is carried as a systematic error: two
//! alternative rules ([`crate::estimate::systematic::ALTERNATIVE_RULES`]) put `t_P` at
//! the bracket's ends ([`crate::fit::porod::CrossingRule::Before`], [`crate::fit::porod::CrossingRule::After`]). The
//! crossing lies inside the bracket for certain, so these are the extreme placements
//! (linear interpolation, or any other, lies between them), and the systematic error,
//! the largest shift, is at least half the bracket and at most all of it: a factor
//! `2^(1/8)` at 8 observations per octave, 2 at powers of two (where two studies on
//! different grids of times can differ by far more than their statistical errors). The
//! derived ratio, line and check inherit it through the same alternative rules, so a
//! shift common to every delta moves the slope little.

use super::{BREAKDOWN_BOXES, CorrMeasure, box_width, tables_on};
use crate::data::correlations::Field;
use crate::estimate::choices::{Choice, Knob};
use crate::estimate::id::{EstimateId as I, Key};
use crate::estimate::pass::{Draft, Pass, derived};
use crate::estimate::selection::{Measure, Outcome, Rule};
use crate::estimate::types::{Flaw, Part};

/// The Porod breakdown estimates on every grid (module docs).
pub(super) fn breakdowns(a: &mut Pass<'_>) {
    let step: Vec<(String, f64)> = a
        .data
        .step_cases()
        .iter()
        .filter(|(c, _)| c.correlations.is_some())
        .map(|(c, d)| (c.name.clone(), *d))
        .collect();
    let mut grids: Vec<Option<usize>> = vec![None];
    for (c, _) in a.data.step_cases() {
        for g in &c.correlation_grids {
            if !grids.contains(&Some(g.boxes)) {
                grids.push(Some(g.boxes));
            }
        }
    }
    for grid in grids {
        let mut points = Vec::new();
        for (name, delta) in &step {
            points.extend(breakdown_time(a, name, *delta, grid));
            if grid.is_none() {
                ratio(a, name, *delta);
            }
        }
        breakdown_exponent(a, &points, grid);
        check(a, grid);
    }
}

/// The key of a case's (or a line's) estimate on `grid`.
fn on_grid(id: I, case: Option<&str>, grid: Option<usize>) -> Key {
    match (case, grid) {
        (None, None) => Key::from(id),
        (Some(c), None) => Key::of_case(id, c),
        (None, Some(b)) => Key::of_case(id, &format!("B{b}")),
        (Some(c), Some(b)) => Key::of_case(id, &format!("{c}:B{b}")),
    }
}

/// `t_P / t1` of a case (nominal grid).
fn ratio(a: &mut Pass<'_>, name: &str, delta: f64) {
    let (Some(t1), Some(tp)) = (
        a.get(Key::of_case(I::T1, name)).cloned(),
        a.get(Key::of_case(I::POROD_BREAKDOWN, name)).cloned(),
    ) else {
        return;
    };
    let (mut e, rule) = derived(
        I::POROD_BREAKDOWN_RATIO,
        &[&t1, &tp],
        |v| v[1] / v[0],
        "t_P / t1 on the same realizations (t1 from sigma)",
    );
    e.key = Key::of_case(I::POROD_BREAKDOWN_RATIO, name);
    e.symbol = format!("t_P/t1(delta={delta})");
    a.push(e, rule);
}

/// `check_porod_t1_exponent` on `grid`: the `t_P` line's slope minus `t1`'s.
fn check(a: &mut Pass<'_>, grid: Option<usize>) {
    let (Some(p), Some(t)) = (
        a.get(on_grid(I::POROD_BREAKDOWN_DELTA_EXPONENT, None, grid))
            .cloned(),
        a.get(I::T1_DELTA_EXPONENT).cloned(),
    ) else {
        return;
    };
    let (mut e, rule) = derived(
        I::CHECK_POROD_T1_EXPONENT,
        &[&p, &t],
        |v| v[0] - v[1],
        "porod_breakdown_delta_exponent - t1_delta_exponent (both on the same realizations)",
    );
    e.key = on_grid(I::CHECK_POROD_T1_EXPONENT, None, grid);
    if let Some(b) = grid {
        e.symbol = format!("{} (B = {b})", e.symbol);
    }
    a.push(e, rule);
}

/// `t_P[<case>]` on `grid`; returns `(delta, key, relative error)` of a case that has
/// one, a point of the line `ln t_P` against `ln delta`.
fn breakdown_time(
    a: &mut Pass<'_>,
    name: &str,
    delta: f64,
    grid: Option<usize>,
) -> Option<(f64, Key, f64)> {
    let key = on_grid(I::POROD_BREAKDOWN, Some(name), grid);
    let on = grid.map_or_else(String::new, |b| format!(" on the grid of {b} boxes"));
    let mut d = Draft::new(
        key.clone(),
        &format!(
            "time after which the occupation length L_phi(t) (first zero of C_phi){on} exceeds {BREAKDOWN_BOXES} boxes at every later observation (a gas of point clusters stays below one box), log-log interpolation between the bracketing observation times (their ends: the systematic variants)"
        ),
    );
    d.e.symbol = match grid {
        None => format!("t_P(delta={delta})"),
        Some(b) => format!("t_P(delta={delta}, B={b})"),
    };
    d.e.depends_on(Choice::Rule(Knob::BreakdownLevel));
    d.e.depends_on(Choice::Rule(Knob::BreakdownCrossing));
    let width = tables_on(a.data, name, Field::Occupation, grid)
        .ok()
        .and_then(|c| c.times().first().and_then(|&t| box_width(&c.at(t))));
    let mut point = None;
    match width {
        Some(w) => {
            let m = CorrMeasure::Breakdown {
                case: name.to_string(),
                field: Field::Occupation,
                level: BREAKDOWN_BOXES * w,
                grid,
                rule: a.cfg.breakdown_crossing,
            };
            match m.evaluate(a.data) {
                Ok((t, se)) => {
                    d.add(Part::new(Some(name), None, t, se), Measure::Correlation(m));
                    point = Some((delta, key, se / t));
                }
                Err(why) => d.skip(format!("{name}: {why}")),
            }
        }
        None => d.skip(format!("{name}: no occupation correlation table{on}")),
    }
    a.finish(d);
    point
}

/// `porod_breakdown_delta_exponent` on `grid`: the line through the breakdown times.
fn breakdown_exponent(a: &mut Pass<'_>, points: &[(f64, Key, f64)], grid: Option<usize>) {
    let mut d = Draft::new(
        on_grid(I::POROD_BREAKDOWN_DELTA_EXPONENT, None, grid),
        "weighted least-squares line of ln t_P vs ln delta over the step cases with a breakdown time",
    );
    if let Some(b) = grid {
        d.e.symbol = format!("{} (B = {b})", d.e.symbol);
    }
    if points.len() < 2 {
        d.e.insufficient(&format!(
            "{} delta(s) with a Porod breakdown time; the line needs two",
            points.len()
        ));
        a.push(d.e, Rule::Nothing);
        return;
    }
    let m = Measure::LineThrough {
        points: points.to_vec(),
    };
    let values = |k: &Key| a.value(k.clone());
    if let Ok(Outcome::Fit(f, _)) = m.evaluate(a.data, a.cfg, &values) {
        let mut p = Part::delta_line(points, &f, None);
        if points.len() < 3 {
            p.unreliable(
                Flaw::TooFewCurves,
                "only two deltas: the line is not tested".into(),
            );
        } else if f.weighted && f.chi2_dof() > crate::fit::chi2_dof_limit(f.dof) {
            p.unreliable(Flaw::PoorFit, format!("chi2/dof = {:.2}", f.chi2_dof()));
        }
        d.add(p, m);
    } else {
        d.skip("the breakdown times do not determine a line".into());
    }
    a.finish(d);
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::data::correlations::{
        BinnedRow, BinnedRows, CorrelationData, FieldTables, GridData,
    };
    use crate::data::{CaseData, StudyData};
    use crate::estimate::estimate_with;
    use crate::estimate::systematic::systematics;
    use crate::regime::AnalysisConfig;
    use granular_core::restitution::Law;

    /// Occupation correlations `C(r) = 1 - x/L(t)` (`x` the lag in spacings) with
    /// `L = c sqrt(t)` spacings, on a grid of boxes `width` spacings wide, observed at
    /// 8 times per octave from `t = 8`.
    fn occupation(c: f64, width: f64) -> CorrelationData {
        let mut rows = Vec::new();
        for i in 0..72 {
            let t = 8.0 * 2f64.powf(f64::from(i) / 8.0);
            let l = c * t.sqrt();
            for r in 0..200 {
                let x = f64::from(r) * width;
                rows.push(BinnedRow {
                    t,
                    lo: f64::from(r),
                    hi: f64::from(r),
                    x,
                    mean: 1.0 - x / l,
                    stderr: 1e-3,
                    count: 16.0,
                });
            }
        }
        let mut data = CorrelationData::default();
        data.fields[Field::Occupation as usize] = FieldTables {
            c: Some(BinnedRows { rows }),
            s: None,
        };
        data
    }

    /// Three deltas with `t_P = 36 (0.004/delta)^2` on unit boxes (`L_phi` crosses three
    /// spacings) and four times that on boxes two spacings wide (six spacings): a
    /// breakdown tied to the grid.
    fn study() -> StudyData {
        let cases = [0.002f64, 0.004, 0.008]
            .iter()
            .map(|&delta| {
                let law = Law::Step { r0: 0.1, delta };
                let mut case = CaseData::empty(&format!("delta_{delta}"), law);
                let c = 0.5 * delta / 0.004;
                case.correlations = Some(occupation(c, 1.0));
                case.correlation_grids.push(GridData {
                    boxes: 50,
                    data: occupation(c, 2.0),
                });
                case
            })
            .collect();
        StudyData {
            cases,
            dt: None,
            schedule_dt: None,
        }
    }

    #[test]
    fn t_p_on_every_grid_with_its_interpolation_as_a_systematic_error() {
        let data = study();
        let cfg = AnalysisConfig::default();
        let est = estimate_with(&data, &cfg);
        for (delta, tp) in [(0.002, 144.0), (0.004, 36.0), (0.008, 9.0)] {
            let name = format!("delta_{delta}");
            let nominal = est.value(Key::of_case(I::POROD_BREAKDOWN, &name));
            let coarse = est.value(Key::of_case(I::POROD_BREAKDOWN, &format!("{name}:B50")));
            // the first zero of a linear C is exact; t_P of L = c sqrt(t) is exact
            // under log-log interpolation
            if tp >= 8.0 * 1.1 {
                assert!((nominal.unwrap() / tp - 1.0).abs() < 1e-9, "{nominal:?}");
            }
            assert!(
                (coarse.unwrap() / (4.0 * tp) - 1.0).abs() < 1e-9,
                "{coarse:?}"
            );
        }
        // the line on the coarse grid: t_P ~ delta^-2
        let p = est.value(Key::of_case(I::POROD_BREAKDOWN_DELTA_EXPONENT, "B50"));
        assert!((p.unwrap() + 2.0).abs() < 1e-6, "{p:?}");
        // the systematic error of t_P: the bracket's ends, one step of 2^(1/8) at most
        let sys = systematics(&data, &cfg, &est);
        let key = Key::of_case(I::POROD_BREAKDOWN, "delta_0.004");
        let s = sys.iter().find(|s| s.id == key).unwrap();
        let shift = s.shift.unwrap().abs();
        let step = 2f64.powf(1.0 / 8.0);
        assert!(shift >= 36.0 * (step.sqrt() - 1.0) * 0.99, "{shift}");
        assert!(shift <= 36.0 * (step - 1.0) * 1.01, "{shift}");
        assert!(
            s.by.as_deref().unwrap().starts_with("t_P at the"),
            "{:?}",
            s.by
        );
        // nothing else moves it (no coarse-graining variant, every other rule idle)
        let others = (s.shifts.iter())
            .filter(|x| !x.choice.starts_with("t_P at the"))
            .map(|x| x.shift.abs())
            .fold(0.0, f64::max);
        assert!(others < 1e-9, "{others}");
    }
}
