//! The tables of one set of transition rates (SPEC §3): `W(m -> m'; t)`, the
//! fragmentation rate `W_f(m, t)` and the split fraction, per exact size and per size
//! bin. The row of base time `t` averages every interval of the set's row
//! ([`crate::rates`]) and says which: its intervals cover `[t_from, t_to]`.
//!
//! `W(m -> m') dt` is the fraction of the size-`m` clusters of the row's start frames
//! whose successor has size `m'`; `W_f = Σ_{m' < m} W(m -> m')` (paper eq. 4).

use crate::table::Table;
use crate::table_id::{Layout, TableId};
use crate::tables::{Context, exact_count, ratio, tt};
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

/// A closure whose result borrows from its argument (for the borrow checker).
fn picker<F: for<'x> Fn(&'x Tally) -> Option<&'x Transitions>>(f: F) -> F {
    f
}

/// The rate tables of `rows`, from the transitions `get` picks at a time.
#[must_use]
pub fn rate_tables(
    ctx: &Context<'_>,
    rows: &RateRows,
    live: &[&Tally],
    get: &dyn Fn(&TimeTally) -> Option<&Transitions>,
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
        let at = picker(|b: &Tally| get(tt(b, i)));
        let one = |b: &Tally, m: u32| at(b).and_then(|x| x.get(&m)).cloned().unwrap_or_default();
        let ms: BTreeSet<u32> = (live.iter())
            .flat_map(|b| at(b).into_iter().flat_map(|x| x.keys().copied()))
            .collect();
        for &m in &ms {
            let count: u64 = live.iter().map(|b| seen(&one(b, m))).sum();
            let targets: BTreeSet<u32> =
                live.iter().flat_map(|b| one(b, m).to.into_keys()).collect();
            let row =
                |mean: f64, se: f64| [&head[..], &[f64::from(m), mean, se, count as f64]].concat();
            for &target in &targets {
                let (mean, se) = ratio(live, rate, |b| {
                    let x = one(b, m);
                    (
                        exact_count(x.to.get(&target).copied().unwrap_or(0)),
                        exact_count(seen(&x)),
                    )
                });
                let r = [
                    &head[..],
                    &[f64::from(m), f64::from(target), mean, se, count as f64],
                ]
                .concat();
                trans.push(r);
            }
            let (mean, se) = ratio(live, rate, |b| {
                let x = one(b, m);
                (exact_count(fragmented(m, &x)), exact_count(seen(&x)))
            });
            frag.push(row(mean, se));
            let (mean, se) = ratio(live, 1.0, |b| {
                let x = one(b, m);
                (exact_count(x.split), exact_count(seen(&x)))
            });
            split.push(row(mean, se));
        }
        let Some(&max) = ms.iter().next_back() else {
            continue;
        };
        for (lo, hi) in ctx.bins.bins_up_to(max) {
            let sum_bin = |b: &Tally, f: &dyn Fn(u32, &TransitionTally) -> u64| -> u64 {
                at(b).map_or(0, |x| x.range(lo..=hi).map(|(m, tr)| f(*m, tr)).sum())
            };
            let count: u64 = live.iter().map(|b| sum_bin(b, &|_, tr| seen(tr))).sum();
            if count == 0 {
                continue;
            }
            let weighted: f64 = (live.iter())
                .flat_map(|b| at(b).into_iter().flat_map(|x| x.range(lo..=hi)))
                .map(|(m, tr)| f64::from(*m) * seen(tr) as f64)
                .sum();
            let bin = [f64::from(lo), f64::from(hi), weighted / count as f64];
            let row =
                |mean: f64, se: f64| [&head[..], &bin[..], &[mean, se, count as f64]].concat();
            let (mean, se) = ratio(live, rate, |b| {
                (
                    exact_count(sum_bin(b, &fragmented)),
                    exact_count(sum_bin(b, &|_, tr| seen(tr))),
                )
            });
            frag_b.push(row(mean, se));
            let (mean, se) = ratio(live, 1.0, |b| {
                (
                    exact_count(sum_bin(b, &|_, tr| tr.split)),
                    exact_count(sum_bin(b, &|_, tr| seen(tr))),
                )
            });
            split_b.push(row(mean, se));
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
