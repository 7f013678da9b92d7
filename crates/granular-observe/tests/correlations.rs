//! Correlation functions and structure factors on hand-built snapshots with known
//! answers, and the sum rules that tie `S` to `C` (docs/correlations.md §2).
#![allow(clippy::unwrap_used)] // tests: a panic is the failure report

use granular_core::ring::{Ring, Snapshot};
use granular_observe::correlations::tables::{CorrelationContext, correlation_tables};
use granular_observe::correlations::{CorrelationSpec, Correlator};
use granular_observe::table::Table;
use granular_observe::table_id::TableId;
use granular_observe::tally::Tally;

fn snapshot(length: f64, x: &[f64], u: &[f64]) -> Snapshot {
    Ring::new(length, x, u).unwrap().snapshot(0.0)
}

/// The correlation tables of one realization's snapshot, every lag and mode its own bin.
fn tables(snap: &Snapshot, boxes: usize) -> Vec<(TableId, Table)> {
    let spec = CorrelationSpec {
        boxes,
        lags: boxes,
        bins_per_octave: 8,
    };
    let mut tally = Tally::new(1);
    tally.realizations = 1;
    tally.times[0].realizations = 1;
    tally.times[0].correlations = Some(Box::new(Correlator::new(&spec).measure(snap)));
    let ctx = CorrelationContext {
        spec,
        particles: snap.len(),
        length: snap.length,
    };
    correlation_tables(&ctx, &[snap.time], &[&tally])
}

fn column(tables: &[(TableId, Table)], id: TableId) -> Vec<f64> {
    let t = &tables.iter().find(|(i, _)| *i == id).unwrap().1;
    t.column("mean").unwrap()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()))
}

#[test]
fn periodic_pattern_has_its_period_in_c_and_s() {
    // one particle in every fourth box of 64: C = 3 at multiples of 4, -1 elsewhere;
    // S = B at the modes B/4 and B/2, 0 at every other mode
    let b = 64;
    let x: Vec<f64> = (0..b / 4).map(|j| 4.0 * j as f64 + 0.5).collect();
    let t = tables(&snapshot(b as f64, &x, &vec![0.0; x.len()]), b);
    let c = column(&t, TableId::CorrelationDensity);
    assert_eq!(c.len(), b / 2 + 1);
    for (r, &v) in c.iter().enumerate() {
        assert_eq!(v, if r % 4 == 0 { 3.0 } else { -1.0 }, "r = {r}");
    }
    let s = column(&t, TableId::StructureDensity);
    assert_eq!(s.len(), b / 2);
    for (i, &v) in s.iter().enumerate() {
        let q = i + 1;
        let want = if q % (b / 4) == 0 { b as f64 } else { 0.0 };
        assert!((v - want).abs() < 1e-9, "q = {q}: {v}");
    }
}

#[test]
fn single_cluster_is_white_noise() {
    // all particles in one box: C(0) = B - 1, C(r > 0) = -1, S(q) = B for every q
    let b = 50;
    let x = vec![12.3; 20];
    let snap = snapshot(b as f64, &x, &[0.5; 20]);
    let t = tables(&snap, b);
    let c = column(&t, TableId::CorrelationDensity);
    assert_eq!(c[0], b as f64 - 1.0);
    assert!(c[1..].iter().all(|&v| v == -1.0));
    assert!(
        column(&t, TableId::StructureDensity)
            .iter()
            .all(|&v| close(v, b as f64))
    );
    // occupation: one occupied box of B
    let bf = b as f64;
    let co = column(&t, TableId::CorrelationOccupation);
    assert!(close(co[0], 1.0 / bf - 1.0 / (bf * bf)));
    assert!(co[1..].iter().all(|&v| close(v, -1.0 / (bf * bf))));
    // a uniform velocity field has no fluctuations
    assert!(
        column(&t, TableId::CorrelationVelocity)
            .iter()
            .all(|&v| v.abs() < 1e-12)
    );
    // one occupied stretch of one box, one empty stretch of B - 1
    let occ = &t
        .iter()
        .find(|(i, _)| *i == TableId::OccupiedLength)
        .unwrap()
        .1;
    assert_eq!(occ.column("l").unwrap(), vec![1.0]);
    let empty = &t
        .iter()
        .find(|(i, _)| *i == TableId::EmptyLength)
        .unwrap()
        .1;
    assert_eq!(empty.column("l").unwrap(), vec![bf - 1.0]);
    // the neighbour distances: 19 coincident pairs, one gap of the whole ring
    let sp = &t.iter().find(|(i, _)| *i == TableId::Spacing).unwrap().1;
    assert_eq!(sp.column("count").unwrap(), vec![19.0, 1.0]);
    assert_eq!(sp.column("d_lo").unwrap()[0], 0.0);
}

#[test]
fn two_velocity_domains_obey_porod_exactly() {
    // v = +1 on half the ring, -1 on the other half: C(r) = 1 - 4 r / B (a linear
    // cusp) and S(q) = 4 / (B sin^2(pi q / B)) for odd q, 0 for even q (~ q^-2)
    let b = 128;
    let x: Vec<f64> = (0..b).map(|j| j as f64 + 0.5).collect();
    let u: Vec<f64> = (0..b).map(|j| if j < b / 2 { 1.0 } else { -1.0 }).collect();
    let t = tables(&snapshot(b as f64, &x, &u), b);
    let c = column(&t, TableId::CorrelationVelocity);
    for (r, &v) in c.iter().enumerate() {
        assert!(close(v, 1.0 - 4.0 * r as f64 / b as f64), "r = {r}: {v}");
    }
    let s = column(&t, TableId::StructureVelocity);
    for (i, &v) in s.iter().enumerate() {
        let q = (i + 1) as f64;
        let want = if (i + 1) % 2 == 1 {
            4.0 / (b as f64 * (std::f64::consts::PI * q / b as f64).sin().powi(2))
        } else {
            0.0
        };
        assert!(
            (v - want).abs() < 1e-9 * (1.0 + want),
            "q = {q}: {v} vs {want}"
        );
    }
}

