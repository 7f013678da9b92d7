//! The comparison across families: the estimates every family of a study makes (the
//! step law at several `r0`, at several `N`, the smooth law beside it), side by side,
//! and whether they are one number.
//!
//! Each family is analysed on its own (`DIR/families/<key>/`); this reads the outputs of
//! all of them, one row per estimate its estimate family lists as compared
//! ([`crate::estimate::Family::compared`]; a per-case estimate, `t1`, one row per
//! `delta`). A row holds every family's value with its statistical and systematic
//! errors and a verdict: **the same within errors** when every pair of families is
//! within [`SAME_WITHIN`] combined standard deviations (statistical and systematic
//! errors of both in quadrature), **differs** otherwise, with the largest pairwise
//! distance and the pair. For families that differ in `N`, each family's sticky control
//! (the sticky gas of the same `N` through the same estimator over the same windows) is
//! beside it, so a trend the sticky gas shares reads as a correction to scaling, not a
//! disagreement; with three sizes or more, the slope of the estimate against `ln N`
//! (weighted by the combined errors, Birge-scaled) for both.

use serde::Serialize;

use super::{AnalysisOutput, Row};
use crate::data::StudyData;
use crate::data::families::CaseFamily;
use crate::data::text::short;
use crate::estimate::{EstimateId, FAMILIES, Key, Status};
use crate::fit::{LogPoint, wls};

/// Combined standard deviations within which two families' values are the same.
pub const SAME_WITHIN: f64 = 2.0;

/// One family as the comparison names it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FamilyColumn {
    /// Its key (`step_r0_0.3`, `step_r0_0.1_n_100000`): its directory under `families/`.
    pub key: String,
    /// Its law's name.
    pub law: String,
    /// Its `r0` (step and smooth laws).
    pub r0: Option<f64>,
    /// Its `N`.
    pub particles: Option<u64>,
    /// Its sticky control's case, if it has one.
    pub control: Option<String>,
}

/// One family's value of one estimate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Cell {
    /// The estimate.
    pub value: f64,
    /// Its statistical error (jackknife, else fit-based).
    pub stat: Option<f64>,
    /// Its systematic error.
    pub syst: Option<f64>,
    /// Determined or unreliable.
    pub status: Status,
}

impl Cell {
    /// The combined error: statistical and systematic in quadrature (`None` without a
    /// statistical error).
    #[must_use]
    pub fn combined(&self) -> Option<f64> {
        let stat = self.stat.filter(|s| s.is_finite())?;
        let syst = self.syst.filter(|s| s.is_finite()).unwrap_or(0.0);
        Some(stat.hypot(syst))
    }

    fn of(r: &Row) -> Option<Cell> {
        Some(Cell {
            value: r.value.filter(|v| v.is_finite())?,
            stat: r.uncertainty,
            syst: r.systematic,
            status: r.status,
        })
    }
}

/// Whether the families' values are one number.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "verdict", rename_all = "snake_case")]
pub enum Agreement {
    /// Every pair within [`SAME_WITHIN`] combined standard deviations.
    Same {
        /// The largest pairwise distance in combined standard deviations.
        sigma: f64,
        /// The pair at that distance (family keys).
        between: [String; 2],
        /// Families with a value left out of the pairs, each with why.
        left_out: Vec<String>,
    },
    /// Some pair farther apart.
    Differs {
        /// The largest pairwise distance in combined standard deviations.
        sigma: f64,
        /// The pair at that distance (family keys).
        between: [String; 2],
        /// Families with a value left out of the pairs, each with why.
        left_out: Vec<String>,
    },
    /// Fewer than two families with a value and an error.
    NotComparable {
        /// Why.
        reason: String,
    },
}

/// A line fitted to an estimate against `ln N`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LnSlope {
    /// d(estimate) / d ln N.
    pub slope: f64,
    /// Its standard error.
    pub se: f64,
    /// Sizes behind it.
    pub points: usize,
}

/// One estimate across the families.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AcrossRow {
    /// The estimate (`x1`; `t1[delta=0.004]` for a per-case one).
    pub estimate: String,
    /// Its symbol.
    pub symbol: String,
    /// Each family's value, in the order of [`Across::families`].
    pub values: Vec<Option<Cell>>,
    /// Each family's sticky control on the same estimator and windows.
    pub sticky: Vec<Option<Cell>>,
    /// Whether the values are one number.
    pub agreement: Agreement,
    /// The slope of the values against `ln N` (families that differ only in `N`, three
    /// sizes or more).
    pub ln_n_slope: Option<LnSlope>,
    /// The same for the sticky controls.
    pub sticky_ln_n_slope: Option<LnSlope>,
}

