//! Coarse graining: boxes and clusters (SPEC §2).
//!
//! The ring is cut into `B` equal boxes; particle `i` is in box `floor(x_i / (L/B))`
//! with `x_i` wrapped into `[0, L)`. A *cluster* is a maximal stretch of consecutive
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

/// How many consecutive empty boxes end a cluster. The paper's cluster is
/// "contiguous non-empty boxes surrounded by two empty boxes", read here as one empty
/// box on each side ([`Separator::ONE`], the default); the variant
/// [`Separator::TWO`] separates clusters only by two or more consecutive empty boxes
/// (SPEC §8).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Separator(u32);

impl Separator {
    /// One empty box separates two clusters (the nominal choice).
    pub const ONE: Separator = Separator(1);
    /// Two or more consecutive empty boxes separate two clusters.
    pub const TWO: Separator = Separator(2);

    /// A separator of `empty >= 1` empty boxes.
    #[must_use]
    pub fn new(empty: u32) -> Option<Separator> {
        (empty >= 1).then_some(Separator(empty))
    }

    /// The number of consecutive empty boxes that end a cluster.
    #[must_use]
    pub fn empty_boxes(self) -> u32 {
        self.0
    }
}

/// Which cluster of the later frame is a cluster's successor (SPEC §3, §8).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum SuccessorRule {
    /// The cluster holding most of its particles; ties go to the larger successor, then
    /// the first in ring order (the nominal rule).
    MostParticles,
    /// The cluster holding its centre of mass at the later time: the cluster of the
    /// particle nearest to the mean position of its particles (of two equally near, the
    /// one with the smaller label offset).
    CentreOfMass,
}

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
    /// Coarse-grains a snapshot with `boxes` boxes (`boxes >= 1`); clusters are
    /// separated by one empty box (SPEC §2).
    #[must_use]
    pub fn new(snap: &Snapshot, boxes: usize) -> Self {
        Frame::separated(snap, boxes, &[Separator::ONE]).swap_remove(0)
    }

    /// The snapshot coarse-grained once per separator (`boxes >= 1`): the boxes are
    /// found once, then the clusters under each separator, in the order given.
    #[must_use]
    pub fn separated(snap: &Snapshot, boxes: usize, separators: &[Separator]) -> Vec<Frame> {
        Frame::coarse_grained(snap, boxes, separators, true)
    }

    /// [`Frame::separated`] without the clusters' velocities (`u_c` and `sigma` are 0) or
    /// the sticky gas's aggregates:
    /// the partition alone, all that successors need.
    #[must_use]
    pub fn partitions(snap: &Snapshot, boxes: usize, separators: &[Separator]) -> Vec<Frame> {
        Frame::coarse_grained(snap, boxes, separators, false)
    }

    fn coarse_grained(
        snap: &Snapshot,
        boxes: usize,
        separators: &[Separator],
        velocities: bool,
    ) -> Vec<Frame> {
        let n = snap.len();
        let b = boxes.max(1);
        let steps = box_steps(snap, b);
        let energy = snap.energy();
        separators
            .iter()
            .map(|sep| {
                let clusters = if n == 0 {
                    Vec::new()
                } else {
                    clusters_of(snap, &steps, (b, sep.empty_boxes()), velocities)
                };
                Frame {
                    time: snap.time,
                    n,
                    boxes: b,
                    clusters,
                    energy,
                    // read at observation times only (the sticky gas's aggregates)
                    aggregates: snap.aggregates.clone().filter(|_| velocities),
                }
            })
            .collect()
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
            for r in label_ranges(cl.start as usize, cl.size as usize, self.n) {
                owner[r].fill(c as u32);
            }
        }
        owner
    }

    /// The successor of each cluster of `self` in the later frame `later` (same
    /// particles) by [`SuccessorRule::MostParticles`], and whether its particles are
    /// spread over more than one cluster of `later` (a split).
    #[must_use]
    pub fn successors(&self, later: &Frame) -> Vec<Successor> {
        self.successors_by(later, &later.owners(), None)
    }

    /// The successors by `rule`; [`SuccessorRule::CentreOfMass`] needs the later
    /// frame's snapshot (its positions).
    #[must_use]
    pub fn successors_with(
        &self,
        later: &Frame,
        rule: SuccessorRule,
        later_snapshot: &Snapshot,
    ) -> Vec<Successor> {
        self.successors_owned(later, &later.owners(), rule, later_snapshot)
    }

    /// [`Self::successors_with`] given `later`'s [`Self::owners`] (made once for every
    /// interval that ends on `later`).
    #[must_use]
    pub fn successors_owned(
        &self,
        later: &Frame,
        owner: &[u32],
        rule: SuccessorRule,
        later_snapshot: &Snapshot,
    ) -> Vec<Successor> {
        match rule {
            SuccessorRule::MostParticles => self.successors_by(later, owner, None),
            SuccessorRule::CentreOfMass => self.successors_by(later, owner, Some(later_snapshot)),
        }
    }

    /// The successors: by most particles without `centre`, else by the centre of mass
    /// in `centre`'s positions; `owner` is `later`'s owner of each particle.
    fn successors_by(
        &self,
        later: &Frame,
        owner: &[u32],
        centre: Option<&Snapshot>,
    ) -> Vec<Successor> {
        debug_assert_eq!(self.n, later.n);
        debug_assert_eq!(owner.len(), later.n);
        let mut count = vec![0u32; later.clusters.len()];
        let mut touched: Vec<u32> = Vec::new();
        let mut out = Vec::with_capacity(self.clusters.len());
        for cl in &self.clusters {
            let ranges = label_ranges(cl.start as usize, cl.size as usize, self.n);
            for r in &ranges {
                for &o in &owner[r.clone()] {
                    if count[o as usize] == 0 {
                        touched.push(o);
                    }
                    count[o as usize] += 1;
                }
            }
            let best = match centre {
                None => most_particles(&touched, &count, later),
                Some(snap) => owner[centre_particle(snap, cl)],
            };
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

/// Of the clusters `touched` (with `count` of a cluster's particles each), the one
/// holding most; ties go to the larger, then the first in ring order.
fn most_particles(touched: &[u32], count: &[u32], later: &Frame) -> u32 {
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
    best
}

/// The label of the particle of `cl` nearest to the mean of their positions in
/// `snap` (positions unwrapped along the cluster, so a cluster across the end of the
/// label range is one interval); of two equally near, the first.
fn centre_particle(snap: &Snapshot, cl: &Cluster) -> usize {
    let (n, start, m) = (snap.len(), cl.start as usize, cl.size as usize);
    let x = |q: usize| -> f64 {
        let l = start + q;
        if l < n {
            snap.x[l]
        } else {
            snap.x[l - n] + snap.length
        }
    };
    let mean = (0..m).map(x).sum::<f64>() / m as f64;
    // positions are non-decreasing along the cluster: the first at or beyond the mean,
    // or the one before it
    let (mut lo, mut hi) = (0, m);
    while lo < hi {
        let mid = (lo + hi) / 2;
        if x(mid) < mean {
            lo = mid + 1
        } else {
            hi = mid
        }
    }
    let q = if lo == m || (lo > 0 && mean - x(lo - 1) <= x(lo) - mean) {
        lo - 1
    } else {
        lo
    };
    (start + q) % n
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

/// Box of every particle (its position wrapped into `[0, L)`, as
/// [`Snapshot::wrapped`]), as the forward distance in boxes from each particle to the
/// next (the last particle's next is particle 0): 0 in the same box, 1 in the next box,
/// `d >= 2` with `d - 1` empty boxes between; `B` for a neighbour a whole ring away.
fn box_steps(snap: &Snapshot, b: usize) -> Vec<u32> {
    let n = snap.len();
    let length = snap.length;
    let width = length / b as f64;
    // the wrap of `Snapshot::wrapped`, bit for bit, without a division on the common path
    let wrap = |x: f64| -> f64 {
        let y = if (0.0..length).contains(&x) {
            x
        } else if (length..2.0 * length).contains(&x) {
            x - length
        } else if (-length..0.0).contains(&x) {
            x + length
        } else {
            x.rem_euclid(length)
        };
        if y >= length { 0.0 } else { y }
    };
    let bx: Vec<u32> = snap
        .x
        .iter()
        .map(|&x| ((wrap(x) / width) as usize).min(b - 1) as u32)
        .collect();
    let b32 = b as u32;
    (0..n)
        .map(|i| {
            let j = if i + 1 == n { 0 } else { i + 1 };
            let gap = snap.gap(i);
            if gap <= 0.0 {
                return 0; // coincident up to rounding
            }
            let d = if bx[j] >= bx[i] {
                bx[j] - bx[i]
            } else {
                bx[j] + b32 - bx[i]
            };
            if d == 0 && gap > 0.5 * length { b32 } else { d }
        })
        .collect()
}

/// The clusters of a snapshot whose box steps are `steps`: a cluster ends where the
/// step to the next particle crosses at least `empty` empty boxes (`step > empty`).
fn clusters_of(
    snap: &Snapshot,
    steps: &[u32],
    (b, empty): (usize, u32),
    velocities: bool,
) -> Vec<Cluster> {
    let n = steps.len();
    let breaks: Vec<usize> = (0..n).filter(|&i| steps[i] > empty).collect();
    let first_box = |i: usize| -> u32 {
        let width = snap.length / b as f64;
        ((snap.wrapped(i) / width) as usize).min(b - 1) as u32
    };
    if breaks.is_empty() {
        return vec![make_cluster(
            snap,
            (0, n),
            (first_box(0), b as u32),
            velocities,
        )];
    }
    let mut clusters = Vec::with_capacity(breaks.len());
    for (k, &end) in breaks.iter().enumerate() {
        // cluster from the particle after the previous break to `end`
        let prev = breaks[(k + breaks.len() - 1) % breaks.len()];
        let start = if prev + 1 == n { 0 } else { prev + 1 };
        let size = if end >= start {
            end - start + 1
        } else {
            end + n - start + 1
        };
        let span = label_ranges(start, size - 1, n)
            .into_iter()
            .map(|r| steps[r].iter().map(|&d| d as usize).sum::<usize>())
            .sum::<usize>()
            + 1;
        clusters.push(make_cluster(
            snap,
            (start, size),
            (first_box(start), span as u32),
            velocities,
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
    clusters
}

/// The labels `start, start + 1, ...` (`len` of them, modulo `n`) as two contiguous
/// index ranges (the second empty unless they wrap past `n - 1`).
fn label_ranges(start: usize, len: usize, n: usize) -> [std::ops::Range<usize>; 2] {
    if start + len <= n {
        [start..start + len, 0..0]
    } else {
        [start..n, 0..start + len - n]
    }
}

/// The cluster of labels `start..start + size` (modulo `N`) in boxes
/// `first_box..first_box + boxes`; its `u_c` and `sigma` only with `velocities`.
fn make_cluster(
    snap: &Snapshot,
    (start, size): (usize, usize),
    (first_box, boxes): (u32, u32),
    velocities: bool,
) -> Cluster {
    let (mut u_c, mut sigma) = (0.0, 0.0);
    if velocities {
        let ranges = label_ranges(start, size, snap.len());
        let us = || {
            ranges
                .iter()
                .flat_map(|r| snap.u[r.clone()].iter().copied())
        };
        let m = size as f64;
        u_c = us().sum::<f64>() / m;
        sigma = us().map(|u| (u - u_c).powi(2)).sum::<f64>() / m;
    }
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

    /// The clusters by the SPEC's words, box by box: occupied boxes, stretches of them
    /// separated by at least `empty` empty boxes (with wrap-around); each cluster as
    /// (first box, particles), sorted by first box.
    fn by_boxes(x: &[f64], length: f64, b: usize, empty: usize) -> Vec<(u32, u32)> {
        let box_of = |v: f64| ((v.rem_euclid(length) / (length / b as f64)) as usize).min(b - 1);
        let mut count = vec![0u32; b];
        for &v in x {
            count[box_of(v)] += 1;
        }
        // a cluster starts at an occupied box preceded by at least `empty` empty ones
        let starts: Vec<usize> = (0..b)
            .filter(|&k| count[k] > 0 && (1..=empty).all(|d| count[(k + b - d) % b] == 0))
            .collect();
        if starts.is_empty() {
            return vec![(box_of(x[0]) as u32, x.len() as u32)];
        }
        let mut out: Vec<(u32, u32)> = starts
            .iter()
            .enumerate()
            .map(|(i, &k)| {
                let end = starts[(i + 1) % starts.len()];
                let span = if end > k { end - k } else { end + b - k };
                let size = (0..span).map(|d| count[(k + d) % b]).sum();
                (k as u32, size)
            })
            .collect();
        out.sort_unstable();
        out
    }

    #[test]
    fn clusters_agree_with_boxes_counted_one_by_one() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for case in 0..400 {
            let n = rng.random_range(2..40);
            let b = rng.random_range(3..60);
            let length = 10.0;
            let shift = [0.0, length, -length][case % 3];
            let mut x: Vec<f64> = (0..n).map(|_| rng.random_range(0.0..length)).collect();
            x.sort_by(f64::total_cmp);
            // unwrapped by a whole ring now and then, as after winding
            let x: Vec<f64> = x.iter().map(|v| v + shift).collect();
            let u: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
            let snap = Snapshot {
                time: 0.0,
                length,
                x: x.clone(),
                u,
                aggregates: None,
            };
            let frames = Frame::separated(&snap, b, &[Separator::ONE, Separator::TWO]);
            for (f, empty) in frames.iter().zip([1, 2]) {
                let mut got: Vec<(u32, u32)> =
                    f.clusters().iter().map(|c| (c.first_box, c.size)).collect();
                got.sort_unstable();
                assert_eq!(
                    got,
                    by_boxes(&x, length, b, empty),
                    "case {case}: n {n} b {b} sep {empty}"
                );
            }
        }
    }

    #[test]
    fn two_empty_boxes_join_what_one_splits() {
        // boxes 2,3 | 5 | 8: one empty box between 3 and 5, two between 5 and 8
        let snap = Ring::new(10.0, &[2.5, 3.9, 5.1, 8.2], &[0.0; 4])
            .unwrap()
            .snapshot(0.0);
        let f = Frame::separated(&snap, 10, &[Separator::ONE, Separator::TWO]);
        assert_eq!(summary(&f[0]), vec![(0, 2), (2, 1), (3, 1)]);
        assert_eq!(summary(&f[1]), vec![(0, 3), (3, 1)]);
        assert_eq!(Separator::new(0), None);
    }

    #[test]
    fn the_centre_of_mass_successor_can_differ_from_the_majority() {
        // L = 20, 20 boxes: before, one cluster of five in boxes 0-1
        let before = frame(20.0, &[0.1, 0.2, 0.3, 1.1, 1.2], &[0.0; 5], 20);
        // after: {0, 1, 2} in box 0, {3} in box 10, {4} in box 18; the mean position is
        // 29.6 / 5 = 5.92, nearer to particle 3 (10.5, 4.58 away) than to particle 2
        // (0.3, 5.62 away)
        let after = Ring::new(20.0, &[0.1, 0.2, 0.3, 10.5, 18.5], &[0.0; 5])
            .unwrap()
            .snapshot(0.0);
        let later = Frame::new(&after, 20);
        assert_eq!(summary(&later), vec![(0, 3), (3, 1), (4, 1)]);
        let most = before.successors(&later);
        let centre = before.successors_with(&later, SuccessorRule::CentreOfMass, &after);
        assert_eq!((most[0].index, most[0].size, most[0].split), (0, 3, true));
        assert_eq!(
            (centre[0].index, centre[0].size, centre[0].split),
            (1, 1, true)
        );
        // with most particles as the rule, successors_with is successors
        assert_eq!(
            before.successors_with(&later, SuccessorRule::MostParticles, &after),
            most
        );
        // a cluster across the end of the labels: positions unwrapped along it
        let snap = Ring::new(20.0, &[0.1, 0.2, 10.0, 19.8, 19.9], &[0.0; 5])
            .unwrap()
            .snapshot(0.0);
        let before = Frame::new(&snap, 20);
        assert_eq!(summary(&before), vec![(3, 4), (2, 1)]);
        let c = before.successors_with(&before, SuccessorRule::CentreOfMass, &snap);
        assert_eq!((c[0].index, c[0].size, c[0].split), (0, 4, false));
    }
}
