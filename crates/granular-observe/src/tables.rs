//! From block tallies to tables, with delete-one-block jackknife standard errors.
//!
//! Every table entry is a ratio `θ = c · Σ_g a_g / Σ_g b_g` of sums over the blocks `g`
//! (for a per-realization mean, `b` counts realizations; for a per-cluster mean, `b`
//! counts clusters). Its standard error is the jackknife over blocks:
//! `θ_{-g} = c (A - a_g) / (B - b_g)`, `stderr^2 = (G-1)/G Σ_g (θ_{-g} - θ̄)^2` over the
//! `G` blocks that hold at least one realization ([`crate::jackknife`]). The
//! leave-one-out sums are formed exactly, so tables are a pure function of the block
//! tallies. The file layout is
//! documented in `docs/run-directory.md`.

use crate::correlations::tables::{
    CorrelationContext, correlation_tables, grid_correlation_tables,
};
use crate::exact::ExactSum;
use crate::jackknife;
use crate::rates::RatePlan;
use crate::table::Table;
use crate::table_id::{Layout, TableId};
use crate::tally::{ClusterTally, SizeTally, Tally, TimeTally};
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
    /// The further correlation grids, in the study's order (empty with one grid).
    pub correlation_grids: Vec<CorrelationContext>,
}

pub(crate) fn exact_count(c: u64) -> ExactSum {
    let mut s = ExactSum::default();
    s.add(c as f64);
    s
}

/// A ratio estimate over blocks, `scale * Σ a / Σ b`: `(mean, stderr)`
/// ([`jackknife::ratio`]).
pub(crate) fn ratio(
    blocks: &[&Tally],
    scale: f64,
    f: impl Fn(&Tally) -> (ExactSum, ExactSum),
) -> (f64, f64) {
    let parts: Vec<(ExactSum, ExactSum)> = blocks.iter().map(|b| f(b)).collect();
    jackknife::ratio(&parts, |a, b| scale * a / b)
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

/// The correlation tables of each further grid of one case, with its number of boxes
/// (the directory `tables/<case>/correlations_B<boxes>/`), in the study's order.
/// `left_out`: a block removed (a jackknife replica).
#[must_use]
pub fn grid_tables(
    ctx: &Context<'_>,
    blocks: &[Tally],
    left_out: Option<usize>,
) -> Vec<(usize, Vec<(TableId, Table)>)> {
    let live: Vec<&Tally> = (blocks.iter().enumerate())
        .filter(|&(g, b)| Some(g) != left_out && b.realizations > 0)
        .map(|(_, b)| b)
        .collect();
    (ctx.correlation_grids.iter().enumerate())
        .map(|(g, cc)| {
            let tables = grid_correlation_tables(cc, ctx.times, &live, g);
            (cc.spec.boxes, tables)
        })
        .collect()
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
    let live = &live[..];
    let scalar = |id, scale, f: &dyn Fn(&TimeTally) -> ExactSum| scalar(ctx, live, id, scale, f);
    let mut out = vec![
        scalar(TableId::Energy, 1.0, &|x| x.energy),
        scalar(TableId::CollisionsTotal, 1.0, &|x| {
            exact_count(x.collisions[0])
        }),
        scalar(TableId::CollisionsElastic, 1.0, &|x| {
            exact_count(x.collisions[1])
        }),
        scalar(TableId::CollisionsInelastic, 1.0, &|x| {
            exact_count(x.collisions[2])
        }),
    ];
    out.extend(cluster_tables(ctx, live, &|x| Clusters::Nominal(x)));
    if let Some(rows) = ctx.rates.first() {
        out.extend(crate::rate_tables::rate_tables(ctx, rows, live, &|x| {
            Some(&x.transitions)
        }));
    }
    // sticky gas aggregates
    if live
        .iter()
        .any(|b| b.times.iter().any(|x| x.aggregates > 0))
    {
        out.push(scalar(TableId::AggregateDensity, 1.0 / ctx.length, &|x| {
            exact_count(x.aggregates)
        }));
        out.extend(aggregate_tables(ctx, live));
    }
    if let Some(cc) = &ctx.correlations {
        out.extend(correlation_tables(cc, ctx.times, live));
    }
    out
}

fn variants_of<'a>(
    ctx: &Context<'_>,
    blocks: impl Iterator<Item = &'a Tally>,
) -> Vec<(String, Vec<(TableId, Table)>)> {
    let live: Vec<&Tally> = blocks.filter(|b| b.realizations > 0).collect();
    let live = &live[..];
    (ctx.rates.iter().enumerate().skip(1))
        .map(|(r, rows)| {
            let k = r - 1;
            let mut out = Vec::new();
            if rows.clusters {
                out.extend(cluster_tables(ctx, live, &|x| {
                    Clusters::Variant(x.variants.get(k).map(|v| &v.clusters))
                }));
            }
            out.extend(crate::rate_tables::rate_tables(ctx, rows, live, &|x| {
                x.variants.get(k).map(|v| &v.transitions)
            }));
            (rows.name.clone().unwrap_or_default(), out)
        })
        .collect()
}

