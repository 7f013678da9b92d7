//! Correlation functions, structure factors and the distributions behind the Porod
//! law (`docs/correlations.md` gives every definition and the choices made).
//!
//! At every base time of the schedule a [`Correlator`] puts the snapshot on a grid
//! of `B` boxes ([`grid`]): the density `rho_j = n_j B / N`, the occupation
//! `phi_j in {0, 1}` and the velocity field `v_j`. For each field it measures
//!
//! - the two-point correlation `C(r) = <f_j f_{j+r}> - <f>^2` (the mean over `j` of one
//!   realization, averaged over the ensemble), at lags `r = 0, 1, ..., lags - 1` one
//!   by one and in logarithmic bins of `bins_per_octave` per octave up to `B/2`;
//! - the structure factor `S(q) = <|f^_q|^2> / B` at modes `q = 1, ..., lags` one by
//!   one and in logarithmic bins up to `B/2` (`f^_q = Σ_j (f_j - mean) e^{-2 pi i q j/B}`,
//!   wave number `k = 2 pi q / L`);
//!
//! and the distributions: boxes holding `n` particles (so `P(rho)`), the distances
//! between ring neighbours (logarithmic bins), and the lengths of the occupied and
//! empty stretches of boxes.
//!
//! Every sum is exact ([`CorrelationTally`] merges like the rest of a
//! [`crate::tally::Tally`]): the density and occupation correlations are integers
//! computed exactly ([`spectrum`]); floating-point results (the velocity correlation,
//! every structure factor, distances) are rounded once into
//! [`crate::exact::ExactSum`]s.
//!
//! ```
//! use granular_core::ring::Ring;
//! use granular_observe::correlations::{CorrelationSpec, Correlator};
//! // four particles on a ring of 8 boxes
//! let ring = Ring::new(8.0, &[1.2, 1.7, 2.5, 5.5], &[1.0, 3.0, -1.0, 4.0]).unwrap();
//! let spec = CorrelationSpec { boxes: 8, lags: 4, bins_per_octave: 8 };
//! let mut c = Correlator::new(&spec);
//! let t = c.measure(&ring.snapshot(0.0));
//! assert_eq!(t.realizations, 1);
//! // counts 0,2,1,0,0,1,0,0: A(0) = 4 + 1 + 1
//! assert_eq!(t.density_acf[0], 6);
//! assert_eq!(t.occupied, 3);
//! assert_eq!(t.box_counts.get(&0), Some(&5)); // five empty boxes
//! ```

pub mod grid;
pub mod spectrum;
pub mod tables;

use std::collections::BTreeMap;

use granular_core::ring::Snapshot;
use serde::{Deserialize, Serialize};

use crate::exact::ExactSum;
use grid::Grid;
use spectrum::{Spectra, log_bins};

/// The grid and the binning of the correlation observables.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct CorrelationSpec {
    /// Number of boxes `B` of the fields.
    pub boxes: usize,
    /// Lags (and modes) kept one by one before the logarithmic bins.
    pub lags: usize,
    /// Logarithmic bins per octave of lags, modes and distances.
    pub bins_per_octave: u32,
}

impl CorrelationSpec {
    /// Inclusive lag ranges `(lo, hi)` covering `0..=B/2`.
    #[must_use]
    pub fn lag_bins(&self) -> Vec<(usize, usize)> {
        log_bins(0, self.lags, self.bins_per_octave, self.boxes / 2)
    }

    /// Inclusive mode ranges `(lo, hi)` covering `1..=B/2`.
    #[must_use]
    pub fn mode_bins(&self) -> Vec<(usize, usize)> {
        log_bins(1, self.lags, self.bins_per_octave, self.boxes / 2)
    }
}

/// One distance bin: the number of neighbour distances in it and their sum.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct SpacingBin {
    /// Distances in the bin.
    pub count: u64,
    /// Their sum.
    pub sum: ExactSum,
}

/// Exact sums of the correlation observables at one observation time.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct CorrelationTally {
    /// Realizations observed.
    pub realizations: u64,
    /// Σ number of occupied boxes `K`.
    pub occupied: u128,
    /// Σ `K^2`.
    pub occupied_sq: u128,
    /// Per lag bin: Σ over realizations and the bin's lags of `Σ_j n_j n_{j+r}`.
    pub density_acf: Vec<u128>,
    /// The same for the occupation.
    pub occupation_acf: Vec<u128>,
    /// The same for the velocity: `(1/B) Σ_j dv_j dv_{j+r}`.
    pub velocity_acf: Vec<ExactSum>,
    /// Per mode bin: Σ over realizations and the bin's modes of `|n^_q|^2 / B`.
    pub density_s: Vec<ExactSum>,
    /// The same for the occupation.
    pub occupation_s: Vec<ExactSum>,
    /// The same for the velocity.
    pub velocity_s: Vec<ExactSum>,
    /// Particles in a box -> Σ number of such boxes.
    pub box_counts: BTreeMap<u32, u64>,
    /// Occupied-stretch length (boxes) -> Σ number of such stretches.
    pub occupied_stretches: BTreeMap<u32, u64>,
    /// Empty-stretch length (boxes) -> Σ number of such stretches.
    pub empty_stretches: BTreeMap<u32, u64>,
    /// Distance bin -> distances between ring neighbours in it; bin `i` holds
    /// `2^(i/p) <= d rho < 2^((i+1)/p)`, bin `i32::MIN` the coincident pairs `d <= 0`.
    pub spacings: BTreeMap<i32, SpacingBin>,
}

