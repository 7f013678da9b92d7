//! The coarse-grained fields of one snapshot on a grid of `B` equal boxes
//! (`docs/correlations.md` §1).
//!
//! Particle `i` is in box `floor(x_i / (L/B))`, `x_i` wrapped into `[0, L)`, as for
//! the clusters (SPEC §2). On that grid:
//!
//! - the count `n_j` (particles in box `j`), from which the density `rho_j = n_j B / N`
//!   (mean 1);
//! - the occupation `phi_j = 1` if `n_j > 0`, else `0`;
//! - the velocity `v_j`: the mean velocity of the particles in box `j`; an empty box
//!   takes the value of the nearest occupied box (ties: the one on the left), so the
//!   field is defined everywhere and jumps where the velocity changes between
//!   neighbouring occupied regions, as the velocity of the inviscid Burgers equation
//!   jumps at its shocks;
//! - the occupied and empty stretches: maximal stretches of consecutive occupied
//!   (empty) boxes, with wrap-around; with no empty box, one occupied stretch of
//!   length `B`.
//!
//! ```
//! use granular_core::ring::Ring;
//! use granular_observe::correlations::grid::Grid;
//! // L = 8, 8 boxes: particles in boxes 1, 1, 2 and 5
//! let ring = Ring::new(8.0, &[1.2, 1.7, 2.5, 5.5], &[1.0, 3.0, -1.0, 4.0]).unwrap();
//! let g = Grid::new(&ring.snapshot(0.0), 8);
//! assert_eq!(g.counts, [0, 2, 1, 0, 0, 1, 0, 0]);
//! // box 1 holds velocities 1 and 3; empty boxes copy the nearest occupied box
//! assert_eq!(g.velocity, [2.0, 2.0, -1.0, -1.0, 4.0, 4.0, 4.0, 4.0]);
//! assert_eq!(g.occupied_stretches(), vec![2, 1]);
//! assert_eq!(g.empty_stretches(), vec![2, 3]);
//! ```

use granular_core::ring::Snapshot;

/// The fields of one snapshot on `B` boxes.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// Particles per box, `n_j`.
    pub counts: Vec<u32>,
    /// The velocity field `v_j` (see the module docs).
    pub velocity: Vec<f64>,
}

impl Grid {
    /// The fields of `snap` on `boxes >= 1` boxes.
    #[must_use]
    pub fn new(snap: &Snapshot, boxes: usize) -> Self {
        let b = boxes.max(1);
        let width = snap.length / b as f64;
        let mut counts = vec![0u32; b];
        let mut momentum = vec![0f64; b];
        for i in 0..snap.len() {
            let j = ((snap.wrapped(i) / width) as usize).min(b - 1);
            counts[j] += 1;
            momentum[j] += snap.u[i];
        }
        let mean: Vec<f64> = counts
            .iter()
            .zip(&momentum)
            .map(|(&n, &p)| if n > 0 { p / f64::from(n) } else { 0.0 })
            .collect();
        let velocity = fill_nearest(&counts, &mean);
        Grid { counts, velocity }
    }

    /// Number of boxes `B`.
    #[must_use]
    pub fn boxes(&self) -> usize {
        self.counts.len()
    }

    /// Number of occupied boxes `K`.
    #[must_use]
    pub fn occupied(&self) -> u64 {
        self.counts.iter().filter(|&&n| n > 0).count() as u64
    }

    /// Lengths (in boxes) of the maximal stretches of occupied boxes, in ring order
    /// from the first stretch that starts at or after box 0 (a stretch across the end
    /// of the ring counts once).
    #[must_use]
    pub fn occupied_stretches(&self) -> Vec<u32> {
        stretches(&self.counts, true)
    }

    /// Lengths (in boxes) of the maximal stretches of empty boxes.
    #[must_use]
    pub fn empty_stretches(&self) -> Vec<u32> {
        stretches(&self.counts, false)
    }
}

/// Maximal stretches of boxes with `(n > 0) == occupied`, with wrap-around.
fn stretches(counts: &[u32], occupied: bool) -> Vec<u32> {
    let b = counts.len();
    let is = |j: usize| (counts[j % b] > 0) == occupied;
    // start scanning just after a box of the other kind, so no stretch is cut by the end
    let Some(other) = (0..b).find(|&j| !is(j)) else {
        return vec![b as u32];
    };
    let mut out = Vec::new();
    let mut len = 0u32;
    for s in 1..=b {
        if is(other + s) {
            len += 1;
        } else if len > 0 {
            out.push(len);
            len = 0;
        }
    }
    out
}

/// Copies the value of the nearest occupied box into every empty box (ties to the
/// left), cyclically.
fn fill_nearest(counts: &[u32], mean: &[f64]) -> Vec<f64> {
    let b = counts.len();
    let occupied: Vec<usize> = (0..b).filter(|&j| counts[j] > 0).collect();
    let mut v = mean.to_vec();
    let k = occupied.len();
    for q in 0..k {
        let a = occupied[q];
        let c = occupied[(q + 1) % k];
        // boxes strictly between a and c going right; the whole ring when k == 1
        let d = match (c + b - a) % b {
            0 => b,
            d => d,
        };
        for s in 1..d {
            let j = (a + s) % b;
            v[j] = if s <= d - s { mean[a] } else { mean[c] };
        }
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;
    use granular_core::ring::Ring;

    fn grid(length: f64, x: &[f64], u: &[f64], boxes: usize) -> Grid {
        Grid::new(&Ring::new(length, x, u).unwrap().snapshot(0.0), boxes)
    }

    #[test]
    fn stretches_wrap_around_the_ring() {
        // boxes 0, 1 and 9 occupied: one stretch of 3 across the end, one empty stretch
        // of 7
        let g = grid(10.0, &[0.5, 1.5, 9.5], &[0.0; 3], 10);
        assert_eq!(g.occupied_stretches(), vec![3]);
        assert_eq!(g.empty_stretches(), vec![7]);
        assert_eq!(g.occupied(), 3);
        let full = grid(3.0, &[0.5, 1.5, 2.5], &[0.0; 3], 3);
        assert_eq!(full.occupied_stretches(), vec![3]);
        assert!(full.empty_stretches().is_empty());
    }

    #[test]
    fn one_occupied_box_fills_the_whole_ring() {
        let g = grid(5.0, &[2.1, 2.2], &[1.0, 2.0], 5);
        assert_eq!(g.velocity, vec![1.5; 5]);
    }

    #[test]
    fn ties_go_to_the_left_box() {
        // occupied boxes 0 and 4 of 8: box 2 is two boxes from both, box 6 likewise
        let g = grid(8.0, &[0.5, 4.5], &[-1.0, 1.0], 8);
        assert_eq!(g.velocity, [-1.0, -1.0, -1.0, 1.0, 1.0, 1.0, 1.0, -1.0]);
    }
}
