//! One velocity-Verlet step of the soft gas, over a structure of arrays.
//!
//! The state is kept as *gaps*, not positions: `h[i]` is the distance from particle `i`
//! to particle `i+1` (the last gap wraps around the ring), in the contracted
//! coordinates where a contact is a negative gap, overlap `xi = -h` (see [`super`] for
//! why). Gaps keep full relative precision however far the particles have travelled,
//! which matters for overlaps of `1e-7` late in a run; positions are rebuilt from the
//! gaps only for a snapshot.
//!
//! A step of length `dt`, kick-drift-kick with forces between ring neighbours:
//!
//! 1. `u += dt/2 · acc` (half kick; fused with the previous step's second half kick
//!    when steps follow each other within one `advance`);
//! 2. `h[i] += dt · (u[i+1] - u[i])` (drift). The same dense pass marks the *active*
//!    gaps, those in contact (`h < 0`) or closing fast enough to touch within the
//!    horizon (`h < reach · g`), and lists them;
//! 3. over the active gaps only (and those active one step earlier, whose contacts may
//!    have ended): the force `F = max(0, k xi^a + gamma xi^b xi_dot)`, the contact
//!    bookkeeping and the statistics of the time-step rule. The damping needs the
//!    relative velocity at the end of the step, which the second half kick has not
//!    given yet: it is predicted as `u + dt/2 · acc_old` (an Euler predictor, error
//!    `O(dt^2)` in the force, so the scheme stays second order; with `gamma = 0` this is
//!    exactly velocity Verlet, symplectic at fixed `dt`);
//! 4. `acc[i] = F[i-1] - F[i]` (unit masses), `u += dt/2 · acc` (second half kick).
//!
//! Passes 1, 2 and 4 are loops over contiguous slices without branches, which the
//! compiler vectorises (the list of active gaps is written branch-free); pass 3 costs in
//! proportion to the contacts, a few percent of the gaps in a dilute gas. Nothing is
//! allocated per step.

use super::contact::{Contact, MU};

/// Powers `(xi^a, xi^b)` of an overlap `xi >= 0`.
pub(crate) trait Powers: Copy {
    /// `(xi^a, xi^b)`.
    fn eval(&self, x: f64) -> (f64, f64);
    /// `xi^b`.
    fn eval_b(&self, x: f64) -> f64;
}

/// Exponents that are multiples of 1/4 below 8: products of `x^(1/4), x^(1/2), x, x^2,
/// x^4` chosen by the bits of `4a` and `4b` (no `powf`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Quarters {
    qa: u32,
    qb: u32,
}

impl Quarters {
    /// `Some` when both exponents are multiples of 1/4 below 8.
    pub(crate) fn new(a: f64, b: f64) -> Option<Self> {
        let q = |e: f64| {
            let s = 4.0 * e;
            (s.fract() == 0.0 && (0.0..32.0).contains(&s)).then_some(s as u32)
        };
        Some(Quarters {
            qa: q(a)?,
            qb: q(b)?,
        })
    }
}

#[inline(always)]
fn pick(bit: bool, v: f64) -> f64 {
    if bit { v } else { 1.0 }
}

/// `x^(q/4)` for `q < 32`, by products chosen with the bits of `q`.
#[inline(always)]
fn quarter_power(x: f64, q: u32) -> f64 {
    let s = x.sqrt();
    let r = s.sqrt();
    let x2 = x * x;
    let x4 = x2 * x2;
    pick(q & 1 != 0, r)
        * pick(q & 2 != 0, s)
        * pick(q & 4 != 0, x)
        * pick(q & 8 != 0, x2)
        * pick(q & 16 != 0, x4)
}

impl Powers for Quarters {
    #[inline(always)]
    fn eval(&self, x: f64) -> (f64, f64) {
        (quarter_power(x, self.qa), quarter_power(x, self.qb))
    }

    #[inline(always)]
    fn eval_b(&self, x: f64) -> f64 {
        quarter_power(x, self.qb)
    }
}

/// Any exponents, by `powf`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct General {
    a: f64,
    b: f64,
}

impl General {
    pub(crate) fn new(a: f64, b: f64) -> Self {
        General { a, b }
    }
}

impl Powers for General {
    #[inline(always)]
    fn eval(&self, x: f64) -> (f64, f64) {
        (x.powf(self.a), x.powf(self.b))
    }

    #[inline(always)]
    fn eval_b(&self, x: f64) -> f64 {
        x.powf(self.b)
    }
}

/// The soft gas as arrays (indexed by particle, or by the gap to its right).
#[derive(Debug, Clone)]
pub(crate) struct State {
    /// Contracted gaps; `h < 0` is an overlap.
    pub h: Vec<f64>,
    /// Velocities (at the current time between calls; half-step velocities inside a
    /// sequence of fused steps).
    pub u: Vec<f64>,
    /// Accelerations at the current time.
    pub acc: Vec<f64>,
    /// Contact force of each gap (zero outside the active list).
    pub force: Vec<f64>,
    /// Approach speed at which each gap's current contact began; 0 when not in contact.
    pub onset: Vec<f64>,
    /// The active gaps of the last step.
    active: Vec<u32>,
    /// The active gaps of the step before.
    before: Vec<u32>,
    /// Unwrapped position of particle 0.
    pub x0: f64,
}

