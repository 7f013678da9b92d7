//! Validation of the soft-contact engine.
//!
//! - **Two-body restitution**: `r(v)` measured with the engine against the numerically
//!   integrated curve of the contact model, over several decades of `v`, for
//!   `chi = 1/5, 1, 2`; and the small-speed law `1 - r = (v/delta)^chi` that defines
//!   `delta` (first-order theory, see `granular_core::engine::soft::contact`).
//! - **Integrator**: energy conservation with the damping off, and second-order
//!   convergence of a damped contact as the step shrinks.
//! - **Gas**: in a dilute, early regime (`t <= 16`) the soft gas and an event-driven gas
//!   with the soft contact's measured two-body `r(v)` (the tabulated law) agree in
//!   energy and cluster count (a `chi = 2` contact, which the event-driven engines can
//!   run). The two studies start from the same initial states; the uncertainty of each
//!   ratio is a paired jackknife over blocks of realizations.

use crate::ValidateError;
use crate::checks::Check;
use crate::studies::Tier;
use granular_analysis::data::Dataset;
use granular_analysis::data::{CaseData, StudyData};
use granular_core::engine::Engine;
use granular_core::engine::soft::contact::Contact;
use granular_core::engine::soft::two_body::{measure, reference, reference_at};
use granular_core::engine::soft::{SoftEngine, SoftLaw, SoftSettings};
use granular_core::init::InitialState;
use granular_core::ring::Ring;
use granular_observe::jackknife::standard_error;
use std::path::Path;

/// The soft-versus-tabulated study of a tier (`law` is `soft` or `tabulated`).
#[must_use]
pub fn gas_toml(tier: Tier, law: &str) -> String {
    let (n, r, times) = match tier {
        Tier::Fast => (1_000, 8, "[0, 2, 4, 8]"),
        Tier::Full => (4_000, 32, "[0, 2, 4, 8, 16]"),
    };
    format!(
        r#"version = 1
name = "{law}"
description = "Soft contacts (chi = 2, delta = 0.5) against the event-driven gas with their measured r(v)"
[system]
n = {n}
[dynamics]
law = "{law}"
chi = 2.0
delta = 0.5
[ensemble]
realizations = {r}
seed = 6161
blocks = 8
[observe]
times = {{ kind = "list", times = {times} }}
dt = 0
"#
    )
}

/// A ratio of one quantity of the first case between two runs with the same blocks,
/// with its paired delete-one-block jackknife error (replica `k` of both runs leaves
/// out the same block: the same seeds).
fn paired_ratio(a: &Dataset, b: &Dataset, f: &dyn Fn(&CaseData) -> Option<f64>) -> (f64, f64) {
    let ratio = |x: &StudyData, y: &StudyData| -> Option<f64> {
        Some(f(x.cases.first()?)? / f(y.cases.first()?)?)
    };
    let full = ratio(&a.data, &b.data).unwrap_or(f64::NAN);
    let count = a.replica_count();
    if count != b.replica_count() {
        return (full, f64::NAN);
    }
    let mut reps = Vec::with_capacity(count);
    for k in 0..count {
        let (Ok(x), Ok(y)) = (a.nominal_replica(k), b.nominal_replica(k)) else {
            return (full, f64::NAN);
        };
        match ratio(&x, &y) {
            Some(v) => reps.push(v),
            None => return (full, f64::NAN),
        }
    }
    (full, standard_error(&reps).unwrap_or(f64::NAN))
}

fn open(dir: &Path) -> Result<Dataset, ValidateError> {
    Dataset::open(dir).map_err(|e| ValidateError::Table(format!("{}: {e}", dir.display())))
}

/// The tabulated run (in `dir`) against the soft run (`all/soft`).
pub fn soft_vs_tabulated(dir: &Path, all: &Path, tier: Tier) -> Result<Vec<Check>, ValidateError> {
    let tab = open(dir)?;
    let soft = open(&all.join("soft"))?;
    let (tol, times): (f64, &[f64]) = match tier {
        Tier::Fast => (0.05, &[2.0, 8.0]),
        Tier::Full => (0.02, &[2.0, 4.0, 8.0, 16.0]),
    };
    let g = "soft gas vs event-driven, same r(v)";
    let reference =
        "soft engine vs fast engine with the tabulated two-body curve (chi = 2, delta = 0.5)";
    let mut out = Vec::new();
    for &t in times {
        let e = paired_ratio(&soft, &tab, &|c| c.energy.as_ref()?.at(t).map(|s| s.mean));
        out.push(Check::new(
            g,
            format!("E(t), soft / tabulated, t = {t}"),
            e,
            1.0,
            tol,
            reference,
        ));
        let c = paired_ratio(&soft, &tab, &|c| {
            c.cluster_count.as_ref()?.at(t).map(|s| s.mean)
        });
        out.push(Check::new(
            g,
            format!("clusters per box, soft / tabulated, t = {t}"),
            c,
            1.0,
            tol,
            reference,
        ));
    }
    Ok(out)
}

fn bad(e: impl std::fmt::Display) -> ValidateError {
    ValidateError::Soft(e.to_string())
}

/// The checks that need no study: two-body curve, conservation, convergence.
pub fn direct(tier: Tier) -> Result<Vec<Check>, ValidateError> {
    let delta = 0.02;
    let mut out = two_body(tier, delta)?;
    out.push(energy_conservation(tier, delta)?);
    out.push(second_order(tier, delta)?);
    Ok(out)
}

