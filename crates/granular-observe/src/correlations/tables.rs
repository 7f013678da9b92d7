//! From block tallies to the correlation tables, with delete-one-block jackknife
//! errors ([`crate::jackknife`]) as in [`crate::tables`]. Layouts and definitions: `docs/run-directory.md`
//! and `docs/correlations.md`.

use std::collections::{BTreeMap, BTreeSet};

use super::{CorrelationSpec, CorrelationTally, SpacingBin};
use crate::exact::ExactSum;
use crate::jackknife::{self, BlockSum};
use crate::table::Table;
use crate::table_id::TableId;
use crate::tables::SizeBins;
use crate::tally::Tally;

/// What the correlation tables need besides the tallies.
#[derive(Debug, Clone, PartialEq)]
pub struct CorrelationContext {
    /// The grid and binning.
    pub spec: CorrelationSpec,
    /// Number of particles `N`.
    pub particles: usize,
    /// Ring length `L`.
    pub length: f64,
}

/// `theta = scale * a / b + offset` over blocks, with its jackknife standard error.
fn ratio<A: BlockSum>(parts: &[(A, i128)], scale: f64, offset: f64) -> (f64, f64) {
    jackknife::ratio(parts, |a, b| scale * a / b + offset)
}

fn count_of(c: u64) -> i128 {
    i128::from(c)
}

/// The correlation tables of one case on the nominal grid: one per
/// [`TableId::CORRELATIONS`] entry. `live` are the blocks with at least one
/// realization.
#[must_use]
pub fn correlation_tables(
    ctx: &CorrelationContext,
    times: &[f64],
    live: &[&Tally],
) -> Vec<(TableId, Table)> {
    tables_of_grid(ctx, times, live, None)
}

/// The correlation tables of one case on the further grid `grid` (its index in
/// [`crate::tally::TimeTally::correlation_grids`]), as [`correlation_tables`].
#[must_use]
pub fn grid_correlation_tables(
    ctx: &CorrelationContext,
    times: &[f64],
    live: &[&Tally],
    grid: usize,
) -> Vec<(TableId, Table)> {
    tables_of_grid(ctx, times, live, Some(grid))
}

/// The folder of a further grid's tables inside `tables/<case>/`.
#[must_use]
pub fn grid_dir_name(boxes: usize) -> String {
    format!("correlations_B{boxes}")
}

fn tables_of_grid(
    ctx: &CorrelationContext,
    times: &[f64],
    live: &[&Tally],
    grid: Option<usize>,
) -> Vec<(TableId, Table)> {
    let spec = &ctx.spec;
    let n = ctx.particles as f64;
    let mut out: BTreeMap<TableId, Table> = BTreeMap::new();
    for id in TableId::CORRELATIONS {
        out.insert(id, Table::new(id.layout().columns()));
    }
    for (i, &t) in times.iter().enumerate() {
        let blocks: Vec<&CorrelationTally> = live
            .iter()
            .filter_map(|blk| match grid {
                None => blk.times[i].correlations.as_deref(),
                Some(g) => blk.times[i].correlation_grids.get(g),
            })
            .filter(|c| c.realizations > 0)
            .collect();
        if blocks.is_empty() {
            continue;
        }
        two_point(&mut out, &blocks, t, ctx);
        structure(&mut out, &blocks, t, ctx);
        box_density(&mut out, &blocks, t, spec, n);
        spacing(&mut out, &blocks, t, ctx);
        for (exact, binned, pick) in [
            (TableId::OccupiedLength, TableId::OccupiedLengthBinned, 0),
            (TableId::EmptyLength, TableId::EmptyLengthBinned, 1),
        ] {
            let maps: Vec<&BTreeMap<u32, u64>> = blocks
                .iter()
                .map(|c| {
                    if pick == 0 {
                        &c.occupied_stretches
                    } else {
                        &c.empty_stretches
                    }
                })
                .collect();
            lengths(&mut out, (exact, binned), &blocks, &maps, t, spec);
        }
    }
    out.into_iter().collect()
}

fn realizations(blocks: &[&CorrelationTally]) -> f64 {
    blocks.iter().map(|c| c.realizations).sum::<u64>() as f64
}

fn reals(c: &CorrelationTally) -> i128 {
    count_of(c.realizations)
}

