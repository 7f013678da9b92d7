//! Fragmentation rates (the paper's eq. 12, Figs. 5-6):
//! `W_f(t,m) = m^eta f_w(t / m^(x2/x1))` at fixed `delta`.
//!
//! | id | estimator | data used |
//! | --- | --- | --- |
//! | `eta` | 1-D collapse over sizes of `W_f m^-eta` vs `t m^-c`, `c = x2/x1` | sizes `>= min_collapse_size`, the fragmentation regime `t >= t1(delta, m)`, points with `>= min_events` fragmentations |
//!
//! The rates themselves, `W(m -> m'; t)`, are tested in [`master`]: the paper's eq. 3
//! integrated from the measured `N(m, t0)` against the measured `N(m, t)`.

pub mod master;

use super::choices::{Choice, Knob};
use super::claims::Claim;
use super::id::EstimateId as I;
use super::id::{Declaration, EstimateId, paper};
use super::pass::{Candidate, CollapseRequest, Draft, Pass};
use super::selection::{CurveRef, Linear, Output, Rule};
use super::types::{Kind, Range};
use crate::collapse::ParamRange;
use crate::data::{BinnedTable, CaseData, Curve, same};
use crate::regime::bin_size;
use crate::regime::rules::crossover_time_of;
use crate::regime::series::{Qty, Source, tables, usable};

/// The estimates of this family, each declared once.
impl EstimateId {
    /// `eta` of the `W_f` collapse.
    pub const ETA: EstimateId = EstimateId::declare(&Declaration {
        name: "eta",
        symbol: "eta",
        relation: "W_f(t,m) = m^eta f_w(t / m^(x2/x1)) at fixed delta",
        kind: Kind::Exponent,
        paper: paper(0.5, None, "Fig. 6 inset"),
        form: None,
    });
    /// `S` of the `W_f` collapse at `eta = 0.5`, `x2/x1 = 0.88` (Fig. 6 inset).
    pub const PAPER_ETA: EstimateId = EstimateId::declare(&Declaration {
        name: "paper_eta",
        symbol: "S (Fig. 6, eta = 0.5)",
        relation: "W_f m^-0.5 vs t m^-0.88 at fixed delta collapses",
        kind: Kind::Test,
        paper: None,
        form: Some((-0.88, -0.5)),
    });
}

/// The estimates of this family, in report order.
pub(crate) const ESTIMATES: [EstimateId; 2] = [EstimateId::ETA, EstimateId::PAPER_ETA];

/// The paper's claims this family tests.
pub(crate) const CLAIMS: [Claim; 1] = [Claim {
    statement: "W_f(t, m) = m^eta f_w(t / m^(x2/x1)) at fixed delta, eta = 0.5",
    figure: "Fig. 6 inset, eq. 12",
    estimate: I::ETA,
    test: Some(I::PAPER_ETA),
}];

/// The fragmentation family: `eta`.
pub(crate) fn estimate(a: &mut Pass<'_>) {
    eta(a);
}

fn eta(a: &mut Pass<'_>) {
    let mut d = Draft::new(
        I::ETA,
        "1-D collapse over sizes (logarithmic bins, m >= min_collapse_size) of ln(W_f m^-eta) vs ln(t m^-c) with c = x2/x1 from the sigma collapse, eta in [-3, 3]; each curve in its fragmentation regime t >= t1(delta, m) (sigma(m) < delta^2 for good: where W_f rises), points with >= min_events fragmentations; per step case, combined",
    );
    // the regions start at t1(delta, m); the points need min_events fragmentations
    d.e.depends_on(Choice::Rule(Knob::CrossoverRule));
    d.e.depends_on(Choice::Rule(Knob::MinEvents));
    let Some(c) = a.get(I::X2_OVER_X1).cloned() else {
        return;
    };
    let Some(cv) = c.value else {
        d.e.insufficient("needs x2/x1 from the sigma collapse");
        a.push(d.e, Rule::Nothing);
        return;
    };
    d.uses(&c);
    let ref_case = a.nearest_case(a.cfg.fragmentation_delta);
    let mut reference = None;
    for (case, _) in a.data.step_cases() {
        let candidates = frag_candidates(a, case);
        if candidates.is_empty() {
            d.skip(format!("{}: no fragmentation data", case.name));
            continue;
        }
        let request = CollapseRequest {
            candidates,
            params: vec![ParamRange::new("eta", -3.0, 3.0)],
            gx: Linear::of(I::X2_OVER_X1, |c| -c, [0.0, 0.0]),
            gy: Linear::fixed(0.0, [-1.0, 0.0]),
            variable: "t",
        };
        match a.collapse(request) {
            Ok(col) => {
                let (mut p, measure) = col.part(Output::Param(0), Some(&case.name), None);
                p.other.push(("c".into(), cv));
                let ms: Vec<f64> = col.regions.iter().map(|r| r.param).collect();
                p.range = Some(Range {
                    variable: "m".into(),
                    lo: ms.iter().copied().fold(f64::INFINITY, f64::min),
                    hi: ms.iter().copied().fold(0.0, f64::max),
                    points: col.result.quality.points,
                });
                d.add(p, measure);
                if ref_case.as_deref() == Some(case.name.as_str()) {
                    reference = Some(col);
                }
            }
            Err(why) => d.skip(format!("{}: {why}", case.name)),
        }
    }
    a.finish(d);
    a.paper_test(
        I::PAPER_ETA,
        reference.as_ref(),
        (ref_case.as_deref(), None),
    );
}