/// The two-body `r(v)` of the engine against the integrated equation of motion, and
/// its first-order tail, at `chi = 0.2, 1, 2`.
fn two_body(tier: Tier, delta: f64) -> Result<Vec<Check>, ValidateError> {
    let mut out = Vec::new();
    let g = "soft contacts, two-body";
    let per_decade = match tier {
        Tier::Fast => 1,
        Tier::Full => 2,
    };
    for (chi, lowest) in [(0.2, -9), (1.0, -2), (2.0, -1)] {
        let law = SoftLaw::from_chi_delta(chi, delta, &SoftSettings::default()).map_err(bad)?;
        // (1 - r) engine / integrated, worst over speeds where 1 - r >= 0.02: below, the
        // scatter of a single contact (rms 5e-5 in r) exceeds 0.25% of 1 - r. The 1%
        // tolerance covers the integrator's systematic error at 40 steps per contact
        // (0.2% to 0.6% of 1 - r)
        let (mut worst, mut count, mut first) = (1.0_f64, 0, f64::NAN);
        for k in (lowest * per_decade)..=(3 * per_decade) {
            let v = delta * 10f64.powf(f64::from(k) / f64::from(per_decade));
            let q_ref = 1.0 - reference_at(&law.contact, v);
            if q_ref < 0.02 {
                continue;
            }
            let q = 1.0 - measure(&law, v).map_err(bad)?;
            count += 1;
            if first.is_nan() {
                first = v / delta;
            }
            if (q / q_ref - 1.0).abs() > (worst - 1.0).abs() {
                worst = q / q_ref;
            }
        }
        out.push(Check::new(
            g,
            format!(
                "chi = {chi}: (1 - r) engine / integrated, worst of {count} speeds \
                 v/delta = {:.1e} .. 1e3 (where 1 - r >= 0.02)",
                first
            ),
            (worst, f64::NAN),
            1.0,
            0.01,
            "RK4 integration of the contact's equation of motion (soft::two_body)",
        ));
        let beta = 1e-5;
        let q = 1.0 - reference(&law.contact, beta);
        out.push(Check::new(
            g,
            format!("chi = {chi}: (1 - r) / (v/delta)^chi at (v/delta)^chi = 1e-5 (integrated)"),
            (q / beta, f64::NAN),
            1.0,
            1e-4,
            "first-order theory: delta = C^(-1/chi) (soft::contact)",
        ));
    }
    Ok(out)
}

/// The energy of an undamped soft gas stays constant.
fn energy_conservation(tier: Tier, delta: f64) -> Result<Check, ValidateError> {
    let g = "soft contacts, integrator";
    // energy with the damping off
    let (n, t_max) = match tier {
        Tier::Fast => (300, 10),
        Tier::Full => (1000, 20),
    };
    let s = SoftSettings::default();
    let c = Contact::from_chi_delta(1.0, delta, s.a, s.contact_time).map_err(bad)?;
    let elastic = SoftLaw::with_contact(Contact { gamma: 0.0, ..c }, &s).map_err(bad)?;
    let ring = InitialState {
        n,
        density: 1.0,
        zero_momentum: true,
    }
    .sample(77, 0)
    .map_err(bad)?;
    let mut e = SoftEngine::new(ring, elastic).map_err(bad)?;
    let e0 = e.total_energy();
    let mut worst = 1.0_f64;
    for t in 1..=t_max {
        e.advance(f64::from(t)).map_err(bad)?;
        let ratio = e.total_energy() / e0;
        if (ratio - 1.0).abs() > (worst - 1.0).abs() {
            worst = ratio;
        }
    }
    Ok(Check::new(
        g,
        format!(
            "(E_kin + E_pot) / initial, worst of t = 1..{t_max}, N = {n}, gamma = 0 ({} collisions)",
            e.counters().collisions
        ),
        (worst, f64::NAN),
        1.0,
        2e-4,
        "velocity Verlet: no drift (phase errors of rms 5e-5 per contact, zero mean)",
    ))
}

/// The integrator is of second order: the systematic error of a damped contact at 40
/// and 80 steps per contact.
fn second_order(tier: Tier, delta: f64) -> Result<Check, ValidateError> {
    let g = "soft contacts, integrator";
    let s = SoftSettings::default();
    let c = Contact::from_chi_delta(1.0, delta, s.a, s.contact_time).map_err(bad)?;
    let v = delta;
    let r_ref = reference_at(&c, v);
    let phases = match tier {
        Tier::Fast => 8,
        Tier::Full => 32,
    };
    let mean_error = |steps: f64| -> Result<f64, ValidateError> {
        let s = SoftSettings {
            steps_per_contact: steps,
            ..SoftSettings::default()
        };
        let law = SoftLaw::from_chi_delta(1.0, delta, &s).map_err(bad)?;
        let mut sum = 0.0;
        for q in 0..phases {
            let x = law.contact.max_overlap(v) * (1.0 + 0.37 * f64::from(q) / f64::from(phases));
            let ring = Ring::new(1e6, &[0.0, x], &[0.5 * v, -0.5 * v]).map_err(bad)?;
            let mut e = SoftEngine::new(ring, law).map_err(bad)?;
            e.advance(4.0 * law.contact.contact_time(v)).map_err(bad)?;
            let u = e.velocities();
            sum += (u[1] - u[0]) / v - r_ref;
        }
        Ok(sum / f64::from(phases))
    };
    let (e40, e80) = (mean_error(40.0)?, mean_error(80.0)?);
    Ok(Check::new(
        g,
        format!(
            "error of r at v = delta (chi = 1), 40 over 80 steps per contact ({e40:.2e} / {e80:.2e})"
        ),
        (e40 / e80, f64::NAN),
        4.0,
        0.25,
        "second-order integrator: 2^2",
    ))
}