/// An irregular snapshot: clusters, gaps, a particle in the last box.
fn irregular(n: usize, length: f64) -> Snapshot {
    let mut x: Vec<f64> = (0..n)
        .map(|i| {
            let f = i as f64 / n as f64;
            length * (f + 0.05 * (17.0 * f).sin()).clamp(0.0, 0.999_999)
        })
        .collect();
    x.sort_by(f64::total_cmp);
    let u: Vec<f64> = (0..n).map(|i| (i as f64 * 0.731).sin()).collect();
    snapshot(length, &x, &u)
}

#[test]
fn sum_rules_tie_s_to_c_and_to_the_variance() {
    for b in [40usize, 63, 64] {
        let snap = irregular(97, 50.0);
        let t = tables(&snap, b);
        for (cid, sid) in [
            (TableId::CorrelationDensity, TableId::StructureDensity),
            (TableId::CorrelationOccupation, TableId::StructureOccupation),
            (TableId::CorrelationVelocity, TableId::StructureVelocity),
        ] {
            let c = column(&t, cid);
            let s = column(&t, sid);
            let bf = b as f64;
            // C at every lag 0..B-1 from the lags 0..=B/2 by symmetry
            let full_c = |r: usize| c[r.min(b - r)];
            // S at every mode 1..B-1 (S(0) = 0: the mean is subtracted)
            let full_s = |q: usize| s[q.min(b - q) - 1];
            // Parseval: (1/B) Σ_q S(q) = C(0)
            let parseval: f64 = (1..b).map(full_s).sum::<f64>() / bf;
            assert!(close(parseval, c[0]), "{cid}: {parseval} vs {}", c[0]);
            // Σ_r C(r) = S(0) = 0
            let total: f64 = (0..b).map(full_c).sum();
            assert!(
                total.abs() < 1e-9 * (1.0 + c[0].abs()),
                "{cid}: Σ C = {total}"
            );
            // Wiener-Khinchin: S(q) = Σ_r C(r) cos(2 pi q r / B)
            for q in 1..=b / 2 {
                let wk: f64 = (0..b)
                    .map(|r| full_c(r) * (std::f64::consts::TAU * (q * r) as f64 / bf).cos())
                    .sum();
                assert!(close(wk, full_s(q)), "{cid} q = {q}: {wk} vs {}", full_s(q));
            }
        }
        // the density variance: C(0) = (B/N^2) Σ n_j^2 - 1, from P(n)
        let bd = &t.iter().find(|(i, _)| *i == TableId::BoxDensity).unwrap().1;
        let (ns, ps) = (bd.column("n").unwrap(), bd.column("mean").unwrap());
        assert!(close(ps.iter().sum::<f64>(), 1.0));
        let n2: f64 = ns.iter().zip(&ps).map(|(n, p)| n * n * p).sum::<f64>() * b as f64;
        let nf = snap.len() as f64;
        let c0 = column(&t, TableId::CorrelationDensity)[0];
        assert!(close(c0, b as f64 / (nf * nf) * n2 - 1.0));
        // every box is in exactly one stretch: Σ l (N_occ(l) + N_empty(l)) = 1 per box
        let stretches = |id: TableId| {
            let tb = &t.iter().find(|(i, _)| *i == id).unwrap().1;
            let (l, m) = (tb.column("l").unwrap(), tb.column("mean").unwrap());
            l.iter().zip(&m).map(|(l, m)| l * m).sum::<f64>()
        };
        assert!(close(
            stretches(TableId::OccupiedLength) + stretches(TableId::EmptyLength),
            1.0
        ));
    }
}

#[test]
fn binned_tables_average_the_lags_and_modes_in_each_bin() {
    let snap = irregular(400, 256.0);
    let fine = tables(&snap, 256);
    let spec = CorrelationSpec {
        boxes: 256,
        lags: 4,
        bins_per_octave: 4,
    };
    let mut tally = Tally::new(1);
    tally.realizations = 1;
    tally.times[0].realizations = 1;
    tally.times[0].correlations = Some(Box::new(Correlator::new(&spec).measure(&snap)));
    let ctx = CorrelationContext {
        spec: spec.clone(),
        particles: 400,
        length: 256.0,
    };
    let coarse = correlation_tables(&ctx, &[0.0], &[&tally]);
    for (id, bins) in [
        (TableId::CorrelationOccupation, spec.lag_bins()),
        (TableId::StructureVelocity, spec.mode_bins()),
    ] {
        let f = column(&fine, id);
        let c = column(&coarse, id);
        assert_eq!(c.len(), bins.len());
        let first = if id == TableId::StructureVelocity {
            1
        } else {
            0
        };
        for (k, &(lo, hi)) in bins.iter().enumerate() {
            let avg = f[lo - first..=hi - first].iter().sum::<f64>() / (hi - lo + 1) as f64;
            assert!(close(avg, c[k]), "{id} bin {lo}..={hi}");
        }
    }
}
