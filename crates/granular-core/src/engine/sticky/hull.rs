//! The exact state of the sticky gas at any time, from a convex hull, without dynamics.
//!
//! # The open line (E, Rykov & Sinai 1996)
//!
//! Particles `i = 0..N` of unit mass, in order on the line, start at `q_i` with velocities
//! `v_i`. Let `y_i = q_i + v_i t` be the free-flight positions at time `t` and
//!
//! ```text
//! S_0 = 0,    S_k = Σ_{i<k} y_i    (k = 1..N).
//! ```
//!
//! The aggregates at time `t` are the faces of the lower convex hull of the points
//! `(k, S_k)`: consecutive hull vertices `a < b` bound the aggregate of particles
//! `a..b`, of mass `b - a`, at the position `(S_b - S_a)/(b - a)`, the slope of the face
//! (the centre of mass of the members' free flights: an aggregate moves like the centre
//! of mass of free particles, because momentum is conserved). Convexity is the statement
//! that aggregates are ordered; a chord below some point would be two aggregates that
//! have crossed. Collinear points count as merged (aggregates in contact at `t`).
//!
//! # The ring
//!
//! Unfold the ring of length `L` into the periodic line: label `i + jN` is particle `i`
//! shifted by `jL`, so `y_{i+N} = y_i + L`. The sticky dynamics of this periodic system
//! is the ring's. Write `y_i = (L/N)(i + 1/2) + ȳ + e_i`, with `e` periodic and of mean
//! zero. Then for every integer `k`
//!
//! ```text
//! S_k = (L / 2N) k^2 + ȳ k + E_k,    E_k = Σ_{i<k} e_i   (E periodic, E_{k+N} = E_k),
//! ```
//!
//! a convex parabola plus a periodic sequence. Adding the linear term `ȳ k` (the total
//! momentum, which grows `ȳ` by `P t / N`, and the mean position) moves every slope by
//! `ȳ` and changes no face, so the total momentum needs no special treatment: it is a
//! Galilean boost. With zero total momentum `ȳ` is constant in time, and the ring is the
//! *periodic* hull problem of `(k, (L/2N) k^2 + E_k)`.
//!
//! The map `(k, S) -> (k + N, S + L k + const)` sends the point set to itself and is a
//! shear plus a translation, which keeps lines and "below"; so the hull is periodic:
//! face `[a, b]` comes with face `[a + N, b + N]`, whose slope is `L` larger. Two faces
//! cannot overlap, so no face is longer than `N` (length `N` exactly when everything has
//! merged). Hence the hull of the window `k = -2N..=2N` has the same vertices in
//! `[-N, N]` as the infinite hull (a face through such a vertex ends inside the window),
//! and one period of faces, starting with the one that holds particle 0, is the state
//! of the ring.
//!
//! The turn test is done in the reduced variables: `b` is not a vertex between `a < b < c`
//! when
//!
//! ```text
//! (E_b - E_a)/(b - a) - (E_c - E_b)/(c - b) >= (L / 2N)(c - a),
//! ```
//!
//! the difference of the two face slopes, i.e. the gap between the two candidate
//! aggregates; no number of size `L k` ever enters, which keeps the test well
//! conditioned for large `N`. Cost: `O(N)` per time.

use super::Aggregate;
use crate::ring::Ring;

/// Bad input for the hull oracle.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HullError {
    /// Positions and velocities of different lengths, or no particle at all.
    #[error("need as many velocities as positions, and at least one particle")]
    Lengths,
    /// Positions out of order or not finite, or velocities not finite.
    #[error("particle {0} is out of order or not finite")]
    BadParticle(usize),
    /// Negative or non-finite time.
    #[error("time must be finite and non-negative, got {0}")]
    BadTime(f64),
}

fn check_time(t: f64) -> Result<(), HullError> {
    if t.is_finite() && t >= 0.0 {
        Ok(())
    } else {
        Err(HullError::BadTime(t))
    }
}

/// Vertices of the lower convex hull of points `k in lo..=hi`, given as a predicate
/// `drop(a, b, c)` that says the middle point `b` is not a vertex (monotone chain).
fn lower_hull(lo: i64, hi: i64, mut drop: impl FnMut(i64, i64, i64) -> bool) -> Vec<i64> {
    let mut v: Vec<i64> = Vec::with_capacity(64);
    for c in lo..=hi {
        while v.len() >= 2 && drop(v[v.len() - 2], v[v.len() - 1], c) {
            v.pop();
        }
        v.push(c);
    }
    v
}

