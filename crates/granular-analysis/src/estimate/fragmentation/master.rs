//! Does the coarse-grained master equation close? The paper's eq. 3,
//!
//! `dN(m)/dt = Σ_{m'} W(m' -> m; t) N(m') - Σ_{m'} W(m -> m'; t) N(m)`,
//!
//! integrated forward from the measured `N(m, t0)` with the measured rates (SPEC §8)
//! and compared with the measured `N(m, t)` at every later observation time.
//!
//! **Integration.** Between base times `t_k` and `t_{k+1}` the rates are those of the
//! row at base time `t_k` (the average over the intervals its span covers), applied in
//! forward-Euler steps of the rates' own interval `h = dt` (a shorter last step where
//! the gap is not a multiple of `dt`, and where base times are closer than `dt`). A
//! step of exactly `dt` is the measured transition matrix itself: the fractions
//! `dt W(m -> m')` of the clusters of size `m` whose successor has size `m'`. A size
//! with no row at `t_k` keeps its clusters.
//!
//! **Counting.** Every cluster has one successor, but a successor can have several
//! predecessors (two clusters that merge share theirs) or none (the smaller piece of a
//! fragmentation is nobody's successor). The equation as written moves each cluster to
//! its successor's size, so it conserves `Σ_m N(m)` while the measured cluster number
//! falls: a merger is counted once per predecessor and the pieces that are not
//! successors are never born. Three countings are integrated with the same rates:
//!
//! - *clusters* (the equation as written): `N(m)` itself; closure measure
//!   `D_N(t) = Σ_m |N_int - N_meas| / Σ_m N_meas` (SPEC §8), and the ratio of cluster
//!   numbers `Σ N_int / Σ N_meas`, which shows the counting alone;
//! - *particles*: the mass `m N(m)` carried by the same rates (each cluster's
//!   particles go where its successor is), which counts a merger right (both
//!   predecessors' particles end up in the merged cluster) and conserves the number of
//!   particles; it still misplaces the pieces of a fragmentation (they travel with the
//!   successor). Closure measure `D_M(t) = Σ_m |(m N)_int - m N_meas| / Σ_m m N_meas`,
//!   the fraction of particles the equation puts in clusters of the wrong size;
//! - *particles, fragments born*: the same, except that a fragmentation `m -> m' < m`
//!   puts `m'` particles in the successor and the other `m - m'` in a new cluster (a
//!   binary split; the tables do not say how many pieces there were): every particle
//!   is counted once, and both a merger and a binary split land where they should.
//!
//! *Binned*: `D_M` over logarithmic bins of sizes (four per octave), which does not
//! count a particle put one size off, and at late times, when clusters of any one
//! size are rare, is not dominated by the noise of single sizes.
//!
//! **Noise scale.** An exact equation also gives `D > 0`, from the noise of the
//! measured `N(m, t)`: `noise_N = sqrt(2/pi) Σ_m se(N_meas) / Σ_m N_meas` (the mean
//! absolute value of a Gaussian error), and its mass and binned forms. The
//! integration starts from the same realizations and uses their rates, so its noise
//! is correlated with the measurement's: a closed equation can read below this
//! scale, and one that reads far above it does not close.
//!
//! **Start times** are the same for every case, the sticky gas included: the
//! observation times `4^j` (`t0 = 1, 4, 16, ...`) up to a quarter of the last time;
//! each integration runs `HORIZON` (64) times `t0` or to the last time. Errors: the
//! delete-one-block jackknife, each replica integrated from its own `N(m, t0)` with
//! its own rates.

use serde::Serialize;

use granular_observe::jackknife;

use crate::data::{CaseData, StudyData, same};

/// How far past its start time an integration runs, as a factor of `t0`.
pub const HORIZON: f64 = 64.0;

/// One case integrated from one start time.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Closure {
    /// The case.
    pub case: String,
    /// The start time `t0`.
    pub t0: f64,
    /// The closure measures at every base time from `t0` on.
    pub points: Vec<ClosurePoint>,
}

