//! The sticky gas as the control of the Porod analysis (docs/correlations.md §4): its
//! velocity field (a sawtooth of shocks at the aggregates) has a linear cusp and a
//! `k^-2` tail, and its occupation field is a gas of points (correlation length below
//! one box, all white noise). Small: N = 4000, 12 realizations, t = 200, unit boxes.

use granular_analysis::data::correlations::{BinnedRow, Field};
use granular_analysis::fit::porod::{cusp_free, first_zero, floor_tail, length};
use granular_core::engine::{Engine, sticky::StickyEngine};
use granular_core::init::InitialState;
use granular_observe::correlations::{CorrelationSpec, Correlator};

const N: usize = 4000;
const REALIZATIONS: u64 = 12;
const T: f64 = 200.0;

/// Per lag bin (or mode bin): mean and standard error over realizations.
fn rows(samples: &[Vec<f64>], x: &[f64]) -> Vec<BinnedRow> {
    let r = samples.len() as f64;
    (0..x.len())
        .map(|k| {
            let v: Vec<f64> = samples.iter().map(|s| s[k]).collect();
            let m = v.iter().sum::<f64>() / r;
            let var = v.iter().map(|a| (a - m).powi(2)).sum::<f64>() / (r - 1.0);
            BinnedRow {
                t: T,
                lo: x[k],
                hi: x[k],
                x: x[k],
                mean: m,
                stderr: (var / r).sqrt(),
                count: r,
            }
        })
        .collect()
}

#[test]
fn sticky_velocity_field_obeys_porod_and_its_occupation_is_points() {
    let init = InitialState {
        n: N,
        density: 1.0,
        zero_momentum: true,
    };
    let spec = CorrelationSpec {
        boxes: N,
        lags: 64,
        bins_per_octave: 8,
    };
    let (lags, modes) = (spec.lag_bins(), spec.mode_bins());
    let mut corr = Correlator::new(&spec);
    let (mut cv, mut sv, mut co) = (Vec::new(), Vec::new(), Vec::new());
    for r in 0..REALIZATIONS {
        let ring = init.sample(7, r).expect("valid initial state");
        let mut engine = StickyEngine::new(ring);
        engine.advance(T).expect("the sticky engine cannot fail");
        let t = corr.measure(&engine.snapshot());
        let nl = |(lo, hi): (usize, usize)| (hi - lo + 1) as f64;
        cv.push(
            lags.iter()
                .zip(&t.velocity_acf)
                .map(|(&b, s)| s.value() / nl(b))
                .collect::<Vec<f64>>(),
        );
        sv.push(
            modes
                .iter()
                .zip(&t.velocity_s)
                .map(|(&b, s)| s.value() / nl(b))
                .collect::<Vec<f64>>(),
        );
        let bf = N as f64;
        let k2 = t.occupied_sq as f64;
        co.push(
            lags.iter()
                .zip(&t.occupation_acf)
                .map(|(&b, &a)| (a as f64 * bf - k2 * nl(b)) / (bf * bf * nl(b)))
                .collect::<Vec<f64>>(),
        );
    }
    let lag_x: Vec<f64> = lags
        .iter()
        .map(|&(lo, hi)| 0.5 * (lo + hi) as f64)
        .collect();
    let k_x: Vec<f64> = modes
        .iter()
        .map(|&(lo, hi)| std::f64::consts::TAU * 0.5 * (lo + hi) as f64 / N as f64)
        .collect();
    let c = rows(&cv, &lag_x);
    let (l, _) = length(Field::Velocity, &c).expect("C_v falls to half");
    assert!(l > 5.0 && l < 100.0, "L_v = {l}");
    let cusp = cusp_free(&c, 1.0, l).expect("a cusp fit");
    assert!(
        (cusp.theta - 1.0).abs() < 3.0 * cusp.theta_se.max(0.02),
        "cusp exponent {} ± {}",
        cusp.theta,
        cusp.theta_se
    );
    let s = rows(&sv, &k_x);
    let tail = floor_tail(&s, 1.0 / l, std::f64::consts::PI).expect("a tail fit");
    assert!(
        (tail.theta - 2.0).abs() < 3.0 * tail.theta_se.max(0.03),
        "tail exponent {} ± {}",
        tail.theta,
        tail.theta_se
    );
    // the occupation field of point aggregates: its correlation length is below one box
    let o = rows(&co, &lag_x);
    let (lo, _) = first_zero(&o).expect("C_phi crosses zero");
    assert!(lo < 1.0, "L_phi = {lo} boxes");
}
