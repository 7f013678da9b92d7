//! From block tallies to tables, with delete-one-block jackknife standard errors.
//!
//! Every table entry is a ratio `θ = c · Σ_g a_g / Σ_g b_g` of sums over the blocks `g`
//! (for a per-realization mean, `b` counts realizations; for a per-cluster mean, `b`
//! counts clusters). Its standard error is the jackknife over blocks:
//! `θ_{-g} = c (A - a_g) / (B - b_g)`, `stderr^2 = (G-1)/G Σ_g (θ_{-g} - θ̄)^2` over the
//! `G` blocks that hold at least one realization. The leave-one-out sums are formed
//! exactly, so tables are a pure function of the block tallies. The file layout is
//! documented in `docs/run-directory.md`.

use crate::correlations::tables::{CorrelationContext, correlation_tables};
use crate::exact::ExactSum;
use crate::rates::RatePlan;
use crate::table::Table;
use crate::table_id::{Layout, TableId};
use crate::tally::{SizeTally, Tally, TimeTally};
use std::collections::{BTreeMap, BTreeSet};

pub use crate::rate_tables::RateRows;

/// Logarithmic bins of cluster sizes (or aggregate masses): bin edges at
/// `round(2^(j/p))`, `p` bins per octave, so small sizes get a bin each.
///
/// ```
/// use granular_observe::tables::SizeBins;
/// let b = SizeBins::new(2);
/// assert_eq!(b.bins_up_to(10), vec![(1, 1), (2, 2), (3, 3), (4, 5), (6, 7), (8, 10)]);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct SizeBins {
    per_octave: u32,
}

impl SizeBins {
    /// Bins with `per_octave >= 1` bins per factor of two.
    #[must_use]
    pub fn new(per_octave: u32) -> Self {
        SizeBins {
            per_octave: per_octave.max(1),
        }
    }

    /// Inclusive bins `(lo, hi)` covering `1..=max` (the last bin may end past `max`).
    #[must_use]
    pub fn bins_up_to(&self, max: u32) -> Vec<(u32, u32)> {
        let mut edges: Vec<u32> = Vec::new();
        let mut j = 0u32;
        loop {
            let e = 2f64.powf(f64::from(j) / f64::from(self.per_octave)).round() as u32;
            if edges.last() != Some(&e) {
                edges.push(e);
            }
            if e > max {
                break;
            }
            j += 1;
        }
        edges.windows(2).map(|w| (w[0], w[1] - 1)).collect()
    }
}

/// What the tables need besides the tallies.
#[derive(Debug, Clone)]
pub struct Context<'a> {
    /// Observation times of the schedule.
    pub times: &'a [f64],
    /// The rate sets: the nominal one first, then one per coarse-graining variant.
    pub rates: Vec<RateRows>,
    /// Number of boxes `B`.
    pub boxes: usize,
    /// Ring length `L`.
    pub length: f64,
    /// Size bins.
    pub bins: SizeBins,
    /// The correlation grid, for a study that measures correlations.
    pub correlations: Option<CorrelationContext>,
}

pub(crate) fn exact_count(c: u64) -> ExactSum {
    let mut s = ExactSum::default();
    s.add(c as f64);
    s
}

/// A ratio estimate over blocks: `(mean, stderr)`.
pub(crate) fn ratio(
    blocks: &[&Tally],
    scale: f64,
    f: impl Fn(&Tally) -> (ExactSum, ExactSum),
) -> (f64, f64) {
    let parts: Vec<(ExactSum, ExactSum)> = blocks.iter().map(|b| f(b)).collect();
    let mut a = ExactSum::default();
    let mut b = ExactSum::default();
    for (x, y) in &parts {
        a.merge(x);
        b.merge(y);
    }
    let mean = if b.is_zero() {
        f64::NAN
    } else {
        scale * a.value() / b.value()
    };
    let g = parts.len();
    if g < 2 {
        return (mean, f64::NAN);
    }
    let mut loo = Vec::with_capacity(g);
    for (x, y) in &parts {
        let d = b.minus(y);
        if d.is_zero() {
            return (mean, f64::NAN);
        }
        loo.push(scale * a.minus(x).value() / d.value());
    }
    let avg = loo.iter().sum::<f64>() / g as f64;
    let var = loo.iter().map(|v| (v - avg).powi(2)).sum::<f64>() * (g as f64 - 1.0) / g as f64;
    (mean, var.sqrt())
}