/// The closure measures at one observation time, with jackknife errors.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClosurePoint {
    /// Observation time.
    pub t: f64,
    /// `D_N`: clusters as the equation counts them.
    pub number: Measured,
    /// `D_M`: particles carried by the same rates.
    pub mass: Measured,
    /// `D_M` over logarithmic bins of sizes (`BINS_PER_OCTAVE`): the particles put in
    /// clusters of the wrong size by more than a quarter octave.
    pub mass_binned: Measured,
    /// The binned `D_M` with the other piece of each fragmentation born.
    pub born_binned: Measured,
    /// `Σ N_int / Σ N_meas`.
    pub count_ratio: Measured,
    /// The noise scale of `D_N`: what independent errors of the measured `N(m, t)`
    /// alone would give.
    pub number_noise: f64,
    /// The noise scale of `D_M`.
    pub mass_noise: f64,
    /// The noise scale of the binned `D_M` (the errors of a bin's sizes added in
    /// quadrature).
    pub mass_binned_noise: f64,
}

/// A value with its jackknife standard error.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Measured {
    /// On the full data.
    pub value: f64,
    /// Jackknife standard error (`None` without replicas).
    pub se: Option<f64>,
}

impl Measured {
    fn of(value: f64) -> Self {
        Measured { value, se: None }
    }
}

/// The master equation integrated for every case and start time.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MasterEquation {
    /// The rates' interval `dt` (the Euler step).
    pub dt: f64,
    /// Integrations, by case (study order) then start time.
    pub closures: Vec<Closure>,
    /// Jackknife replicas behind the errors.
    pub replicas: usize,
    /// The first base time from which a rate row's span covers less than the gap to
    /// the next base time (`observe.rates.max_intervals` capped it): from there on the
    /// rows' rates stand for longer spans than they were measured over, and the
    /// closure measures that sampling too. `None`: every row covers its gap.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub partial_rates_from: Option<f64>,
}

/// The master equation on the full data: every case with `N(m, t)` and transition
/// rates, from every start time; errors are added by [`MasterEquation::with_errors`].
/// `None` when no case has both tables.
#[must_use]
pub fn master_equation(data: &StudyData) -> Option<MasterEquation> {
    let dt = data.dt.unwrap_or(1.0);
    let closures: Vec<Closure> = (data.cases.iter())
        .filter_map(|c| Some(Prepared::new(c)?.closures(&c.name, dt, &start_times(c))))
        .flatten()
        .collect();
    let partial_rates_from = (data.cases.iter())
        .filter_map(partial_rates_from)
        .reduce(f64::min);
    (!closures.is_empty()).then_some(MasterEquation {
        dt,
        closures,
        replicas: 0,
        partial_rates_from,
    })
}

/// The first base time of `case` whose rate rows span less than the gap to the next
/// base time (rows without spans are taken to cover their gaps).
fn partial_rates_from(case: &CaseData) -> Option<f64> {
    let times = case.cluster_number.as_ref()?.times();
    let rows = &case.transitions.as_ref()?.rows;
    times.windows(2).find_map(|w| {
        let (t, next) = (w[0], w[1]);
        let (from, to) = rows.iter().find(|r| same(r.t, t))?.span?;
        (to - from < (next - t) * (1.0 - 1e-9)).then_some(t)
    })
}

impl MasterEquation {
    /// The same integrations on a replica (missing ones are `None`).
    #[must_use]
    pub fn replay(&self, replica: &StudyData) -> Vec<Option<Closure>> {
        // closures are by case: one case's tables are prepared at a time
        let mut current: Option<(&str, Option<Prepared>)> = None;
        let mut out = Vec::with_capacity(self.closures.len());
        for c in &self.closures {
            if current.as_ref().is_none_or(|(name, _)| *name != c.case) {
                current = Some((&c.case, replica.case(&c.case).and_then(Prepared::new)));
            }
            let p = current.as_ref().and_then(|(_, p)| p.as_ref());
            out.push(p.and_then(|p| p.closure(&c.case, self.dt, c.t0)));
        }
        out
    }

