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
    let mut t = RateTablesOf {
        trans: Table::new(Layout::Transitions.columns()),
        frag: Table::new(Layout::Rates.columns()),
        split: Table::new(Layout::Rates.columns()),
        frag_b: Table::new(Layout::RatesBinned.columns()),
        split_b: Table::new(Layout::RatesBinned.columns()),
    };
    let rate = 1.0 / rows.dt;
    for i in 0..ctx.times.len() {
        let Some((from, to, _)) = rows.spans.get(i).copied().flatten() else {
            continue;
        };
        let head = [ctx.times[i], from, to];
        let ms: BTreeSet<u32> = (live.iter())
            .flat_map(|b| get(tt(b, i)).into_iter().flat_map(|x| x.keys().copied()))
            .collect();
        for &m in &ms {
            t.size_rows(live, (i, head, m), rate, get);
        }
        if let Some(&max) = ms.iter().next_back() {
            t.bin_rows(ctx, live, (i, head, max), rate, get);
        }
    }
    vec![
        (TableId::Transitions, t.trans),
        (TableId::Fragmentation, t.frag),
        (TableId::Split, t.split),
        (TableId::FragmentationBinned, t.frag_b),
        (TableId::SplitBinned, t.split_b),
    ]
}

/// The five tables of one rate set, filled row by row.
struct RateTablesOf {
    trans: Table,
    frag: Table,
    split: Table,
    frag_b: Table,
    split_b: Table,
}

impl RateTablesOf {
    /// The rows of size `m` at time `i` (`head`: `t, t_from, t_to`): its transitions,
    /// `W_f` and split fraction.
    fn size_rows(
        &mut self,
        live: &[&Tally],
        (i, head, m): (usize, [f64; 3], u32),
        rate: f64,
        get: &TransitionsOf<'_>,
    ) {
        let one = |b: &Tally| {
            get(tt(b, i))
                .and_then(|x| x.get(&m))
                .cloned()
                .unwrap_or_default()
        };
        let count = total(live, i, &|x| get(x).and_then(|t| t.get(&m)).map_or(0, seen)) as f64;
        let targets: BTreeSet<u32> = live.iter().flat_map(|b| one(b).to.into_keys()).collect();
        for &target in &targets {
            let (mean, se) = ratio(live, rate, |b| {
                let x = one(b);
                let c = x.to.get(&target).copied().unwrap_or(0);
                (exact_count(c), exact_count(seen(&x)))
            });
            let row = [
                &head[..],
                &[f64::from(m), f64::from(target), mean, se, count],
            ]
            .concat();
            self.trans.push(row);
        }
        let row = |(mean, se): (f64, f64)| [&head[..], &[f64::from(m), mean, se, count]].concat();
        self.frag.push(row(ratio(live, rate, |b| {
            let x = one(b);
            (exact_count(fragmented(m, &x)), exact_count(seen(&x)))
        })));
        self.split.push(row(ratio(live, 1.0, |b| {
            let x = one(b);
            (exact_count(x.split), exact_count(seen(&x)))
        })));
    }

    /// The binned rows at time `i` (`head`: `t, t_from, t_to`; sizes up to `max`).
    fn bin_rows(
        &mut self,
        ctx: &Context<'_>,
        live: &[&Tally],
        (i, head, max): (usize, [f64; 3], u32),
        rate: f64,
        get: &TransitionsOf<'_>,
    ) {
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
            let row = |v: (f64, f64)| [&head[..], &bin.row(v)[1..]].concat();
            self.frag_b
                .push(row(ratio(live, rate, |b| parts(b, &fragmented))));
            self.split_b
                .push(row(ratio(live, 1.0, |b| parts(b, &|_, tr| tr.split))));
        }
    }
}