fn add_vec<T: Copy>(a: &mut Vec<T>, b: &[T], add: impl Fn(&mut T, T)) {
    if a.is_empty() {
        a.extend_from_slice(b);
    } else if !b.is_empty() {
        assert_eq!(a.len(), b.len(), "correlation tallies of different grids");
        for (x, &y) in a.iter_mut().zip(b) {
            add(x, y);
        }
    }
}

fn add_map<K: Ord + Copy>(a: &mut BTreeMap<K, u64>, b: &BTreeMap<K, u64>) {
    for (k, c) in b {
        *a.entry(*k).or_default() += c;
    }
}

impl CorrelationTally {
    /// Adds another tally exactly.
    ///
    /// # Panics
    /// If the two were measured on different grids.
    pub fn merge(&mut self, o: &CorrelationTally) {
        self.realizations += o.realizations;
        self.occupied += o.occupied;
        self.occupied_sq += o.occupied_sq;
        add_vec(&mut self.density_acf, &o.density_acf, |x, y| *x += y);
        add_vec(&mut self.occupation_acf, &o.occupation_acf, |x, y| *x += y);
        add_vec(&mut self.velocity_acf, &o.velocity_acf, |x, y| x.merge(&y));
        add_vec(&mut self.density_s, &o.density_s, |x, y| x.merge(&y));
        add_vec(&mut self.occupation_s, &o.occupation_s, |x, y| x.merge(&y));
        add_vec(&mut self.velocity_s, &o.velocity_s, |x, y| x.merge(&y));
        add_map(&mut self.box_counts, &o.box_counts);
        add_map(&mut self.occupied_stretches, &o.occupied_stretches);
        add_map(&mut self.empty_stretches, &o.empty_stretches);
        for (k, s) in &o.spacings {
            let e = self.spacings.entry(*k).or_default();
            e.count += s.count;
            e.sum.merge(&s.sum);
        }
    }

    /// Adds an optional tally into an optional one.
    pub fn merge_into(a: &mut Option<Box<CorrelationTally>>, b: &Option<Box<CorrelationTally>>) {
        if let Some(b) = b {
            a.get_or_insert_with(Default::default).merge(b);
        }
    }
}

/// The distance bin of a neighbour distance `d` with mean spacing `s`.
#[must_use]
pub fn spacing_bin(d: f64, s: f64, per_octave: u32) -> i32 {
    if d > 0.0 {
        (f64::from(per_octave) * (d / s).log2()).floor() as i32
    } else {
        i32::MIN
    }
}

/// Measures the correlation observables of snapshots on one grid (one per
/// realization: it owns the FFT plans and buffers).
#[derive(Debug)]
pub struct Correlator {
    spec: CorrelationSpec,
    spectra: Spectra,
    lags: Vec<(usize, usize)>,
    modes: Vec<(usize, usize)>,
}

impl Correlator {
    /// A correlator for `spec`.
    #[must_use]
    pub fn new(spec: &CorrelationSpec) -> Self {
        Correlator {
            spectra: Spectra::new(spec.boxes),
            lags: spec.lag_bins(),
            modes: spec.mode_bins(),
            spec: spec.clone(),
        }
    }

    /// The observables of one snapshot (a tally of one realization).
    pub fn measure(&mut self, snap: &Snapshot) -> CorrelationTally {
        let g = Grid::new(snap, self.spec.boxes);
        let sp = self.spectra.measure(&g.counts, &g.velocity);
        let k = u128::from(g.occupied());
        let sum_u =
            |v: &[u64], lo: usize, hi: usize| v[lo..=hi].iter().map(|&x| u128::from(x)).sum();
        let sum_f = |f: &dyn Fn(usize) -> f64, lo: usize, hi: usize| {
            let mut s = ExactSum::default();
            s.add((lo..=hi).map(f).sum::<f64>());
            s
        };
        let mut t = CorrelationTally {
            realizations: 1,
            occupied: k,
            occupied_sq: k * k,
            ..Default::default()
        };
        for &(lo, hi) in &self.lags {
            t.density_acf.push(sum_u(&sp.density_acf, lo, hi));
            t.occupation_acf.push(sum_u(&sp.occupation_acf, lo, hi));
            t.velocity_acf.push(sum_f(&|r| sp.velocity_acf[r], lo, hi));
        }
        for &(lo, hi) in &self.modes {
            t.density_s
                .push(sum_f(&|q| sp.density_periodogram(q), lo, hi));
            t.occupation_s
                .push(sum_f(&|q| sp.occupation_periodogram(q), lo, hi));
            t.velocity_s
                .push(sum_f(&|q| sp.velocity_periodogram(q), lo, hi));
        }
        for &n in &g.counts {
            *t.box_counts.entry(n).or_default() += 1;
        }
        for l in g.occupied_stretches() {
            *t.occupied_stretches.entry(l).or_default() += 1;
        }
        for l in g.empty_stretches() {
            *t.empty_stretches.entry(l).or_default() += 1;
        }
        let s = snap.length / snap.len() as f64;
        for i in 0..snap.len() {
            let d = snap.gap(i);
            let e = t
                .spacings
                .entry(spacing_bin(d, s, self.spec.bins_per_octave))
                .or_default();
            e.count += 1;
            e.sum.add(d.max(0.0));
        }
        t
    }
}