    /// Adds jackknife errors from the replicas' integrations ([`MasterEquation::replay`]
    /// on each replica); a point takes an error from the replicas that reach it.
    #[must_use]
    pub fn with_errors(mut self, replicas: &[Vec<Option<Closure>>]) -> Self {
        self.replicas = replicas.len();
        for (k, c) in self.closures.iter_mut().enumerate() {
            for p in &mut c.points {
                let at = |f: fn(&ClosurePoint) -> f64| -> Option<f64> {
                    let v: Vec<f64> = replicas
                        .iter()
                        .filter_map(|r| r.get(k)?.as_ref())
                        .filter_map(|rc| rc.points.iter().find(|q| same(q.t, p.t)))
                        .map(f)
                        .filter(|v| v.is_finite())
                        .collect();
                    (v.len() == replicas.len()).then(|| jackknife::standard_error(&v))?
                };
                p.number.se = at(|q| q.number.value);
                p.mass.se = at(|q| q.mass.value);
                p.mass_binned.se = at(|q| q.mass_binned.value);
                p.born_binned.se = at(|q| q.born_binned.value);
                p.count_ratio.se = at(|q| q.count_ratio.value);
            }
        }
        self
    }

    /// The integration of `case` from `t0`.
    #[must_use]
    pub fn closure(&self, case: &str, t0: f64) -> Option<&Closure> {
        self.closures
            .iter()
            .find(|c| c.case == case && same(c.t0, t0))
    }
}

impl Closure {
    /// The point at `t` (an observation time), if the integration reached it.
    #[must_use]
    pub fn at(&self, t: f64) -> Option<&ClosurePoint> {
        self.points.iter().find(|p| same(p.t, t))
    }
}

/// The start times of a case: its observation times `4^j >= 1` up to a quarter of its
/// last observation time.
#[must_use]
pub fn start_times(case: &CaseData) -> Vec<f64> {
    let Some(n) = &case.cluster_number else {
        return Vec::new();
    };
    let times = n.times();
    let Some(&last) = times.last() else {
        return Vec::new();
    };
    times
        .into_iter()
        .filter(|&t| t >= 1.0 && t <= last / 4.0)
        .filter(|&t| {
            let j = t.log(4.0).round();
            same(t, 4f64.powf(j))
        })
        .collect()
}

/// The measured `N(m, t)` of one time, dense in `m` (index `m`), and its errors.
struct Measurement {
    number: Vec<f64>,
    se: Vec<f64>,
}

/// The measured `N(m, t)` at every base time, dense in `m` up to `m_cap`.
fn measurements(case: &CaseData, m_cap: usize) -> Vec<(f64, Measurement)> {
    let Some(table) = &case.cluster_number else {
        return Vec::new();
    };
    let mut out: Vec<(f64, Measurement)> = Vec::new();
    for r in &table.rows {
        if out.last().is_none_or(|(t, _)| !same(*t, r.t)) {
            out.push((
                r.t,
                Measurement {
                    number: vec![0.0; m_cap + 1],
                    se: vec![0.0; m_cap + 1],
                },
            ));
        }
        let Some((_, m)) = out.last_mut() else {
            continue;
        };
        if let Some(k) = index(r.m, m_cap) {
            m.number[k] = finite_or_zero(r.mean);
            m.se[k] = finite_or_zero(r.stderr);
        }
    }
    out
}

/// A size as an index below `m_cap`, if it is one.
fn index(m: f64, m_cap: usize) -> Option<usize> {
    (m >= 1.0 && m.is_finite() && m <= m_cap as f64).then_some(m.round() as usize)
}

fn finite_or_zero(v: f64) -> f64 {
    if v.is_finite() { v } else { 0.0 }
}

/// The rows of one base time: `(m, m_to, W)`, without the diagonal.
type Rates = Vec<(usize, usize, f64)>;