/// What one step saw, for the time-step rule, the counters and the checks.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct StepStats {
    /// Largest `v^2` over contacts (energy-equivalent approach speed) and over pairs that
    /// may touch within the horizon.
    pub v2_max: f64,
    /// Largest `xi^b` over contacts and pairs about to touch, at the overlap they may
    /// reach within the horizon (the damping rate is `gamma xi^b / mu`).
    pub damp_max: f64,
    /// Contacts that ended in this step.
    pub ended: u64,
    /// Of those, the ones counted as elastic.
    pub elastic: u64,
    /// Gaps whose overlap reached the diameter (or are not finite).
    pub passed: u64,
}

/// Constants of the force loop.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Params {
    pub k: f64,
    pub gamma: f64,
    /// `2k / ((a+1) mu)`: `v^2 = g^2 + kappa xi^(a+1)` is a contact's energy-equivalent speed.
    pub kappa: f64,
    /// The diameter: an overlap this large means the centres met.
    pub diameter: f64,
    /// A contact counts as elastic when its separation speed is at least this fraction
    /// of its approach speed.
    pub elastic_r: f64,
}

impl Params {
    pub(crate) fn new(c: &Contact, diameter: f64, elastic_r: f64) -> Self {
        Params {
            k: c.k,
            gamma: c.gamma,
            kappa: 2.0 * c.k / ((c.a + 1.0) * MU),
            diameter,
            elastic_r,
        }
    }
}

/// Gaps per block of the drift pass: a block is vectorised, and scanned for active
/// gaps only if one of them is.
const BLOCK: usize = 8;

/// Whether gap `h` means the centres met: overlap at least the diameter, or not a
/// number (a state gone bad counts as passed).
#[inline(always)]
#[allow(clippy::neg_cmp_op_on_partial_ord)] // NaN must count
pub(crate) fn centres_met(h: f64, diameter: f64) -> bool {
    !(h > -diameter)
}

/// Whether gap `h` closing at `g` is active: in contact, or within `reach · g` of it.
#[inline(always)]
fn is_active(h: f64, g: f64, reach: f64) -> bool {
    h < (reach * g).max(0.0)
}

/// Pass 2: `h[i] += dt (u[i+1] - u[i])`, the active gaps appended to `list` in order.
/// Returns the number of gaps whose overlap reached `diameter` or that are not finite.
fn drift(h: &mut [f64], u: &[f64], dt: f64, reach: f64, diameter: f64, list: &mut Vec<u32>) -> u64 {
    let n = h.len();
    let m = n - 1;
    let mut passed = 0u64;
    let blocks = m / BLOCK;
    for (b, (hb, (ul, ur))) in h[..blocks * BLOCK]
        .chunks_exact_mut(BLOCK)
        .zip(
            u[..blocks * BLOCK]
                .chunks_exact(BLOCK)
                .zip(u[1..=blocks * BLOCK].chunks_exact(BLOCK)),
        )
        .enumerate()
    {
        let mut any = false;
        let mut bad = 0u32;
        for k in 0..BLOCK {
            let hn = hb[k] + dt * (ur[k] - ul[k]);
            hb[k] = hn;
            bad += u32::from(centres_met(hn, diameter));
            any |= is_active(hn, ul[k] - ur[k], reach);
        }
        passed += u64::from(bad);
        if any {
            for k in 0..BLOCK {
                if is_active(hb[k], ul[k] - ur[k], reach) {
                    list.push((b * BLOCK + k) as u32);
                }
            }
        }
    }
    for i in blocks * BLOCK..n {
        let j = if i + 1 == n { 0 } else { i + 1 };
        let hn = h[i] + dt * (u[j] - u[i]);
        h[i] = hn;
        passed += u64::from(centres_met(hn, diameter));
        if is_active(hn, u[i] - u[j], reach) {
            list.push(i as u32);
        }
    }
    passed
}

impl State {
    /// A state from the position of particle 0, contracted gaps and velocities, with no
    /// forces yet: a step of length 0 computes them (and changes nothing else).
    pub(crate) fn new(x0: f64, h: Vec<f64>, u: Vec<f64>) -> Self {
        let n = h.len();
        State {
            h,
            u,
            acc: vec![0.0; n],
            force: vec![0.0; n],
            onset: vec![0.0; n],
            active: Vec::with_capacity(n),
            before: Vec::with_capacity(n),
            x0,
        }
    }

    /// Pass 1: the first half kick, `u += kick · acc` (also the position of particle 0
    /// is drifted here, with the half-step velocity, by `dt`).
    pub(crate) fn kick(&mut self, kick: f64) {
        for (u, a) in self.u.iter_mut().zip(&self.acc) {
            *u += kick * a;
        }
    }