/// The comparison of a study's families (`analysis.json`'s `across`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Across {
    /// What the families differ in: `r0`, `N`, `law` (and `chi` for the others).
    pub differ_in: Vec<String>,
    /// The families, in study order.
    pub families: Vec<FamilyColumn>,
    /// [`SAME_WITHIN`].
    pub same_within_sigma: f64,
    /// One row per compared estimate (per `delta` for a per-case one).
    pub rows: Vec<AcrossRow>,
}

/// One family's analysis, as the comparison reads it.
#[derive(Debug)]
pub struct FamilyResult<'a> {
    /// The family.
    pub family: &'a CaseFamily,
    /// Its data (for the `delta` of its cases).
    pub data: &'a StudyData,
    /// Its analysis.
    pub out: &'a AnalysisOutput,
}

/// The comparison of `results` (two families at least; `None` with fewer).
#[must_use]
pub fn compare(results: &[FamilyResult<'_>]) -> Option<Across> {
    if results.len() < 2 {
        return None;
    }
    let families: Vec<FamilyColumn> = results
        .iter()
        .map(|r| FamilyColumn {
            key: r.family.key.clone(),
            law: r.family.law.to_string(),
            r0: r.family.r0,
            particles: r.family.particles,
            control: r.family.control.clone(),
        })
        .collect();
    let differ_in = differ_in(&families);
    let by_size = differ_in == ["N"];
    let mut rows = Vec::new();
    for id in FAMILIES.iter().flat_map(|f| f.compared.iter().copied()) {
        let global = results.iter().any(|r| r.out.row(id).is_some());
        if global {
            rows.push(global_row(id, results, by_size));
        } else {
            rows.extend(per_delta_rows(id, results));
        }
    }
    Some(Across {
        differ_in,
        families,
        same_within_sigma: SAME_WITHIN,
        rows,
    })
}

/// The attributes whose values are not all alike.
fn differ_in(families: &[FamilyColumn]) -> Vec<String> {
    let differs =
        |f: &dyn Fn(&FamilyColumn) -> String| families.iter().any(|c| f(c) != f(&families[0]));
    let mut out = Vec::new();
    if differs(&|c| format!("{:?}", c.r0)) {
        out.push("r0".to_string());
    }
    if differs(&|c| format!("{:?}", c.particles)) {
        out.push("N".to_string());
    }
    if differs(&|c| c.law.clone()) {
        out.push("law".to_string());
    }
    // what remains is in the key (chi, say)
    let named = |c: &FamilyColumn| format!("{:?} {:?} {}", c.r0, c.particles, c.law);
    let keys_differ = families
        .iter()
        .any(|c| c.key != families[0].key && named(c) == named(&families[0]));
    if keys_differ {
        out.push("chi".to_string());
    }
    out
}

fn global_row(id: EstimateId, results: &[FamilyResult<'_>], by_size: bool) -> AcrossRow {
    let values: Vec<Option<Cell>> = results
        .iter()
        .map(|r| r.out.row(id).and_then(Cell::of))
        .collect();
    let sticky: Vec<Option<Cell>> = results
        .iter()
        .map(|r| {
            let control = r.family.control.as_deref()?;
            r.out.row(Key::of_case(id, control)).and_then(Cell::of)
        })
        .collect();
    let symbol = (results.iter())
        .find_map(|r| r.out.row(id).map(|row| row.symbol.clone()))
        .unwrap_or_default();
    finish(
        id.name().to_string(),
        symbol,
        values,
        sticky,
        results,
        by_size,
    )
}

/// One row per `delta` of a per-case estimate (`t1[<case>]`).
fn per_delta_rows(id: EstimateId, results: &[FamilyResult<'_>]) -> Vec<AcrossRow> {
    let mut deltas: Vec<f64> = results
        .iter()
        .flat_map(|r| (r.data.cases.iter()).filter(|c| r.family.cases.contains(&c.name)))
        .filter_map(crate::data::CaseData::delta)
        .collect();
    deltas.sort_by(f64::total_cmp);
    deltas.dedup();
    let mut out = Vec::new();
    for delta in deltas {
        let values: Vec<Option<Cell>> = (results.iter())
            .map(|r| row_at(r, id, delta).and_then(Cell::of))
            .collect();
        if values.iter().all(Option::is_none) {
            continue;
        }
        let symbol = (results.iter())
            .find_map(|r| row_at(r, id, delta).map(|row| row.symbol.clone()))
            .unwrap_or_default();
        let sticky = vec![None; results.len()];
        let name = format!("{}[delta={}]", id.name(), short(delta));
        out.push(finish(name, symbol, values, sticky, results, false));
    }
    out
}

/// Family `r`'s row of the per-case estimate `id` at `delta`.
fn row_at<'a>(r: &FamilyResult<'a>, id: EstimateId, delta: f64) -> Option<&'a Row> {
    let case = r
        .data
        .cases
        .iter()
        .find(|c| r.family.cases.contains(&c.name) && c.delta().is_some_and(|d| d == delta))?;
    r.out.row(Key::of_case(id, &case.name))
}

fn finish(
    estimate: String,
    symbol: String,
    values: Vec<Option<Cell>>,
    sticky: Vec<Option<Cell>>,
    results: &[FamilyResult<'_>],
    by_size: bool,
) -> AcrossRow {
    let keys: Vec<&str> = results.iter().map(|r| r.family.key.as_str()).collect();
    let sizes: Vec<Option<u64>> = results.iter().map(|r| r.family.particles).collect();
    let slope = |cells: &[Option<Cell>]| by_size.then(|| ln_n_slope(cells, &sizes)).flatten();
    AcrossRow {
        estimate,
        symbol,
        agreement: agreement(&values, &keys),
        ln_n_slope: slope(&values),
        sticky_ln_n_slope: slope(&sticky),
        values,
        sticky,
    }
}

/// Why a family's value does not enter the pairs: no statistical error, a value its
/// own analysis did not determine, or a combined error wider than
/// `max(25% of the value, 0.1)` (the claims' rule: agreement within it would mean
/// nothing). `None` when it enters.
fn left_out_because(c: &Cell) -> Option<&'static str> {
    let Some(sd) = c.combined() else {
        return Some("no statistical error");
    };
    if c.status != Status::Ok {
        Some("unreliable")
    } else if sd > (0.25 * c.value.abs()).max(0.1) {
        Some("error above max(25% of the value, 0.1)")
    } else {
        None
    }
}

/// The largest pairwise distance in combined standard deviations, and its verdict,
/// over the families whose values are determined and resolved (see
/// `left_out_because`; the others are named).
#[must_use]
pub fn agreement(values: &[Option<Cell>], keys: &[&str]) -> Agreement {
    let usable: Vec<(usize, f64, f64)> = values
        .iter()
        .enumerate()
        .filter_map(|(k, c)| {
            let c = c.as_ref().filter(|c| left_out_because(c).is_none())?;
            Some((k, c.value, c.combined()?))
        })
        .collect();
    let valued = values.iter().filter(|c| c.is_some()).count();
    let left_out: Vec<String> = (values.iter().zip(keys))
        .filter_map(|(c, k)| Some(format!("{k} ({})", left_out_because(c.as_ref()?)?)))
        .collect();
    if usable.len() < 2 {
        return Agreement::NotComparable {
            reason: if valued == 0 {
                format!("no family has a value (of {})", values.len())
            } else {
                format!(
                    "{valued} of {} families have a value, {} determined with a resolving error{}",
                    values.len(),
                    usable.len(),
                    if left_out.is_empty() {
                        String::new()
                    } else {
                        format!(" (without {})", left_out.join(", "))
                    }
                )
            },
        };
    }
    let mut worst: Option<(f64, usize, usize)> = None;
    for (i, a) in usable.iter().enumerate() {
        for b in &usable[i + 1..] {
            let s = a.2.hypot(b.2);
            let d = if s > 0.0 {
                (a.1 - b.1).abs() / s
            } else if a.1 == b.1 {
                0.0
            } else {
                f64::INFINITY
            };
            if worst.is_none_or(|w| d > w.0) {
                worst = Some((d, a.0, b.0));
            }
        }
    }
    let Some((sigma, i, j)) = worst else {
        return Agreement::NotComparable {
            reason: "no pair".into(),
        };
    };
    let between = [keys[i].to_string(), keys[j].to_string()];
    if sigma <= SAME_WITHIN {
        Agreement::Same {
            sigma,
            between,
            left_out,
        }
    } else {
        Agreement::Differs {
            sigma,
            between,
            left_out,
        }
    }
}

/// The weighted line of the values against `ln N`, with three distinct sizes or more.
#[must_use]
pub fn ln_n_slope(cells: &[Option<Cell>], sizes: &[Option<u64>]) -> Option<LnSlope> {
    let pts: Vec<(f64, f64, f64)> = cells
        .iter()
        .zip(sizes)
        .filter_map(|(c, n)| {
            let c = c.as_ref()?;
            let n = (*n)? as f64;
            let sd = c.combined().filter(|s| *s > 0.0)?;
            Some((n.ln(), c.value, sd))
        })
        .collect();
    let mut xs: Vec<u64> = pts.iter().map(|p| p.0.to_bits()).collect();
    xs.sort_unstable();
    xs.dedup();
    if xs.len() < 3 {
        return None;
    }
    // the weighted line of the fit layer (its error scaled by the Birge ratio)
    let line: Vec<LogPoint> = (pts.iter())
        .map(|&(lx, ly, sd)| LogPoint { lx, ly, sd })
        .collect();
    let f = wls(&line)?;
    Some(LnSlope {
        slope: f.slope,
        se: f.slope_se,
        points: pts.len(),
    })
}

/// The verdict in words.
#[must_use]
pub fn agreement_text(a: &Agreement) -> String {
    let without = |left_out: &[String]| {
        if left_out.is_empty() {
            String::new()
        } else {
            format!("; without {}", left_out.join(", "))
        }
    };
    match a {
        Agreement::Same {
            sigma,
            between,
            left_out,
        } => format!(
            "the same within errors (largest distance {sigma:.1} sigma, {} vs {}{})",
            between[0],
            between[1],
            without(left_out)
        ),
        Agreement::Differs {
            sigma,
            between,
            left_out,
        } => format!(
            "differs: {sigma:.1} sigma between {} and {}{}",
            between[0],
            between[1],
            without(left_out)
        ),
        Agreement::NotComparable { reason } => format!("not comparable: {reason}"),
    }
}

/// The report's section, empty without a comparison.
#[must_use]
pub fn section(out: &AnalysisOutput) -> String {
    let Some(a) = &out.across else {
        return String::new();
    };
    let by_size = a.differ_in.iter().any(|d| d == "N");
    let mut s = String::from("## Across families\n\n");
    s.push_str(&format!(
        "The study's families differ in {}; each is analysed on its own under `families/<key>/`. Every estimate below is one family's value ± its statistical error ± its systematic error. *Verdict*: the largest distance between two families' values in combined standard deviations (the statistical and systematic errors of both in quadrature), *the same within errors* up to {SAME_WITHIN}, else *differs*, over the families whose value is determined with a combined error below max(25% of it, 0.1) (agreement within a wider error would mean nothing; the others are named after the verdict); *unreliable* marks a value its own analysis did not determine.",
        a.differ_in.join(", ")
    ));
    if by_size {
        s.push_str(" Beside each value, the sticky control of the same N through the same estimator over the same windows: a value that moves with N as the sticky gas's does is a correction to scaling the two share, not a disagreement. *Slope vs ln N*: a weighted line through the sizes (three or more), for the inelastic gas and the sticky control.");
    }
    s.push_str("\n\n");
    let mut head = vec!["estimate".to_string()];
    head.extend(a.families.iter().map(|f| f.key.clone()));
    head.push("verdict".into());
    if by_size {
        head.push("slope vs ln N (inelastic; sticky)".into());
    }
    s.push_str(&format!("| {} |\n", head.join(" | ")));
    s.push_str(&format!("|{}\n", " --- |".repeat(head.len())));
    for r in &a.rows {
        let mut cells = vec![format!("{} ({})", r.estimate, r.symbol.replace('|', "\\|"))];
        for (v, st) in r.values.iter().zip(&r.sticky) {
            let mut c = cell_text(v.as_ref());
            if by_size && let Some(st) = st {
                c.push_str(&format!("; sticky {}", cell_text(Some(st))));
            }
            cells.push(c);
        }
        cells.push(agreement_text(&r.agreement));
        if by_size {
            let t = |x: Option<LnSlope>| {
                x.map_or("—".into(), |x| super::pm(Some(x.slope), Some(x.se)))
            };
            cells.push(format!("{}; {}", t(r.ln_n_slope), t(r.sticky_ln_n_slope)));
        }
        s.push_str(&format!("| {} |\n", cells.join(" | ")));
    }
    s.push('\n');
    s
}

fn cell_text(c: Option<&Cell>) -> String {
    let Some(c) = c else {
        return "—".into();
    };
    let mut t = super::markdown::pm2(Some(c.value), c.stat, c.syst);
    if c.status != Status::Ok {
        t.push_str(" (unreliable)");
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cell(value: f64, stat: f64, syst: f64) -> Option<Cell> {
        Some(Cell {
            value,
            stat: Some(stat),
            syst: Some(syst),
            status: Status::Ok,
        })
    }

    /// The verdict follows the largest pair, in statistical and systematic errors
    /// combined; without two values with errors there is none.
    #[test]
    fn the_largest_pair_decides_in_combined_sigma() {
        let keys = ["a", "b", "c"];
        // 0.09 apart, combined sqrt(0.03^2 + 0.04^2 + 0 + 0) = 0.05: 1.8 sigma
        let same = agreement(&[cell(1.0, 0.03, 0.04), cell(1.09, 0.0, 0.0), None], &keys);
        assert!(
            matches!(&same, Agreement::Same { sigma, between, .. } if (sigma - 1.8).abs() < 1e-9 && between == &["a".to_string(), "b".to_string()]),
            "{same:?}"
        );
        let differs = agreement(
            &[
                cell(1.0, 0.03, 0.0),
                cell(1.05, 0.03, 0.0),
                cell(1.3, 0.04, 0.0),
            ],
            &keys,
        );
        assert!(
            matches!(&differs, Agreement::Differs { sigma, between, .. } if (sigma - 6.0).abs() < 1e-9 && between[1] == "c"),
            "{differs:?}"
        );
        let thin = agreement(&[cell(1.0, 0.1, 0.0), None, None], &keys);
        assert!(matches!(thin, Agreement::NotComparable { .. }));
        // a value without a statistical error is left out of the pairs, and said so
        let mut bare = cell(5.0, 0.0, 0.0);
        if let Some(c) = bare.as_mut() {
            c.stat = None;
        }
        let some = agreement(&[cell(1.0, 0.1, 0.0), bare, cell(1.1, 0.1, 0.0)], &keys);
        assert!(
            matches!(&some, Agreement::Same { left_out, .. } if left_out == &["b (no statistical error)".to_string()]),
            "{some:?}"
        );
        assert!(agreement_text(&some).ends_with("; without b (no statistical error))"));
        // an unreliable value, or one whose error is wider than a quarter of it, is left
        // out too: two values 1.3 apart within errors of 1.0 are not "the same"
        let mut unreliable = cell(5.0, 0.1, 0.0);
        if let Some(c) = unreliable.as_mut() {
            c.status = Status::Unreliable;
        }
        let wide = agreement(
            &[cell(1.0, 0.1, 0.0), cell(2.3, 0.3, 1.0), unreliable],
            &keys,
        );
        assert!(
            matches!(&wide, Agreement::NotComparable { reason } if reason.contains("b (error above max(25% of the value, 0.1)), c (unreliable)")),
            "{wide:?}"
        );
    }

    /// A line through three sizes recovers its slope against ln N; two sizes give none.
    #[test]
    fn the_slope_against_ln_n() {
        let sizes = [Some(1000), Some(10_000), Some(100_000)];
        let cells: Vec<Option<Cell>> = sizes
            .iter()
            .map(|n| cell(0.5 + 0.02 * (n.unwrap_or(1) as f64).ln(), 0.01, 0.0))
            .collect();
        let s = ln_n_slope(&cells, &sizes).unwrap_or_else(|| panic!("a slope"));
        assert!((s.slope - 0.02).abs() < 1e-9, "{s:?}");
        assert!(s.se > 0.0 && s.points == 3);
        assert!(ln_n_slope(&cells[..2], &sizes[..2]).is_none());
    }
}