/// The clusters of one coarse graining at a time: the nominal ones (a time's own
/// fields) or a separator variant's ([`ClusterTally`], absent where it has none).
pub(crate) enum Clusters<'t> {
    /// The time's nominal clusters.
    Nominal(&'t TimeTally),
    /// A variant's clusters.
    Variant(Option<&'t ClusterTally>),
}

impl<'t> Clusters<'t> {
    /// Σ clusters, Σ largest size, Σ largest sigma.
    fn sums(&self) -> (u64, u64, ExactSum) {
        match self {
            Clusters::Nominal(x) => (x.clusters, x.largest_size, x.largest_sigma),
            Clusters::Variant(Some(c)) => (c.clusters, c.largest_size, c.largest_sigma),
            Clusters::Variant(None) => (0, 0, ExactSum::default()),
        }
    }

    /// The clusters by size.
    fn by_size(&self) -> Option<&'t BTreeMap<u32, SizeTally>> {
        match self {
            Clusters::Nominal(x) => Some(&x.by_size),
            Clusters::Variant(c) => c.map(|c| &c.by_size),
        }
    }
}

/// The cluster count per box, the largest cluster's size and sigma, and the per-size
/// tables of the clusters `pick` chooses at a time.
fn cluster_tables(
    ctx: &Context<'_>,
    live: &[&Tally],
    pick: &dyn for<'t> Fn(&'t TimeTally) -> Clusters<'t>,
) -> Vec<(TableId, Table)> {
    let scalar = |id, scale, f: &dyn Fn(&TimeTally) -> ExactSum| scalar(ctx, live, id, scale, f);
    let mut out = vec![
        scalar(TableId::ClusterCount, 1.0 / ctx.boxes as f64, &|x| {
            exact_count(pick(x).sums().0)
        }),
        scalar(TableId::LargestSize, 1.0, &|x| {
            exact_count(pick(x).sums().1)
        }),
        scalar(TableId::LargestSigma, 1.0, &|x| pick(x).sums().2),
    ];
    out.extend(size_tables(ctx, live, &|x| pick(x).by_size()));
    out
}

/// `Σ_g f(block g at time i)`.
pub(crate) fn total(live: &[&Tally], i: usize, f: &dyn Fn(&TimeTally) -> u64) -> u64 {
    live.iter().map(|b| f(tt(b, i))).sum()
}

/// A per-realization scalar: `scale * Σ f / Σ realizations` at every time with a
/// realization.
fn scalar(
    ctx: &Context<'_>,
    live: &[&Tally],
    id: TableId,
    scale: f64,
    f: &dyn Fn(&TimeTally) -> ExactSum,
) -> (TableId, Table) {
    let mut t = Table::new(Layout::Time.columns());
    for (i, &time) in ctx.times.iter().enumerate() {
        let r = total(live, i, &|x| x.realizations);
        if r == 0 {
            continue;
        }
        let (m, s) = ratio(live, scale, |b| (f(tt(b, i)), realizations(tt(b, i))));
        t.push(vec![time, m, s, r as f64]);
    }
    (id, t)
}