/// `C(r,t)` of the density, occupation and velocity fields at one time.
fn two_point(
    out: &mut BTreeMap<TableId, Table>,
    blocks: &[&CorrelationTally],
    t: f64,
    ctx: &CorrelationContext,
) {
    let spec = &ctx.spec;
    let b = spec.boxes as f64;
    let n = ctx.particles as f64;
    let width = ctx.length / b;
    let r = realizations(blocks);
    for (k, &(lo, hi)) in spec.lag_bins().iter().enumerate() {
        let nl = (hi - lo + 1) as f64;
        let head = [t, lo as f64, hi as f64, 0.5 * (lo + hi) as f64 * width];
        let dens: Vec<(i128, i128)> = blocks
            .iter()
            .map(|c| (c.density_acf[k] as i128, reals(c)))
            .collect();
        let (m, s) = ratio(&dens, b / (n * n * nl), -1.0);
        push(out, TableId::CorrelationDensity, &head, m, s, r);
        // B A_phi - nl K^2 over B^2 nl R
        let occ: Vec<(i128, i128)> = blocks
            .iter()
            .map(|c| {
                let a = c.occupation_acf[k] as i128 * spec.boxes as i128;
                let k2 = c.occupied_sq as i128 * (hi - lo + 1) as i128;
                (a - k2, reals(c))
            })
            .collect();
        let (m, s) = ratio(&occ, 1.0 / (b * b * nl), 0.0);
        push(out, TableId::CorrelationOccupation, &head, m, s, r);
        let vel: Vec<(ExactSum, i128)> = blocks
            .iter()
            .map(|c| (c.velocity_acf[k], reals(c)))
            .collect();
        let (m, s) = ratio(&vel, 1.0 / nl, 0.0);
        push(out, TableId::CorrelationVelocity, &head, m, s, r);
    }
}

/// `S(k,t)` of the three fields at one time.
fn structure(
    out: &mut BTreeMap<TableId, Table>,
    blocks: &[&CorrelationTally],
    t: f64,
    ctx: &CorrelationContext,
) {
    let b = ctx.spec.boxes as f64;
    let n = ctx.particles as f64;
    let r = realizations(blocks);
    for (k, &(lo, hi)) in ctx.spec.mode_bins().iter().enumerate() {
        let nm = (hi - lo + 1) as f64;
        let kw = std::f64::consts::TAU * 0.5 * (lo + hi) as f64 / ctx.length;
        let head = [t, lo as f64, hi as f64, kw];
        for (id, scale, pick) in [
            (TableId::StructureDensity, (b / n).powi(2), 0),
            (TableId::StructureOccupation, 1.0, 1),
            (TableId::StructureVelocity, 1.0, 2),
        ] {
            let parts: Vec<(ExactSum, i128)> = blocks
                .iter()
                .map(|c| {
                    let v = [&c.density_s, &c.occupation_s, &c.velocity_s][pick];
                    (v[k], reals(c))
                })
                .collect();
            let (m, s) = ratio(&parts, scale / nm, 0.0);
            push(out, id, &head, m, s, r);
        }
    }
}

fn push(out: &mut BTreeMap<TableId, Table>, id: TableId, head: &[f64], m: f64, s: f64, c: f64) {
    if let Some(t) = out.get_mut(&id) {
        t.push([head, &[m, s, c]].concat());
    }
}

/// A count distribution per box (`Σ_k count / (B R)`), exact and in logarithmic bins
/// of the key (per unit key), for keys `>= 1` in the binned form.
fn per_box(
    blocks: &[&CorrelationTally],
    maps: &[&BTreeMap<u32, u64>],
    boxes: usize,
    lo: u32,
    hi: u32,
) -> (f64, f64, f64) {
    let parts: Vec<(i128, i128)> = blocks
        .iter()
        .zip(maps)
        .map(|(c, m)| {
            let k: u64 = m.range(lo..=hi).map(|(_, v)| *v).sum();
            (count_of(k), count_of(c.realizations))
        })
        .collect();
    let total: i128 = parts.iter().map(|p| p.0).sum();
    let width = f64::from(hi - lo + 1);
    let (m, s) = ratio(&parts, 1.0 / (boxes as f64 * width), 0.0);
    (m, s, total as f64)
}