/// The transition rates by base time.
fn rates(case: &CaseData, m_cap: usize) -> Vec<(f64, Rates)> {
    let Some(table) = &case.transitions else {
        return Vec::new();
    };
    let mut out: Vec<(f64, Rates)> = Vec::new();
    for r in &table.rows {
        if out.last().is_none_or(|(t, _)| !same(*t, r.t)) {
            out.push((r.t, Vec::new()));
        }
        let (Some(a), Some(b)) = (index(r.m, m_cap), index(r.m_to, m_cap)) else {
            continue;
        };
        if a != b
            && r.mean.is_finite()
            && r.mean > 0.0
            && let Some((_, v)) = out.last_mut()
        {
            v.push((a, b, r.mean));
        }
    }
    out
}

/// The largest size in either table.
fn largest_size(case: &CaseData) -> Option<usize> {
    let n = case.cluster_number.as_ref()?.rows.iter().map(|r| r.m);
    let w = case.transitions.as_ref()?.rows.iter().map(|r| r.m_to);
    let m = n.chain(w).filter(|m| m.is_finite()).fold(0.0, f64::max);
    (m >= 1.0).then_some(m.round() as usize)
}

/// The integrated distribution in its three countings, dense in `m`.
struct State {
    /// Clusters as the equation counts them.
    n: Vec<f64>,
    /// Particles carried by the same rates (`m N`).
    mass: Vec<f64>,
    /// Particles, with the other piece of each fragmentation born (`m N`).
    born: Vec<f64>,
    /// Scratch: one flow per rate.
    flows: Vec<(f64, f64, f64)>,
}

impl State {
    fn new(n: &[f64]) -> Self {
        let mass: Vec<f64> = n.iter().enumerate().map(|(m, v)| m as f64 * v).collect();
        State {
            n: n.to_vec(),
            born: mass.clone(),
            mass,
            flows: Vec::new(),
        }
    }

    /// One forward-Euler step of length `h`: `n += h (gain - loss)` in each counting.
    /// With fragments born, a fragmentation `m -> m' < m` puts `m'` of the `m`
    /// particles in the successor and the other `m - m'` in a new cluster (a binary
    /// split).
    fn step(&mut self, rates: &Rates, h: f64) {
        self.flows.clear();
        let (n, mass, born) = (&self.n, &self.mass, &self.born);
        (self.flows).extend(rates.iter().map(|&(a, _, w)| {
            let f = h * w;
            (f * n[a], f * mass[a], f * born[a])
        }));
        for (&(a, b, _), &(f_n, f_m, f_b)) in rates.iter().zip(self.flows.iter()) {
            self.n[a] -= f_n;
            self.n[b] += f_n;
            self.mass[a] -= f_m;
            self.mass[b] += f_m;
            self.born[a] -= f_b;
            if b < a {
                let kept = b as f64 / a as f64;
                self.born[b] += f_b * kept;
                self.born[a - b] += f_b * (1.0 - kept);
            } else {
                self.born[b] += f_b;
            }
        }
    }
}

/// Logarithmic bins of sizes per octave for the binned `D_M`.
pub const BINS_PER_OCTAVE: f64 = 4.0;

/// The logarithmic bin of size `m >= 1`.
fn bin_of(m: usize) -> usize {
    ((m as f64).log2() * BINS_PER_OCTAVE).floor() as usize
}