/// One logarithmic bin of keys (sizes, masses) at one time, with samples in it.
pub(crate) struct Bin {
    pub(crate) lo: u32,
    pub(crate) hi: u32,
    /// Samples (clusters, aggregates) in the bin, over all blocks.
    pub(crate) count: u64,
    /// The row's first columns: `t, m_lo, m_hi, m_mean` (the sample-weighted mean key).
    pub(crate) head: [f64; 4],
}

impl Bin {
    /// The row `head, mean, stderr, count`.
    pub(crate) fn row(&self, (mean, se): (f64, f64)) -> Vec<f64> {
        [&self.head[..], &[mean, se, self.count as f64]].concat()
    }
}

/// The bins of keys `1..=max` at time `i` that hold samples: `in_bin(x, lo, hi)` lists
/// the `(key, samples)` of a block's tally `x` with keys in `lo..=hi`.
pub(crate) fn bins<'t, I>(
    ctx: &Context<'_>,
    live: &[&'t Tally],
    i: usize,
    max: u32,
    in_bin: impl Fn(&'t TimeTally, u32, u32) -> I,
) -> Vec<Bin>
where
    I: Iterator<Item = (u32, u64)>,
{
    let mut out = Vec::new();
    for (lo, hi) in ctx.bins.bins_up_to(max) {
        let count: u64 = live
            .iter()
            .map(|b| in_bin(tt(b, i), lo, hi).map(|(_, c)| c).sum::<u64>())
            .sum();
        if count == 0 {
            continue;
        }
        let weighted: f64 = live
            .iter()
            .flat_map(|b| in_bin(tt(b, i), lo, hi))
            .map(|(m, c)| f64::from(m) * c as f64)
            .sum();
        let head = [
            ctx.times[i],
            f64::from(lo),
            f64::from(hi),
            weighted / count as f64,
        ];
        out.push(Bin {
            lo,
            hi,
            count,
            head,
        });
    }
    out
}

/// The clusters of sizes `lo..=hi` in `sizes`, `(size, clusters)`.
fn clusters_in(
    sizes: Option<&BTreeMap<u32, SizeTally>>,
    lo: u32,
    hi: u32,
) -> impl Iterator<Item = (u32, u64)> + '_ {
    sizes
        .into_iter()
        .flat_map(move |s| s.range(lo..=hi).map(|(m, s)| (*m, s.clusters)))
}

/// The aggregates of masses `lo..=hi`, `(mass, aggregates)`.
fn aggregates_in(x: &TimeTally, lo: u32, hi: u32) -> impl Iterator<Item = (u32, u64)> + '_ {
    x.aggregate_masses.range(lo..=hi).map(|(m, c)| (*m, *c))
}