fn keys(maps: &[&BTreeMap<u32, u64>]) -> BTreeSet<u32> {
    maps.iter().flat_map(|m| m.keys().copied()).collect()
}

fn weighted_mean(maps: &[&BTreeMap<u32, u64>], lo: u32, hi: u32) -> f64 {
    let (mut w, mut c) = (0.0, 0.0);
    for m in maps {
        for (k, v) in m.range(lo..=hi) {
            w += f64::from(*k) * *v as f64;
            c += *v as f64;
        }
    }
    w / c
}

fn box_density(
    out: &mut BTreeMap<TableId, Table>,
    blocks: &[&CorrelationTally],
    t: f64,
    spec: &CorrelationSpec,
    n: f64,
) {
    let maps: Vec<&BTreeMap<u32, u64>> = blocks.iter().map(|c| &c.box_counts).collect();
    let b = spec.boxes;
    let ks = keys(&maps);
    for &k in &ks {
        let (m, s, c) = per_box(blocks, &maps, b, k, k);
        let head = [t, f64::from(k), f64::from(k) * b as f64 / n];
        push(out, TableId::BoxDensity, &head, m, s, c);
    }
    let Some(&max) = ks.iter().next_back() else {
        return;
    };
    for (lo, hi) in SizeBins::new(spec.bins_per_octave).bins_up_to(max) {
        let (m, s, c) = per_box(blocks, &maps, b, lo, hi);
        if c == 0.0 {
            continue;
        }
        let head = [
            t,
            f64::from(lo),
            f64::from(hi),
            weighted_mean(&maps, lo, hi),
        ];
        push(out, TableId::BoxDensityBinned, &head, m, s, c);
    }
}

fn lengths(
    out: &mut BTreeMap<TableId, Table>,
    (exact, binned): (TableId, TableId),
    blocks: &[&CorrelationTally],
    maps: &[&BTreeMap<u32, u64>],
    t: f64,
    spec: &CorrelationSpec,
) {
    let ks = keys(maps);
    for &k in &ks {
        let (m, s, c) = per_box(blocks, maps, spec.boxes, k, k);
        push(out, exact, &[t, f64::from(k)], m, s, c);
    }
    let Some(&max) = ks.iter().next_back() else {
        return;
    };
    for (lo, hi) in SizeBins::new(spec.bins_per_octave).bins_up_to(max) {
        let (m, s, c) = per_box(blocks, maps, spec.boxes, lo, hi);
        if c == 0.0 {
            continue;
        }
        let head = [t, f64::from(lo), f64::from(hi), weighted_mean(maps, lo, hi)];
        push(out, binned, &head, m, s, c);
    }
}

fn spacing(
    out: &mut BTreeMap<TableId, Table>,
    blocks: &[&CorrelationTally],
    t: f64,
    ctx: &CorrelationContext,
) {
    let s0 = ctx.length / ctx.particles as f64;
    let p = f64::from(ctx.spec.bins_per_octave.max(1));
    let bins: BTreeSet<i32> = blocks
        .iter()
        .flat_map(|c| c.spacings.keys().copied())
        .collect();
    let n = ctx.particles as f64;
    for &i in &bins {
        let get = |c: &CorrelationTally| c.spacings.get(&i).copied().unwrap_or_default();
        let (lo, hi) = if i == i32::MIN {
            (0.0, 0.0)
        } else {
            (
                s0 * 2f64.powf(f64::from(i) / p),
                s0 * 2f64.powf(f64::from(i + 1) / p),
            )
        };
        let total: SpacingBin = blocks.iter().fold(SpacingBin::default(), |mut a, c| {
            let x = get(c);
            a.count += x.count;
            a.sum.merge(&x.sum);
            a
        });
        let mean_d = total.sum.value() / total.count as f64;
        // probability density per unit d (the coincident row: the probability)
        let w = if hi > lo { hi - lo } else { 1.0 };
        let parts: Vec<(i128, i128)> = blocks
            .iter()
            .map(|c| (count_of(get(c).count), count_of(c.realizations)))
            .collect();
        let (m, s) = ratio(&parts, 1.0 / (n * w), 0.0);
        push(
            out,
            TableId::Spacing,
            &[t, lo, hi, mean_d],
            m,
            s,
            total.count as f64,
        );
    }
}
