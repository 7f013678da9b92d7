//! Coarse graining: boxes and clusters (SPEC §2).
//!
//! The ring is cut into `B` equal boxes; particle `i` is in box `floor(x_i / (L/B))`
//! with `x_i` wrapped into `[0, L)`. A *cluster* is a maximal run of consecutive
//! non-empty boxes, bounded by empty boxes, with wrap-around; if no box is empty the
//! whole ring is one cluster. Because particles keep their ring order, a cluster is a
//! contiguous range of labels (modulo `N`): consecutive particles `i`, `i+1` belong to
//! the same cluster exactly when the boxes between them are all occupied, i.e. when
//! box(i+1) is box(i) or the next box. So one pass over the labels finds the clusters.
//!
//! For each cluster: its size `m` (particles), centre-of-mass velocity
//! `u_c = (1/m) Σ u_i` and velocity variance `sigma = (1/m) Σ (u_i - u_c)^2` (two passes,
//! so a tiny `sigma` on top of a large `u_c` keeps its digits).
//!
//! Clusters are listed in *ring order from box 0*: by the first box met when scanning
//! boxes `0, 1, 2, ...`; the cluster that wraps across the end of the ring (and so holds
//! box 0) comes first.
//!
//! ```
//! use granular_core::ring::Ring;
//! use granular_observe::clusters::Frame;
//! // L = 10, 10 boxes of width 1; boxes 1, 2 and 5 occupied -> clusters {0, 1} and {2}
//! let ring = Ring::new(10.0, &[1.5, 2.2, 5.5], &[1.0, 0.0, 7.0]).unwrap();
//! let frame = Frame::new(&ring.snapshot(0.0), 10);
//! let sizes: Vec<u32> = frame.clusters().iter().map(|c| c.size).collect();
//! assert_eq!(sizes, [2, 1]);
//! assert_eq!(frame.clusters()[0].u_c, 0.5);
//! assert_eq!(frame.clusters()[0].sigma, 0.25);
//! ```

use granular_core::ring::Snapshot;

/// One cluster of a frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cluster {
    /// Label of its first particle (labels run `start, start+1, ...` modulo `N`).
    pub start: u32,
    /// Number of particles `m`.
    pub size: u32,
    /// Box of its first particle.
    pub first_box: u32,
    /// Number of boxes it spans.
    pub boxes: u32,
    /// Centre-of-mass velocity `u_c`.
    pub u_c: f64,
    /// Velocity variance `sigma = (1/m) Σ (u_i - u_c)^2`.
    pub sigma: f64,
}

/// The clusters of one snapshot.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    time: f64,
    n: usize,
    boxes: usize,
    clusters: Vec<Cluster>,
    energy: f64,
    aggregates: Option<Vec<u32>>,
}

impl Frame {
    /// Coarse-grains a snapshot with `boxes` boxes (`boxes >= 1`).
    #[must_use]
    pub fn new(snap: &Snapshot, boxes: usize) -> Self {
        let n = snap.len();
        let b = boxes.max(1);
        let width = snap.length / b as f64;
        let box_of = |i: usize| ((snap.wrapped(i) / width) as usize).min(b - 1);
        let bx: Vec<usize> = (0..n).map(box_of).collect();
        // distance in boxes from particle i to particle i+1, going forward
        let step = |i: usize| -> usize {
            let j = if i + 1 == n { 0 } else { i + 1 };
            let gap = snap.gap(i);
            if gap <= 0.0 {
                return 0; // coincident up to rounding
            }
            let d = (bx[j] + b - bx[i]) % b;
            if d == 0 && gap > 0.5 * snap.length {
                b
            } else {
                d
            }
        };
        let steps: Vec<usize> = (0..n).map(step).collect();
        let breaks: Vec<usize> = (0..n).filter(|&i| steps[i] >= 2).collect();
        let mut clusters = Vec::with_capacity(breaks.len().max(1));
        if breaks.is_empty() {
            clusters.push(make_cluster(snap, 0, n, bx[0] as u32, b as u32));
        } else {
            for (k, &end) in breaks.iter().enumerate() {
                // cluster from the particle after the previous break to `end`
                let prev = breaks[(k + breaks.len() - 1) % breaks.len()];
                let start = (prev + 1) % n;
                let size = (end + n - prev - 1) % n + 1;
                let span: usize = (0..size - 1).map(|q| steps[(start + q) % n]).sum::<usize>() + 1;
                clusters.push(make_cluster(
                    snap,
                    start,
                    size,
                    bx[start] as u32,
                    span as u32,
                ));
            }
            let key = |c: &Cluster| {
                if c.first_box as usize + c.boxes as usize > b {
                    0
                } else {
                    c.first_box
                }
            };
            clusters.sort_by_key(key);
        }
        Frame {
            time: snap.time,
            n,
            boxes: b,
            clusters,
            energy: snap.energy(),
            aggregates: snap.aggregates.clone(),
        }
    }