/// `W_f` curves of one case for the collapse over sizes: the logarithmic bins (or
/// exact sizes without them) with `m >= min_collapse_size`, each from `t1(delta, m)`
/// on, with only the points where at least `min_events` fragmentations were seen.
fn frag_candidates(a: &Pass<'_>, case: &CaseData) -> Vec<Candidate> {
    match &case.fragmentation_binned {
        Some(b) => thinned(binned_candidates(a, case, b), a.cfg.size_ratio),
        None => spread(
            thinned(exact_candidates(a, case), a.cfg.size_ratio),
            a.cfg.max_sizes,
        ),
    }
}

/// Keeps candidates at least `ratio` apart in size.
fn thinned(cands: Vec<Candidate>, ratio: f64) -> Vec<Candidate> {
    let mut kept: Vec<Candidate> = Vec::new();
    for c in cands {
        if kept.last().is_none_or(|l| c.param >= l.param * ratio) {
            kept.push(c);
        }
    }
    kept
}

/// At most `max` candidates, spread evenly over the list.
fn spread(kept: Vec<Candidate>, max: usize) -> Vec<Candidate> {
    if kept.len() <= max || max < 2 {
        return kept;
    }
    let n = kept.len();
    let idx: Vec<usize> = (0..max).map(|i| (i * (n - 1)) / (max - 1)).collect();
    kept.into_iter()
        .enumerate()
        .filter(|(i, _)| idx.contains(i))
        .map(|(_, c)| c)
        .collect()
}

/// The candidate of `W_f` at `src` (representative size `m`), from `t1(delta, m)` on;
/// `None` without a crossover.
fn candidate(
    a: &Pass<'_>,
    case: &CaseData,
    src: Source,
    m: f64,
    curve: &Curve,
) -> Option<Candidate> {
    let t1 = crossover_time_of(case, src, a.cfg).ok()?.0;
    let dt = a.data.dt.unwrap_or(1.0);
    let only = curve
        .iter()
        .filter(|s| s.mean * dt * s.count >= a.cfg.min_events)
        .map(|s| s.x)
        .collect();
    Some(Candidate {
        param: m,
        label: src.label(),
        curve: CurveRef::Sized {
            case: case.name.clone(),
            qty: Qty::Frag,
            src,
        },
        lo: t1,
        hi: f64::INFINITY,
        only: Some(only),
    })
}

fn binned_candidates(a: &Pass<'_>, case: &CaseData, b: &BinnedTable) -> Vec<Candidate> {
    let mut bins: Vec<(f64, f64)> = b.rows.iter().map(|r| (r.m_lo, r.m_hi)).collect();
    bins.sort_by(|x, y| x.0.total_cmp(&y.0));
    bins.dedup_by(|x, y| same(x.0, y.0));
    let mut out = Vec::new();
    for (lo, hi) in bins {
        let mut sizes: Vec<f64> = b
            .rows
            .iter()
            .filter(|r| same(r.m_lo, lo))
            .map(bin_size)
            .collect();
        sizes.sort_by(f64::total_cmp);
        let m = sizes.get(sizes.len() / 2).copied().unwrap_or(lo);
        if m < a.cfg.min_collapse_size {
            continue;
        }
        if let Some(c) = candidate(a, case, Source::Bin(lo, hi), m, &b.containing(lo)) {
            out.push(c);
        }
    }
    out
}

fn exact_candidates(a: &Pass<'_>, case: &CaseData) -> Vec<Candidate> {
    let (Some(table), _) = tables(case, Qty::Frag) else {
        return Vec::new();
    };
    let dt = a.data.dt.unwrap_or(1.0);
    let mut out = Vec::new();
    for m in table.sizes() {
        if m < a.cfg.min_collapse_size {
            continue;
        }
        let curve = table.at_size(m);
        let with_events: Curve = curve
            .iter()
            .copied()
            .filter(|s| s.mean * dt * s.count >= a.cfg.min_events)
            .collect();
        if usable(&with_events, a.cfg).len() < a.cfg.min_curve_points {
            continue;
        }
        if let Some(c) = candidate(a, case, Source::Exact(m), m, &curve) {
            out.push(c);
        }
    }
    out
}