/// The aggregates at time `t` of sticky particles on the open line starting at
/// positions `x` (non-decreasing) with velocities `u`, from left to right.
///
/// `first` is the label of each aggregate's leftmost particle, `x` its position and `u`
/// its velocity at `t`.
///
/// ```
/// use granular_core::engine::sticky::hull;
/// // Particles at 0, 2, 3 with velocities 1, 0, 0: 0 hits 1 at t = 2, the pair (speed
/// // 1/2) hits 2 at t = 4; at t = 5 all three move at 1/3 from x = 3 + 1/3.
/// let a = hull::line(&[0.0, 2.0, 3.0], &[1.0, 0.0, 0.0], 5.0).unwrap();
/// assert_eq!(a.len(), 1);
/// assert!((a[0].x - 10.0 / 3.0).abs() < 1e-14 && (a[0].u - 1.0 / 3.0).abs() < 1e-15);
/// ```
pub fn line(x: &[f64], u: &[f64], t: f64) -> Result<Vec<Aggregate>, HullError> {
    check_time(t)?;
    let n = x.len();
    if n == 0 || u.len() != n || u32::try_from(n).is_err() {
        return Err(HullError::Lengths);
    }
    for i in 0..n {
        if !(x[i].is_finite() && u[i].is_finite()) || (i > 0 && x[i] < x[i - 1]) {
            return Err(HullError::BadParticle(i));
        }
    }
    // Shift by the first position: faces do not change, slopes move by x[0].
    let mut s = Vec::with_capacity(n + 1);
    s.push(0.0);
    let mut acc = 0.0;
    for i in 0..n {
        acc += (x[i] - x[0]) + u[i] * t;
        s.push(acc);
    }
    let slope = |a: i64, b: i64| (s[b as usize] - s[a as usize]) / (b - a) as f64;
    let v = lower_hull(0, n as i64, |a, b, c| slope(a, b) >= slope(b, c));
    Ok(v.windows(2)
        .map(|w| {
            let (a, b) = (w[0] as usize, w[1] as usize);
            let mass = b - a;
            let p: f64 = u[a..b].iter().sum();
            Aggregate {
                first: a as u32,
                mass: mass as u32,
                x: x[0] + slope(w[0], w[1]),
                u: p / mass as f64,
            }
        })
        .collect())
}

/// The aggregates at time `t` of the sticky gas on a ring that starts in state `ring`
/// (particles stamped at time 0), in ring order starting with the aggregate that holds
/// particle 0, as [`super::StickyEngine::aggregates`] lists them.
///
/// ```
/// use granular_core::engine::sticky::hull;
/// use granular_core::ring::Ring;
/// // Particle 1 at 9 moving right meets particle 0 at 0.5 moving left across x = L = 10
/// // at t = 0.75: the pair rests at 9.75 (particle 0 at -0.25, unwrapped).
/// let ring = Ring::new(10.0, &[0.5, 9.0], &[-1.0, 1.0]).unwrap();
/// let a = hull::ring(&ring, 1.0).unwrap();
/// assert_eq!((a.len(), a[0].first, a[0].mass), (1, 1, 2));
/// assert!((a[0].x - 9.75).abs() < 1e-13 && a[0].u == 0.0);
/// ```
pub fn ring(ring: &Ring, t: f64) -> Result<Vec<Aggregate>, HullError> {
    check_time(t)?;
    let n = ring.len();
    if n == 0 || u32::try_from(n).is_err() {
        return Err(HullError::Lengths);
    }
    let length = ring.length();
    let cell = length / n as f64;
    let p = ring.particles();
    // Deviations from the lattice, e_i = y_i - (L/N)(i + 1/2) - ȳ, and their prefix sums
    // over one period: E[k] for k = 0..N, E[N] = 0 by construction.
    let d: Vec<f64> = p
        .iter()
        .enumerate()
        .map(|(i, q)| q.at(0.0) + q.u * t - cell * (i as f64 + 0.5))
        .collect();
    let mean = d.iter().sum::<f64>() / n as f64;
    let mut e = Vec::with_capacity(n + 1);
    e.push(0.0);
    let mut acc = 0.0;
    for &di in &d {
        acc += di - mean;
        e.push(acc);
    }
    // Close the period exactly (the last prefix sum is zero up to rounding).
    e[n] = 0.0;
    let ni = n as i64;
    let big_e = |k: i64| e[k.rem_euclid(ni) as usize];
    let reduced_slope = |a: i64, b: i64| (big_e(b) - big_e(a)) / (b - a) as f64;
    let curvature = 0.5 * cell;
    let v = lower_hull(-2 * ni, 2 * ni, |a, b, c| {
        reduced_slope(a, b) - reduced_slope(b, c) >= curvature * (c - a) as f64
    });
    // The face holding particle 0: the last vertex <= 0.
    let start = v.iter().rposition(|&k| k <= 0).ok_or(HullError::Lengths)?;
    let mut out = Vec::new();
    let mut j = start;
    while j + 1 < v.len() && v[j] < v[start] + ni {
        let (a, b) = (v[j], v[j + 1]);
        let first = a.rem_euclid(ni);
        let mass = (b - a) as usize;
        // Slope of the face [a, b], moved to the copy that starts at label `first`.
        let shift = ((first - a) / ni) as f64 * length;
        let x = curvature * (a + b) as f64 + mean + reduced_slope(a, b) + shift;
        let momentum: f64 = (a..b).map(|k| p[k.rem_euclid(ni) as usize].u).sum();
        out.push(Aggregate {
            first: first as u32,
            mass: mass as u32,
            x,
            u: momentum / mass as f64,
        });
        j += 1;
    }
    Ok(out)
}