#[inline]
pub(crate) fn tt(b: &Tally, i: usize) -> &TimeTally {
    &b.times[i]
}

pub(crate) fn realizations(t: &TimeTally) -> ExactSum {
    exact_count(t.realizations)
}

/// All tables of one case, named as in `docs/run-directory.md` (without `.csv`).
/// Blocks without realizations are ignored.
#[must_use]
pub fn case_tables(ctx: &Context<'_>, blocks: &[Tally]) -> Vec<(TableId, Table)> {
    tables_of(ctx, blocks.iter())
}

/// The tables of each coarse-graining variant of one case (its name: the directory
/// `tables/<case>/variants/<name>/`), in the study's order.
#[must_use]
pub fn variant_tables(ctx: &Context<'_>, blocks: &[Tally]) -> Vec<(String, Vec<(TableId, Table)>)> {
    variants_of(ctx, blocks.iter())
}

/// [`variant_tables`] with block `left_out` removed (a jackknife replica).
#[must_use]
pub fn replica_variant_tables(
    ctx: &Context<'_>,
    blocks: &[Tally],
    left_out: usize,
) -> Vec<(String, Vec<(TableId, Table)>)> {
    let kept = blocks
        .iter()
        .enumerate()
        .filter(|(g, _)| *g != left_out)
        .map(|(_, b)| b);
    variants_of(ctx, kept)
}

fn variants_of<'a>(
    ctx: &Context<'_>,
    blocks: impl Iterator<Item = &'a Tally>,
) -> Vec<(String, Vec<(TableId, Table)>)> {
    let live: Vec<&Tally> = blocks.filter(|b| b.realizations > 0).collect();
    ctx.rates
        .iter()
        .enumerate()
        .skip(1)
        .map(|(r, rows)| {
            let k = r - 1;
            let mut out = Vec::new();
            if rows.clusters {
                let clusters = clusters_of(k);
                out.extend(cluster_scalars(ctx, &live, &|x| {
                    clusters(x).map(|c| (c.clusters, c.largest_size, c.largest_sigma))
                }));
                out.extend(size_tables(ctx, &live, &|x| {
                    clusters(x).map(|c| &c.by_size)
                }));
            }
            out.extend(crate::rate_tables::rate_tables(ctx, rows, &live, &|x| {
                x.variants.get(k).map(|v| &v.transitions)
            }));
            (rows.name.clone().unwrap_or_default(), out)
        })
        .collect()
}

/// Variant `k`'s clusters at a time.
fn clusters_of(
    k: usize,
) -> impl for<'x> Fn(&'x TimeTally) -> Option<&'x crate::tally::ClusterTally> {
    move |x| x.variants.get(k).map(|v| &v.clusters)
}

/// A table of one value per observation time: `scale` times the per-realization mean of
/// `f` (times without realizations left out).
fn scalar_table(
    ctx: &Context<'_>,
    live: &[&Tally],
    scale: f64,
    f: &dyn Fn(&TimeTally) -> ExactSum,
) -> Table {
    let mut t = Table::new(Layout::Time.columns());
    for i in 0..ctx.times.len() {
        let r: u64 = live.iter().map(|b| tt(b, i).realizations).sum();
        if r == 0 {
            continue;
        }
        let (m, s) = ratio(live, scale, |b| (f(tt(b, i)), realizations(tt(b, i))));
        t.push(vec![ctx.times[i], m, s, r as f64]);
    }
    t
}

/// At one time: Σ clusters, Σ largest size, Σ largest sigma.
type ClusterSums = (u64, u64, ExactSum);