    /// Passes 2 and 3 of a step of length `dt` (the first half kick done), with `reach`
    /// the horizon times 2 within which a closing pair counts as about to touch.
    pub(crate) fn drift_and_forces<P: Powers>(
        &mut self,
        pw: &P,
        p: &Params,
        dt: f64,
        reach: f64,
    ) -> StepStats {
        let hdt = 0.5 * dt;
        let n = self.u.len();
        self.x0 += dt * self.u[0];
        let mut st = StepStats::default();
        // 2. drift; list the active gaps
        std::mem::swap(&mut self.active, &mut self.before);
        self.active.clear();
        st.passed = drift(
            &mut self.h,
            &self.u,
            dt,
            reach,
            p.diameter,
            &mut self.active,
        );
        // 3a. gaps active before: their force is recomputed below or is zero now; a
        // contact among them that opened has ended
        for &i in &self.before {
            let i = i as usize;
            self.force[i] = 0.0;
            let was = self.onset[i];
            if was > 0.0 && self.h[i] >= 0.0 {
                let j = if i + 1 == n { 0 } else { i + 1 };
                let g_sep = self.u[j] - self.u[i];
                st.ended += 1;
                st.elastic += u64::from(g_sep >= p.elastic_r * was);
                self.onset[i] = 0.0;
            }
        }
        // 3b. forces of the active gaps
        let half_reach = 0.5 * reach;
        for &i in &self.active {
            let i = i as usize;
            let j = if i + 1 == n { 0 } else { i + 1 };
            let g_half = self.u[i] - self.u[j];
            let g = g_half + hdt * (self.acc[i] - self.acc[j]);
            let xi = -self.h[i];
            let contact = xi > 0.0;
            let x = if contact { xi } else { 0.0 };
            let (pa, pb) = pw.eval(x);
            let f = (p.k * pa + p.gamma * pb * g).max(0.0);
            self.force[i] = if contact { f } else { 0.0 };
            let v2 = if contact {
                g * g + p.kappa * x * pa
            } else {
                g * g
            };
            st.v2_max = st.v2_max.max(v2);
            // damping rate at the overlap the pair may reach within the horizon: the
            // onset step of a strongly damped contact must already be resolved
            st.damp_max = st.damp_max.max(pw.eval_b(x + g.max(0.0) * half_reach));
            if contact && self.onset[i] == 0.0 {
                self.onset[i] = g_half.max(f64::MIN_POSITIVE);
            }
        }
        st
    }

    /// Pass 4: accelerations from the forces and the kick `u += kick · acc` (`dt/2`, or
    /// `dt/2` plus the next step's first half kick when steps are fused).
    pub(crate) fn accelerate(&mut self, kick: f64) {
        let n = self.u.len();
        let f = &self.force;
        let a0 = f[n - 1] - f[0];
        self.acc[0] = a0;
        self.u[0] += kick * a0;
        for (((a, u), &fl), &fr) in self.acc[1..]
            .iter_mut()
            .zip(&mut self.u[1..])
            .zip(&f[..n - 1])
            .zip(&f[1..])
        {
            *a = fl - fr;
            *u += kick * *a;
        }
    }

    /// Makes `self` a copy of `other`, reusing the buffers (no allocation once sized).
    pub(crate) fn copy_from(&mut self, other: &State) {
        self.h.clone_from(&other.h);
        self.u.clone_from(&other.u);
        self.acc.clone_from(&other.acc);
        self.force.clone_from(&other.force);
        self.onset.clone_from(&other.onset);
        self.active.clone_from(&other.active);
        self.before.clone_from(&other.before);
        self.x0 = other.x0;
    }

    /// Bytes of heap storage.
    pub(crate) fn bytes(&self) -> usize {
        8 * (self.h.capacity()
            + self.u.capacity()
            + self.acc.capacity()
            + self.force.capacity()
            + self.onset.capacity())
            + 4 * (self.active.capacity() + self.before.capacity())
    }

    /// Potential energy stored in the contacts, `Σ k xi^(a+1) / (a+1)`.
    pub(crate) fn potential(&self, c: &Contact) -> f64 {
        self.h
            .iter()
            .filter(|&&h| h < 0.0)
            .map(|&h| c.k * (-h).powf(c.a + 1.0) / (c.a + 1.0))
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quarter_powers_match_powf() {
        for &(a, b) in &[
            (1.0, 0.0),
            (1.5, 0.5),
            (1.5, 2.75),
            (2.0, 1.25),
            (7.75, 0.25),
        ] {
            let q = Quarters::new(a, b).unwrap();
            for &x in &[0.0, 1e-9, 0.003, 0.5, 1.0, 2.7] {
                let (pa, pb) = q.eval(x);
                let (ea, eb) = (x.powf(a), x.powf(b));
                assert!(
                    (pa - ea).abs() <= 1e-14 * ea.max(1e-300),
                    "{x}^{a}: {pa} vs {ea}"
                );
                assert!(
                    (pb - eb).abs() <= 1e-14 * eb.max(1e-300),
                    "{x}^{b}: {pb} vs {eb}"
                );
                assert_eq!(q.eval_b(x), pb);
            }
        }
        assert!(Quarters::new(1.5, 0.3).is_none());
        assert!(Quarters::new(8.0, 1.0).is_none());
    }
}
