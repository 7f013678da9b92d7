//! The tables of one set of transition rates (SPEC §3): `W(m -> m'; t)`, the
//! fragmentation rate `W_f(m, t)` and the split fraction, per exact size and per size
//! bin. The row of base time `t` averages every interval of the set's row
//! ([`crate::rates`]) and says which: its intervals cover `[t_from, t_to]`.
//!
//! `W(m -> m') dt` is the fraction of the size-`m` clusters of the row's start frames
//! whose successor has size `m'`; `W_f = Σ_{m' < m} W(m -> m')` (paper eq. 4).

use crate::table::Table;
use crate::table_id::{Layout, TableId};
use crate::tables::{Context, bins, exact_count, ratio, total, tt};
use crate::tally::{Tally, TimeTally, TransitionTally};
use std::collections::{BTreeMap, BTreeSet};

/// One rate set as the tables see it.
#[derive(Debug, Clone, PartialEq)]
pub struct RateRows {
    /// The variant's name (`None` for the nominal rates).
    pub name: Option<String>,
    /// Its transition interval.
    pub dt: f64,
    /// Per schedule time: `(t_from, t_to, intervals)` of its row, `None` where it has
    /// no row.
    pub spans: Vec<Option<(f64, f64, u32)>>,
    /// Whether the variant has cluster tables of its own (a separator variant).
    pub clusters: bool,
}

type Transitions = BTreeMap<u32, TransitionTally>;

/// Clusters seen (the sum of the successor counts).
fn seen(x: &TransitionTally) -> u64 {
    x.to.values().sum()
}

/// Size-`m` clusters whose successor is smaller.
fn fragmented(m: u32, x: &TransitionTally) -> u64 {
    x.to.range(..m).map(|(_, c)| *c).sum()
}

/// The clusters of sizes `lo..=hi` whose successor was seen, `(size, clusters)`.
fn successors_in(
    t: Option<&Transitions>,
    lo: u32,
    hi: u32,
) -> impl Iterator<Item = (u32, u64)> + '_ {
    t.into_iter()
        .flat_map(move |t| t.range(lo..=hi).map(|(m, tr)| (*m, seen(tr))))
}

/// The transitions a rate set records at a time.
type TransitionsOf<'f> = dyn for<'t> Fn(&'t TimeTally) -> Option<&'t Transitions> + 'f;

/// The rate tables of `rows`, from the transitions `get` picks at a time.
#[must_use]
pub fn rate_tables(
    ctx: &Context<'_>,
    rows: &RateRows,
    live: &[&Tally],
    get: &TransitionsOf<'_>,
) -> Vec<(TableId, Table)> {
    let mut trans = Table::new(Layout::Transitions.columns());
    let mut frag = Table::new(Layout::Rates.columns());
    let mut split = frag.clone();
    let mut frag_b = Table::new(Layout::RatesBinned.columns());
    let mut split_b = frag_b.clone();
    let rate = 1.0 / rows.dt;
    for i in 0..ctx.times.len() {
        let Some((from, to, _)) = rows.spans.get(i).copied().flatten() else {
            continue;
        };
        let head = [ctx.times[i], from, to];
        let one = |b: &Tally, m: u32| {
            get(tt(b, i))
                .and_then(|x| x.get(&m))
                .cloned()
                .unwrap_or_default()
        };
        let ms: BTreeSet<u32> = (live.iter())
            .flat_map(|b| get(tt(b, i)).into_iter().flat_map(|x| x.keys().copied()))
            .collect();
        for &m in &ms {
            let count = total(live, i, &|x| get(x).and_then(|t| t.get(&m)).map_or(0, seen)) as f64;
            let targets: BTreeSet<u32> =
                live.iter().flat_map(|b| one(b, m).to.into_keys()).collect();
            for &target in &targets {
                let (mean, se) = ratio(live, rate, |b| {
                    let x = one(b, m);
                    let c = x.to.get(&target).copied().unwrap_or(0);
                    (exact_count(c), exact_count(seen(&x)))
                });
                trans.push(
                    [
                        &head[..],
                        &[f64::from(m), f64::from(target), mean, se, count],
                    ]
                    .concat(),
                );
            }
            let row =
                |(mean, se): (f64, f64)| [&head[..], &[f64::from(m), mean, se, count]].concat();
            frag.push(row(ratio(live, rate, |b| {
                let x = one(b, m);
                (exact_count(fragmented(m, &x)), exact_count(seen(&x)))
            })));
            split.push(row(ratio(live, 1.0, |b| {
                let x = one(b, m);
                (exact_count(x.split), exact_count(seen(&x)))
            })));
        }
        let Some(&max) = ms.iter().next_back() else {
            continue;
        };
        for bin in bins(ctx, live, i, max, |x, lo, hi| successors_in(get(x), lo, hi)) {
            let sum = |x: &TimeTally, f: &dyn Fn(u32, &TransitionTally) -> u64| -> u64 {
                get(x).map_or(0, |t| {
                    t.range(bin.lo..=bin.hi).map(|(m, tr)| f(*m, tr)).sum()
                })
            };
            let parts = |b: &Tally, f: &dyn Fn(u32, &TransitionTally) -> u64| {
                let x = tt(b, i);
                (
                    exact_count(sum(x, f)),
                    exact_count(sum(x, &|_, tr| seen(tr))),
                )
            };
            // the bin's row with the span after its time: t, t_from, t_to, m_lo, ...
            let row = |v: (f64, f64)| {
                let r = bin.row(v);
                [&head[..], &r[1..]].concat()
            };
            frag_b.push(row(ratio(live, rate, |b| parts(b, &fragmented))));
            split_b.push(row(ratio(live, 1.0, |b| parts(b, &|_, tr| tr.split))));
        }
    }
    vec![
        (TableId::Transitions, trans),
        (TableId::Fragmentation, frag),
        (TableId::Split, split),
        (TableId::FragmentationBinned, frag_b),
        (TableId::SplitBinned, split_b),
    ]
}