    /// Observation time.
    #[must_use]
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Number of particles.
    #[must_use]
    pub fn particles(&self) -> usize {
        self.n
    }

    /// Number of boxes.
    #[must_use]
    pub fn boxes(&self) -> usize {
        self.boxes
    }

    /// The clusters in ring order from box 0.
    #[must_use]
    pub fn clusters(&self) -> &[Cluster] {
        &self.clusters
    }

    /// Kinetic energy per particle of the snapshot.
    #[must_use]
    pub fn energy(&self) -> f64 {
        self.energy
    }

    /// Aggregate masses (sticky gas only).
    #[must_use]
    pub fn aggregates(&self) -> Option<&[u32]> {
        self.aggregates.as_deref()
    }

    /// The largest cluster; ties go to the first in ring order from box 0.
    #[must_use]
    pub fn largest(&self) -> Option<&Cluster> {
        self.clusters
            .iter()
            .fold(None, |best: Option<&Cluster>, c| match best {
                Some(b) if b.size >= c.size => Some(b),
                _ => Some(c),
            })
    }

    /// For every label, the index (in [`Frame::clusters`]) of its cluster.
    #[must_use]
    pub fn owners(&self) -> Vec<u32> {
        let mut owner = vec![0u32; self.n];
        for (c, cl) in self.clusters.iter().enumerate() {
            for q in 0..cl.size as usize {
                owner[(cl.start as usize + q) % self.n] = c as u32;
            }
        }
        owner
    }

    /// The successor of each cluster of `self` in the later frame `later` (same
    /// particles): the cluster of `later` holding most of its particles; ties go to the
    /// larger successor, then the first in ring order. Also whether the particles are
    /// spread over more than one cluster of `later` (a split).
    #[must_use]
    pub fn successors(&self, later: &Frame) -> Vec<Successor> {
        debug_assert_eq!(self.n, later.n);
        let owner = later.owners();
        let mut count = vec![0u32; later.clusters.len()];
        let mut touched: Vec<u32> = Vec::new();
        let mut out = Vec::with_capacity(self.clusters.len());
        for cl in &self.clusters {
            for q in 0..cl.size as usize {
                let o = owner[(cl.start as usize + q) % self.n];
                if count[o as usize] == 0 {
                    touched.push(o);
                }
                count[o as usize] += 1;
            }
            let mut best = touched[0];
            for &o in &touched[1..] {
                let (co, cb) = (count[o as usize], count[best as usize]);
                let (so, sb) = (
                    later.clusters[o as usize].size,
                    later.clusters[best as usize].size,
                );
                if (co, so, std::cmp::Reverse(o)) > (cb, sb, std::cmp::Reverse(best)) {
                    best = o;
                }
            }
            out.push(Successor {
                index: best,
                size: later.clusters[best as usize].size,
                split: touched.len() > 1,
            });
            for &o in &touched {
                count[o as usize] = 0;
            }
            touched.clear();
        }
        out
    }
}

/// Where a cluster went between two frames.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Successor {
    /// Index of the successor in the later frame's cluster list.
    pub index: u32,
    /// Its size `m'`.
    pub size: u32,
    /// The particles lie in more than one cluster of the later frame.
    pub split: bool,
}