/// The clusters by size a [`Clusters`] pick gives at a time.
type SizesOf<'f> = dyn for<'t> Fn(&'t TimeTally) -> Option<&'t BTreeMap<u32, SizeTally>> + 'f;

/// `N(m,t)`, `<sigma>(m,t)`, `<u_c^2>(m,t)`, exact and binned, of the clusters by size
/// that `sizes` picks at a time.
fn size_tables(ctx: &Context<'_>, live: &[&Tally], sizes: &SizesOf<'_>) -> Vec<(TableId, Table)> {
    let per_box = 1.0 / ctx.boxes as f64;
    let mut number = Table::new(Layout::Size.columns());
    let mut sigma = number.clone();
    let mut uc2 = number.clone();
    let mut number_b = Table::new(Layout::Binned.columns());
    let mut sigma_b = number_b.clone();
    let mut uc2_b = number_b.clone();
    let pick = |s: &SizeTally, k: usize| if k == 0 { s.sigma } else { s.uc2 };
    let of = |x: &TimeTally, m: u32| sizes(x).and_then(|s| s.get(&m)).copied();
    for (i, &t) in ctx.times.iter().enumerate() {
        let ms: BTreeSet<u32> = live
            .iter()
            .flat_map(|b| sizes(tt(b, i)).into_iter().flat_map(|s| s.keys().copied()))
            .collect();
        let clusters = |x: &TimeTally, m: u32| of(x, m).map_or(0, |s| s.clusters);
        for &m in &ms {
            let count = total(live, i, &|x| clusters(x, m)) as f64;
            let (mean, se) = ratio(live, per_box, |b| {
                (exact_count(clusters(tt(b, i), m)), realizations(tt(b, i)))
            });
            number.push(vec![t, f64::from(m), mean, se, count]);
            for (k, table) in [&mut sigma, &mut uc2].into_iter().enumerate() {
                let (mean, se) = ratio(live, 1.0, |b| match of(tt(b, i), m) {
                    Some(s) => (pick(&s, k), exact_count(s.clusters)),
                    None => (ExactSum::default(), ExactSum::default()),
                });
                table.push(vec![t, f64::from(m), mean, se, count]);
            }
        }
        let Some(&max) = ms.iter().next_back() else {
            continue;
        };
        let in_bin = |x: &TimeTally, lo: u32, hi: u32| -> u64 {
            clusters_in(sizes(x), lo, hi).map(|(_, c)| c).sum()
        };
        for bin in bins(ctx, live, i, max, |x, lo, hi| clusters_in(sizes(x), lo, hi)) {
            let width = f64::from(bin.hi - bin.lo + 1);
            number_b.push(bin.row(ratio(live, 1.0 / (ctx.boxes as f64 * width), |b| {
                (
                    exact_count(in_bin(tt(b, i), bin.lo, bin.hi)),
                    realizations(tt(b, i)),
                )
            })));
            for (k, table) in [&mut sigma_b, &mut uc2_b].into_iter().enumerate() {
                table.push(bin.row(ratio(live, 1.0, |b| {
                    let mut a = ExactSum::default();
                    for (_, s) in sizes(tt(b, i))
                        .into_iter()
                        .flat_map(|s| s.range(bin.lo..=bin.hi))
                    {
                        a.merge(&pick(s, k));
                    }
                    (a, exact_count(in_bin(tt(b, i), bin.lo, bin.hi)))
                })));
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

/// Sticky gas: `N(M,t)` of aggregates per unit length, exact and binned.
fn aggregate_tables(ctx: &Context<'_>, live: &[&Tally]) -> Vec<(TableId, Table)> {
    let per_length = 1.0 / ctx.length;
    let mut agg = Table::new(Layout::Mass.columns());
    let mut agg_b = Table::new(Layout::Binned.columns());
    for (i, &t) in ctx.times.iter().enumerate() {
        let masses: BTreeSet<u32> = live
            .iter()
            .flat_map(|b| tt(b, i).aggregate_masses.keys().copied())
            .collect();
        let of_mass = |x: &TimeTally, m: u32| x.aggregate_masses.get(&m).copied().unwrap_or(0);
        for &m in &masses {
            let count = total(live, i, &|x| of_mass(x, m));
            let (mean, se) = ratio(live, per_length, |b| {
                let x = tt(b, i);
                (exact_count(of_mass(x, m)), realizations(x))
            });
            agg.push(vec![t, f64::from(m), mean, se, count as f64]);
        }
        let Some(&max) = masses.iter().next_back() else {
            continue;
        };
        for bin in bins(ctx, live, i, max, aggregates_in) {
            let width = f64::from(bin.hi - bin.lo + 1);
            agg_b.push(bin.row(ratio(live, per_length / width, |b| {
                let x = tt(b, i);
                let c: u64 = aggregates_in(x, bin.lo, bin.hi).map(|(_, c)| c).sum();
                (exact_count(c), realizations(x))
            })));
        }
    }
    vec![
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
            correlation_grids: Vec::new(),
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