/// The cluster count per box and the largest cluster's size and sigma, from `f`:
/// (clusters, Σ largest size, Σ largest sigma) at a time.
fn cluster_scalars(
    ctx: &Context<'_>,
    live: &[&Tally],
    f: &dyn Fn(&TimeTally) -> Option<ClusterSums>,
) -> Vec<(TableId, Table)> {
    let part = |x: &TimeTally, k: usize| -> ExactSum {
        f(x).map_or_else(ExactSum::default, |(c, size, sigma)| match k {
            0 => exact_count(c),
            1 => exact_count(size),
            _ => sigma,
        })
    };
    vec![
        (
            TableId::ClusterCount,
            scalar_table(ctx, live, 1.0 / ctx.boxes as f64, &|x| part(x, 0)),
        ),
        (
            TableId::LargestSize,
            scalar_table(ctx, live, 1.0, &|x| part(x, 1)),
        ),
        (
            TableId::LargestSigma,
            scalar_table(ctx, live, 1.0, &|x| part(x, 2)),
        ),
    ]
}

/// The tables with block `left_out` removed: a delete-one-block jackknife replica, for
/// uncertainties of quantities derived from several table entries (fits, collapses).
#[must_use]
pub fn replica_tables(
    ctx: &Context<'_>,
    blocks: &[Tally],
    left_out: usize,
) -> Vec<(TableId, Table)> {
    tables_of(
        ctx,
        blocks
            .iter()
            .enumerate()
            .filter(|(g, _)| *g != left_out)
            .map(|(_, b)| b),
    )
}

fn tables_of<'a>(
    ctx: &Context<'_>,
    blocks: impl Iterator<Item = &'a Tally>,
) -> Vec<(TableId, Table)> {
    let live: Vec<&Tally> = blocks.filter(|b| b.realizations > 0).collect();
    let mut out = vec![(
        TableId::Energy,
        scalar_table(ctx, &live, 1.0, &|x| x.energy),
    )];
    for (k, id) in [
        TableId::CollisionsTotal,
        TableId::CollisionsElastic,
        TableId::CollisionsInelastic,
    ]
    .into_iter()
    .enumerate()
    {
        out.push((
            id,
            scalar_table(ctx, &live, 1.0, &|x| exact_count(x.collisions[k])),
        ));
    }
    out.extend(cluster_scalars(ctx, &live, &|x| {
        Some((x.clusters, x.largest_size, x.largest_sigma))
    }));
    out.extend(size_tables(ctx, &live, &|x| Some(&x.by_size)));
    if let Some(rows) = ctx.rates.first() {
        out.extend(crate::rate_tables::rate_tables(ctx, rows, &live, &|x| {
            Some(&x.transitions)
        }));
    }
    let sticky = live
        .iter()
        .any(|b| b.times.iter().any(|x| x.aggregates > 0));
    if sticky {
        out.extend(aggregate_tables(ctx, &live));
    }
    if let Some(cc) = &ctx.correlations {
        out.extend(correlation_tables(cc, ctx.times, &live));
    }
    out
}

/// Sums over blocks of `f` at time `i`.
fn total(live: &[&Tally], i: usize, f: &dyn Fn(&TimeTally) -> u64) -> u64 {
    live.iter().map(|b| f(tt(b, i))).sum()
}