fn make_cluster(snap: &Snapshot, start: usize, size: usize, first_box: u32, boxes: u32) -> Cluster {
    let n = snap.len();
    let label = |q: usize| (start + q) % n;
    let m = size as f64;
    let u_c = (0..size).map(|q| snap.u[label(q)]).sum::<f64>() / m;
    let sigma = (0..size)
        .map(|q| (snap.u[label(q)] - u_c).powi(2))
        .sum::<f64>()
        / m;
    Cluster {
        start: start as u32,
        size: size as u32,
        first_box,
        boxes,
        u_c,
        sigma,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use granular_core::ring::Ring;

    fn frame(length: f64, x: &[f64], u: &[f64], boxes: usize) -> Frame {
        Frame::new(&Ring::new(length, x, u).unwrap().snapshot(0.0), boxes)
    }

    fn summary(f: &Frame) -> Vec<(u32, u32)> {
        f.clusters().iter().map(|c| (c.start, c.size)).collect()
    }

    #[test]
    fn wrap_around_cluster_comes_first() {
        // boxes 0, 1 and 9 occupied on a 10-box ring: {9, 0, 1} is one cluster; box 5 alone.
        let f = frame(10.0, &[0.5, 1.5, 5.5, 9.5], &[1.0, 2.0, 3.0, 6.0], 10);
        assert_eq!(summary(&f), vec![(3, 3), (2, 1)]);
        let c = f.clusters()[0];
        assert_eq!(c.first_box, 9);
        assert_eq!(c.boxes, 3);
        assert_eq!(c.u_c, 3.0);
        assert!((c.sigma - 14.0 / 3.0).abs() < 1e-14);
        assert_eq!(f.largest().unwrap().start, 3);
    }

    #[test]
    fn no_empty_box_is_one_cluster() {
        let x: Vec<f64> = (0..5).map(|i| i as f64 + 0.5).collect();
        let f = frame(5.0, &x, &[0.0; 5], 5);
        assert_eq!(summary(&f), vec![(0, 5)]);
        // with one box more than particles there is an empty box
        let f = frame(5.0, &x, &[0.0; 5], 6);
        assert!(!f.clusters().is_empty() && f.clusters().iter().map(|c| c.size).sum::<u32>() == 5);
    }

    #[test]
    fn many_particles_in_one_box_and_ties_for_largest() {
        // boxes 0 (3 particles) and 4 (3 particles): equal sizes, box 0 first
        let f = frame(8.0, &[0.1, 0.2, 0.3, 4.1, 4.2, 4.3], &[0.0; 6], 8);
        assert_eq!(summary(&f), vec![(0, 3), (3, 3)]);
        assert_eq!(f.largest().unwrap().start, 0);
    }

    #[test]
    fn adjacent_boxes_merge_and_a_gap_of_one_box_splits() {
        // boxes 2,3 | 5 : box 4 empty
        let f = frame(10.0, &[2.5, 3.9, 5.1], &[0.0; 3], 10);
        assert_eq!(summary(&f), vec![(0, 2), (2, 1)]);
    }

    #[test]
    fn successors_follow_the_majority() {
        // before: one cluster of 4 (boxes 1-2); after: {0,1,2} in box 1 and {3} in box 5.
        let before = frame(10.0, &[1.1, 1.2, 1.3, 2.2], &[0.0; 4], 10);
        let after = frame(10.0, &[1.1, 1.2, 1.3, 5.2], &[0.0; 4], 10);
        let s = before.successors(&after);
        assert_eq!(
            s,
            vec![Successor {
                index: 0,
                size: 3,
                split: true
            }]
        );
        // reversed: two clusters merge into one of size 4
        let s = after.successors(&before);
        assert_eq!(
            s.iter().map(|s| (s.size, s.split)).collect::<Vec<_>>(),
            vec![(4, false), (4, false)]
        );
    }

    #[test]
    fn successor_ties_go_to_larger_then_first() {
        // before: {0,1,2,3} in boxes 3-4; after: {0,1} in box 1, {2,3} in box 5 + particle 4
        let before = frame(10.0, &[3.1, 3.2, 4.1, 4.2, 8.0], &[0.0; 5], 10);
        let after = frame(10.0, &[1.1, 1.2, 5.1, 5.2, 5.3], &[0.0; 5], 10);
        let s = before.successors(&after);
        assert_eq!(
            s[0],
            Successor {
                index: 1,
                size: 3,
                split: true
            }
        );
        // equal successors: first in ring order wins
        let after2 = frame(10.0, &[1.1, 1.2, 5.1, 5.2, 8.0], &[0.0; 5], 10);
        assert_eq!(
            before.successors(&after2)[0],
            Successor {
                index: 0,
                size: 2,
                split: true
            }
        );
    }
}