/// The measures of the integrated state against the measurement.
fn compare(t: f64, state: &State, meas: &Measurement) -> ClosurePoint {
    let (n, mass, born) = (&state.n, &state.mass, &state.born);
    let total: f64 = meas.number.iter().sum();
    let total_mass: f64 = (meas.number.iter().enumerate())
        .map(|(m, v)| m as f64 * v)
        .sum();
    let (mut dn, mut dm, mut se_n, mut se_m) = (0.0, 0.0, 0.0, 0.0);
    let bins = bin_of(meas.number.len().max(2) - 1) + 1;
    // per bin: integrated mass, measured mass, variance of the measured mass, mass
    // with fragments born
    let mut binned = vec![(0.0, 0.0, 0.0, 0.0); bins];
    for m in 1..meas.number.len() {
        let x = m as f64;
        dn += (n[m] - meas.number[m]).abs();
        dm += (mass[m] - x * meas.number[m]).abs();
        se_n += meas.se[m];
        se_m += x * meas.se[m];
        let b = &mut binned[bin_of(m)];
        b.0 += mass[m];
        b.1 += x * meas.number[m];
        b.2 += (x * meas.se[m]).powi(2);
        b.3 += born[m];
    }
    let db: f64 = binned.iter().map(|b| (b.0 - b.1).abs()).sum();
    let dborn: f64 = binned.iter().map(|b| (b.3 - b.1).abs()).sum();
    let se_b: f64 = binned.iter().map(|b| b.2.sqrt()).sum();
    let gauss = (2.0 / std::f64::consts::PI).sqrt();
    ClosurePoint {
        t,
        number: Measured::of(dn / total),
        mass: Measured::of(dm / total_mass),
        mass_binned: Measured::of(db / total_mass),
        born_binned: Measured::of(dborn / total_mass),
        count_ratio: Measured::of(n.iter().sum::<f64>() / total),
        number_noise: gauss * se_n / total,
        mass_noise: gauss * se_m / total_mass,
        mass_binned_noise: gauss * se_b / total_mass,
    }
}

/// The integration of `case` from `t0` with steps `dt`, compared with the measured
/// `N(m, t)` at every base time up to `HORIZON t0`; `None` without the tables, without
/// a measurement at `t0` or without rates there.
#[must_use]
pub fn closure(case: &CaseData, dt: f64, t0: f64) -> Option<Closure> {
    Prepared::new(case)?.closure(&case.name, dt, t0)
}

/// The integrated `N(m, t)` of `case` from `t0` at the observation time `t` (index
/// `m`): clusters as the equation counts them, and the particles with the fragments
/// born, `(m N)_int / m`. `None` where [`closure`] has no point at `t`.
#[must_use]
pub fn integrated(case: &CaseData, dt: f64, t0: f64, t: f64) -> Option<(Vec<f64>, Vec<f64>)> {
    let mut found = None;
    Prepared::new(case)?.integrate(dt, t0, |s, state, _| {
        if same(s, t) {
            let per_m = (state.born.iter().enumerate())
                .map(|(m, v)| if m == 0 { 0.0 } else { v / m as f64 })
                .collect();
            found = Some((state.n.clone(), per_m));
        }
    })?;
    found
}

/// A case's measurements and rates, dense in `m`, read once for all start times.
struct Prepared {
    meas: Vec<(f64, Measurement)>,
    rates: Vec<(f64, Rates)>,
}

impl Prepared {
    fn new(case: &CaseData) -> Option<Self> {
        let m_cap = largest_size(case)?;
        Some(Prepared {
            meas: measurements(case, m_cap),
            rates: rates(case, m_cap),
        })
    }

    /// The integrations from each of `starts` that has a measurement and rates.
    fn closures(&self, case: &str, dt: f64, starts: &[f64]) -> Vec<Closure> {
        (starts.iter())
            .filter_map(|&t0| self.closure(case, dt, t0))
            .collect()
    }

    fn closure(&self, case: &str, dt: f64, t0: f64) -> Option<Closure> {
        let mut points = Vec::new();
        self.integrate(dt, t0, |t, state, meas| {
            points.push(compare(t, state, meas));
        })?;
        Some(Closure {
            case: case.to_string(),
            t0,
            points,
        })
    }