/// `N(m, t)` per box, `<sigma>` and `<u_c^2>` per exact size and per size bin, from the
/// clusters by size that `sizes` picks at a time.
fn size_tables(
    ctx: &Context<'_>,
    live: &[&Tally],
    sizes: &dyn Fn(&TimeTally) -> Option<&BTreeMap<u32, SizeTally>>,
) -> Vec<(TableId, Table)> {
    let by = |x: &TimeTally, m: u32| sizes(x).and_then(|s| s.get(&m)).copied();
    let mut number = Table::new(Layout::Size.columns());
    let (mut sigma, mut uc2) = (number.clone(), number.clone());
    let mut number_b = Table::new(Layout::Binned.columns());
    let (mut sigma_b, mut uc2_b) = (number_b.clone(), number_b.clone());
    let per_box = 1.0 / ctx.boxes as f64;
    for i in 0..ctx.times.len() {
        let t = ctx.times[i];
        let ms: BTreeSet<u32> = live
            .iter()
            .flat_map(|b| sizes(tt(b, i)).into_iter().flat_map(|s| s.keys().copied()))
            .collect();
        for &m in &ms {
            let count = total(live, i, &|x| by(x, m).map_or(0, |s| s.clusters));
            let (mean, se) = ratio(live, per_box, |b| {
                let x = tt(b, i);
                (
                    exact_count(by(x, m).map_or(0, |s| s.clusters)),
                    realizations(x),
                )
            });
            number.push(vec![t, f64::from(m), mean, se, count as f64]);
            for (table, pick) in [(&mut sigma, 0), (&mut uc2, 1)] {
                let (mean, se) = ratio(live, 1.0, |b| match by(tt(b, i), m) {
                    Some(s) => (
                        if pick == 0 { s.sigma } else { s.uc2 },
                        exact_count(s.clusters),
                    ),
                    None => (ExactSum::default(), ExactSum::default()),
                });
                table.push(vec![t, f64::from(m), mean, se, count as f64]);
            }
        }
        let Some(&max) = ms.iter().next_back() else {
            continue;
        };
        for (lo, hi) in ctx.bins.bins_up_to(max) {
            let range = |x: &TimeTally| -> Vec<(u32, SizeTally)> {
                sizes(x).map_or_else(Vec::new, |s| {
                    s.range(lo..=hi).map(|(m, v)| (*m, *v)).collect()
                })
            };
            let in_bin = |x: &TimeTally| range(x).iter().map(|(_, s)| s.clusters).sum::<u64>();
            let count = total(live, i, &in_bin);
            if count == 0 {
                continue;
            }
            let weighted: f64 = (live.iter().flat_map(|b| range(tt(b, i))))
                .map(|(m, s)| f64::from(m) * s.clusters as f64)
                .sum();
            let width = f64::from(hi - lo + 1);
            let (mean, se) = ratio(live, 1.0 / (ctx.boxes as f64 * width), |b| {
                (exact_count(in_bin(tt(b, i))), realizations(tt(b, i)))
            });
            let head = [t, f64::from(lo), f64::from(hi), weighted / count as f64];
            number_b.push([&head[..], &[mean, se, count as f64]].concat());
            for (table, pick) in [(&mut sigma_b, 0), (&mut uc2_b, 1)] {
                let (mean, se) = ratio(live, 1.0, |b| {
                    let mut a = ExactSum::default();
                    for (_, s) in range(tt(b, i)) {
                        a.merge(if pick == 0 { &s.sigma } else { &s.uc2 });
                    }
                    (a, exact_count(in_bin(tt(b, i))))
                });
                table.push([&head[..], &[mean, se, count as f64]].concat());
            }
        }
    }
    vec![
        (TableId::ClusterNumber, number),
        (TableId::Sigma, sigma),
        (TableId::Uc2, uc2),
        (TableId::ClusterNumberBinned, number_b),
        (TableId::SigmaBinned, sigma_b),
        (TableId::Uc2Binned, uc2_b),
    ]
}

/// The sticky gas's aggregates: density, `N(M, t)` by mass and per mass bin.
fn aggregate_tables(ctx: &Context<'_>, live: &[&Tally]) -> Vec<(TableId, Table)> {
    let per_length = 1.0 / ctx.length;
    let density = scalar_table(ctx, live, per_length, &|x| exact_count(x.aggregates));
    let mut agg = Table::new(Layout::Mass.columns());
    let mut agg_b = Table::new(Layout::Binned.columns());
    for i in 0..ctx.times.len() {
        let t = ctx.times[i];
        let masses: BTreeSet<u32> = live
            .iter()
            .flat_map(|b| tt(b, i).aggregate_masses.keys().copied())
            .collect();
        for &m in &masses {
            let count = total(live, i, &|x| {
                x.aggregate_masses.get(&m).copied().unwrap_or(0)
            });
            let (mean, se) = ratio(live, per_length, |b| {
                let x = tt(b, i);
                (
                    exact_count(x.aggregate_masses.get(&m).copied().unwrap_or(0)),
                    realizations(x),
                )
            });
            agg.push(vec![t, f64::from(m), mean, se, count as f64]);
        }
        let Some(&max) = masses.iter().next_back() else {
            continue;
        };
        for (lo, hi) in ctx.bins.bins_up_to(max) {
            let in_bin = |x: &TimeTally| {
                x.aggregate_masses
                    .range(lo..=hi)
                    .map(|(_, c)| *c)
                    .sum::<u64>()
            };
            let count = total(live, i, &in_bin);
            if count == 0 {
                continue;
            }
            let weighted: f64 = live
                .iter()
                .flat_map(|b| tt(b, i).aggregate_masses.range(lo..=hi))
                .map(|(m, c)| f64::from(*m) * *c as f64)
                .sum();
            let width = f64::from(hi - lo + 1);
            let (mean, se) = ratio(live, per_length / width, |b| {
                let x = tt(b, i);
                (exact_count(in_bin(x)), realizations(x))
            });
            let head = [t, f64::from(lo), f64::from(hi), weighted / count as f64];
            agg_b.push([&head[..], &[mean, se, count as f64]].concat());
        }
    }
    vec![
        (TableId::AggregateDensity, density),
        (TableId::AggregateNumber, agg),
        (TableId::AggregateNumberBinned, agg_b),
    ]
}

impl Context<'_> {
    /// The rate sets of `plan` (its nominal set and variants) as table rows.
    #[must_use]
    pub fn rate_rows(plan: &RatePlan) -> Vec<RateRows> {
        plan.sets()
            .iter()
            .enumerate()
            .map(|(k, set)| {
                let variant = k.checked_sub(1).map(|v| plan.variants()[v]);
                RateRows {
                    name: variant.map(|v| v.name()),
                    dt: set.spec().dt,
                    spans: (0..set.rows()).map(|i| set.span(i)).collect(),
                    clusters: variant.is_some_and(|v| v.clusters().is_some()),
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jackknife_of_a_mean_is_the_standard_error() {
        // G blocks of one realization each: the jackknife SE of a mean equals s / sqrt(G).
        let xs = [1.0, 2.0, 4.0, 8.0, 16.0];
        let blocks: Vec<Tally> = xs
            .iter()
            .map(|&x| {
                let mut t = Tally::new(1);
                t.realizations = 1;
                t.times[0].realizations = 1;
                t.times[0].energy.add(x);
                t
            })
            .collect();
        let ctx = Context {
            times: &[1.0],
            rates: Vec::new(),
            boxes: 1,
            length: 1.0,
            bins: SizeBins::new(4),
            correlations: None,
        };
        let tables = case_tables(&ctx, &blocks);
        let energy = &tables
            .iter()
            .find(|(n, _)| *n == TableId::Energy)
            .unwrap()
            .1;
        let row = &energy.rows[0];
        let mean = xs.iter().sum::<f64>() / 5.0;
        let s2 = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 4.0;
        assert!((row[1] - mean).abs() < 1e-12);
        assert!(
            (row[2] - (s2 / 5.0).sqrt()).abs() < 1e-12,
            "{} vs {}",
            row[2],
            (s2 / 5.0).sqrt()
        );
        assert_eq!(row[3], 5.0);
    }

    #[test]
    fn single_block_has_no_error_bar() {
        let mut t = Tally::new(1);
        t.realizations = 1;
        t.times[0].realizations = 1;
        let (m, s) = ratio(&[&t], 1.0, |b| {
            (exact_count(3), exact_count(b.times[0].realizations))
        });
        assert_eq!(m, 3.0);
        assert!(s.is_nan());
    }
}