    /// Integrates from `t0` and calls `each(t, state, measured)` at `t0` and every
    /// later base time up to `HORIZON t0` (until the rates run out).
    fn integrate(
        &self,
        dt: f64,
        t0: f64,
        mut each: impl FnMut(f64, &State, &Measurement),
    ) -> Option<()> {
        let meas = &self.meas;
        let start = meas.iter().position(|(t, _)| same(*t, t0))?;
        let mut state = State::new(&meas[start].1.number);
        each(t0, &state, &meas[start].1);
        for k in start..meas.len() - 1 {
            let (t_a, t_b) = (meas[k].0, meas[k + 1].0);
            if t_b > HORIZON * t0 * (1.0 + 1e-9) {
                break;
            }
            let Some((_, w)) = self.rates.iter().find(|(t, _)| same(*t, t_a)) else {
                break;
            };
            let mut left = t_b - t_a;
            while left > 1e-9 * t_b {
                let h = left.min(dt);
                state.step(w, h);
                left -= h;
            }
            each(t_b, &state, &meas[k + 1].1);
        }
        Some(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::tables::{SizeRow, SizeTable, TransitionRow, TransitionTable};
    use granular_core::restitution::Law;

    fn size_rows(rows: &[(f64, f64, f64)]) -> SizeTable {
        SizeTable {
            rows: rows
                .iter()
                .map(|&(t, m, mean)| SizeRow {
                    t,
                    m,
                    mean,
                    stderr: 0.0,
                    count: 100.0,
                    span: None,
                })
                .collect(),
        }
    }

    fn transition_rows(rows: &[(f64, f64, f64, f64)]) -> TransitionTable {
        TransitionTable {
            rows: rows
                .iter()
                .map(|&(t, m, m_to, mean)| TransitionRow {
                    t,
                    span: None,
                    m,
                    m_to,
                    mean,
                    stderr: 0.0,
                    count: 100.0,
                })
                .collect(),
        }
    }

    /// Clusters of size 1 turn into size 2 at rate `k` (a relabelling, no merger):
    /// `N1 = e^{-kt}` exactly under the ODE, `(1 - k dt)^{t/dt}` under steps of `dt`.
    fn relabelling(k: f64, dt: f64, stepped: bool) -> CaseData {
        let times = [1.0, 2.0, 4.0, 8.0];
        let mut n = Vec::new();
        let mut w = Vec::new();
        for &t in &times {
            let steps = (t - 1.0) / dt;
            let n1 = if stepped {
                (1.0 - k * dt).powf(steps)
            } else {
                (-k * (t - 1.0)).exp()
            };
            n.push((t, 1.0, n1));
            n.push((t, 2.0, 1.0 - n1));
            w.push((t, 1.0, 1.0, 1.0 / dt - k));
            w.push((t, 1.0, 2.0, k));
            w.push((t, 2.0, 2.0, 1.0 / dt));
        }
        let mut c = CaseData::empty("toy", Law::Sticky);
        c.cluster_number = Some(size_rows(&n));
        c.transitions = Some(transition_rows(&w));
        c
    }

    #[test]
    fn a_closed_equation_gives_zero_closure() {
        let c = relabelling(0.1, 1.0, true);
        let cl = closure(&c, 1.0, 1.0).expect("integrates");
        assert_eq!(cl.points.len(), 4);
        for p in &cl.points {
            assert!(p.number.value < 1e-12, "{p:?}");
            assert!((p.count_ratio.value - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn a_mismatched_rate_shows_in_the_closure() {
        // the measurement decays like e^{-kt}, the steps of dt = 1 like (1-k)^t
        let c = relabelling(0.3, 1.0, false);
        let cl = closure(&c, 1.0, 1.0).expect("integrates");
        let at8 = cl.at(8.0).expect("reaches t = 8");
        let n1 = (-0.3f64 * 7.0).exp();
        let n1_int = 0.7f64.powi(7);
        // Σ|ΔN| over both sizes = 2 |n1_int - n1|, over Σ N = 1
        assert!((at8.number.value - 2.0 * (n1_int - n1).abs()).abs() < 1e-12);
        assert!(at8.number.value > 0.01);
    }

    #[test]
    fn a_merger_counts_twice_as_clusters_and_once_as_particles() {
        // two monomers merge into one dimer between t = 1 and t = 2: the measured
        // N goes from (N1 = 1) to (N2 = 1/2); both monomers have the dimer as successor
        let mut c = CaseData::empty("toy", Law::Sticky);
        c.cluster_number = Some(size_rows(&[(1.0, 1.0, 1.0), (2.0, 2.0, 0.5)]));
        c.transitions = Some(transition_rows(&[
            (1.0, 1.0, 2.0, 1.0),
            (2.0, 2.0, 2.0, 1.0),
        ]));
        let cl = closure(&c, 1.0, 1.0).expect("integrates");
        let p = cl.at(2.0).expect("reaches t = 2");
        // the equation as written puts one dimer per monomer: N2 = 1 against 1/2
        assert!((p.count_ratio.value - 2.0).abs() < 1e-12);
        assert!((p.number.value - 1.0).abs() < 1e-12);
        // the particles land right
        assert!(p.mass.value < 1e-12);
    }

    #[test]
    fn a_binary_split_is_closed_only_with_its_fragment_born() {
        // every 4-cluster splits into 3 + 1 between t = 1 and t = 2: the successor is
        // the 3, the monomer is nobody's successor
        let mut c = CaseData::empty("toy", Law::Sticky);
        c.cluster_number = Some(size_rows(&[
            (1.0, 4.0, 1.0),
            (2.0, 1.0, 1.0),
            (2.0, 3.0, 1.0),
        ]));
        c.transitions = Some(transition_rows(&[
            (1.0, 4.0, 3.0, 1.0),
            (2.0, 1.0, 1.0, 1.0),
            (2.0, 3.0, 3.0, 1.0),
        ]));
        let cl = closure(&c, 1.0, 1.0).expect("integrates");
        let p = cl.at(2.0).expect("reaches t = 2");
        // carried with the successor, all four particles sit at m = 3: one in four
        // misplaced, counted where it is missing and where it is extra
        assert!((p.mass.value - 0.5).abs() < 1e-12, "{p:?}");
        assert!(p.born_binned.value < 1e-12, "{p:?}");
        let (n, born) = integrated(&c, 1.0, 1.0, 2.0).expect("at t = 2");
        assert_eq!(n[3], 1.0);
        assert_eq!(n[1], 0.0);
        assert!((born[1] - 1.0).abs() < 1e-12 && (born[3] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn rows_that_cover_part_of_their_gap_are_found() {
        let mut c = relabelling(0.1, 1.0, true);
        // rows at t = 1, 2 span their gaps, the row at 4 spans 4..6 of 4..8
        let spans = [(1.0, 2.0), (2.0, 4.0), (4.0, 6.0), (8.0, 9.0)];
        if let Some(w) = c.transitions.as_mut() {
            for r in &mut w.rows {
                r.span = spans.iter().copied().find(|s| same(s.0, r.t));
            }
        }
        assert_eq!(partial_rates_from(&c), Some(4.0));
        let full = relabelling(0.1, 1.0, true);
        assert_eq!(partial_rates_from(&full), None);
    }

    #[test]
    fn start_times_are_powers_of_four_up_to_a_quarter_of_the_last_time() {
        let rows: Vec<(f64, f64, f64)> = (0..12).map(|k| (2f64.powi(k - 2), 1.0, 1.0)).collect();
        let mut c = CaseData::empty("toy", Law::Sticky);
        c.cluster_number = Some(size_rows(&rows));
        // times 0.25 .. 512: starts 1, 4, 16, 64 (256 > 512 / 4)
        assert_eq!(start_times(&c), vec![1.0, 4.0, 16.0, 64.0]);
    }

    #[test]
    fn errors_come_from_the_replicas() {
        let full = StudyData {
            cases: vec![relabelling(0.3, 1.0, false)],
            dt: Some(1.0),
            schedule_dt: None,
        };
        let me = master_equation(&full).expect("one case");
        assert_eq!(me.closures.len(), 1);
        let reps: Vec<StudyData> = [0.28, 0.3, 0.32]
            .iter()
            .map(|&k| StudyData {
                cases: vec![relabelling(k, 1.0, false)],
                dt: Some(1.0),
                schedule_dt: None,
            })
            .collect();
        let replayed: Vec<_> = reps.iter().map(|r| me.replay(r)).collect();
        let me = me.with_errors(&replayed);
        assert_eq!(me.replicas, 3);
        let p = me.closures[0].at(8.0).expect("t = 8");
        assert!(p.number.se.is_some_and(|s| s > 0.0));
        // the start time itself is the measurement: no spread
        let p0 = me.closures[0].at(1.0).expect("t = 1");
        assert_eq!(p0.number.se, Some(0.0));
    }
}
