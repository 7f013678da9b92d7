//! When transitions are counted: the intervals of each set of transition rates, and
//! the coarse-graining choices measured side by side (SPEC §3, §8).
//!
//! A *rate set* counts where the clusters of one frame went by a later frame `dt` on,
//! with one [`SuccessorRule`] and one [`Separator`]. Its rows are the base times of
//! the schedule. The row of base time `t_i` starts an interval at each of
//! `t' = t_i, t_i + dt_0, t_i + 2 dt_0, ...` (`dt_0` the nominal interval) while
//! `t' + dt_0` does not pass the next base time, at most [`Sampling::Intervals`]'s
//! `max` of them and at least one (so a row whose base times are closer than `dt_0`,
//! and the last row, have the one start `t_i`). Every set counts `[t', t' + dt]` from
//! the same starts, so the variants differ from the nominal rates only in the one
//! choice they change, on the same frames; [`Sampling::Points`] keeps only the first
//! start: the rates at the observation times alone. The nominal intervals tile their
//! row, so each costs one cluster scan; a variant with a multiple of `dt_0` adds the
//! frames past the row's last start, and one whose ends fall between the nominal
//! frames (`dt = 0.5` beside 1) starts only at every [`OFF_GRID_STRIDE`]-th start, its
//! ends costing a snapshot each.
//!
//! The nominal rates (one empty box, `dt_0`, most particles, every interval) are set
//! 0; each [`Variant`] changes one choice and is one more set. The engine stops at every
//! observation time and at every start and end of an interval ([`RatePlan::stops`]).
//!
//! ```
//! use granular_observe::rates::{RatePlan, RateSpec, Variant};
//! use granular_observe::schedule::{Schedule, Times};
//! let s = Schedule::new(&Times::List { times: vec![1.0, 4.0, 5.0] }, 1.0).unwrap();
//! let plan = RatePlan::new(&s, RateSpec::nominal(1.0, None), &[Variant::PointRates]).unwrap();
//! // the row of t = 1 averages [1, 2], [2, 3], [3, 4]; t = 4 only [4, 5]
//! assert_eq!(plan.set(0).span(0), Some((1.0, 4.0, 3)));
//! assert_eq!(plan.set(1).span(0), Some((1.0, 2.0, 1)));
//! let times: Vec<f64> = plan.stops().iter().map(|s| s.time).collect();
//! assert_eq!(times, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
//! ```

use crate::clusters::{Separator, SuccessorRule};
use crate::schedule::Schedule;

/// Which intervals of a row a rate set counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sampling {
    /// Every interval between a base time and the next, at most `max` of them
    /// (`None`: all).
    Intervals {
        /// The most intervals per row.
        max: Option<u32>,
    },
    /// Only the first interval `[t_i, t_i + dt]` of each row.
    Points,
}

/// One set of transition rates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateSpec {
    /// The transition interval (`> 0`).
    pub dt: f64,
    /// How the successor is chosen.
    pub rule: SuccessorRule,
    /// How clusters are separated.
    pub separator: Separator,
    /// Which intervals are counted.
    pub sampling: Sampling,
}

impl RateSpec {
    /// The nominal rates: interval `dt`, one empty box, most particles, every interval
    /// (at most `max` per row).
    #[must_use]
    pub fn nominal(dt: f64, max: Option<u32>) -> Self {
        RateSpec {
            dt,
            rule: SuccessorRule::MostParticles,
            separator: Separator::ONE,
            sampling: Sampling::Intervals { max },
        }
    }
}

/// A coarse-graining choice measured beside the nominal one: each changes one thing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Variant {
    /// Clusters separated by this many empty boxes: its own cluster tables too.
    Separator(Separator),
    /// Another transition interval.
    Dt(f64),
    /// Another successor rule.
    Successor(SuccessorRule),
    /// The rates at the observation times only.
    PointRates,
}

impl Variant {
    /// The variant's name: its tables' directory under `tables/<case>/variants/`.
    #[must_use]
    pub fn name(&self) -> String {
        match self {
            Variant::Separator(s) => format!("separator_{}", s.empty_boxes()),
            Variant::Dt(dt) => format!("dt_{dt}"),
            Variant::Successor(SuccessorRule::CentreOfMass) => "successor_centre_of_mass".into(),
            Variant::Successor(SuccessorRule::MostParticles) => "successor_most_particles".into(),
            Variant::PointRates => "point_rates".into(),
        }
    }

    /// The nominal rate set with this variant's change.
    #[must_use]
    pub fn apply(&self, nominal: RateSpec) -> RateSpec {
        let mut r = nominal;
        match *self {
            Variant::Separator(s) => r.separator = s,
            Variant::Dt(dt) => r.dt = dt,
            Variant::Successor(rule) => r.rule = rule,
            Variant::PointRates => r.sampling = Sampling::Points,
        }
        r
    }

    /// The separator whose clusters this variant tabulates besides its rates.
    #[must_use]
    pub fn clusters(&self) -> Option<Separator> {
        match *self {
            Variant::Separator(s) => Some(s),
            _ => None,
        }
    }
}

/// A rate plan that cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RateError {
    /// A transition interval that is not positive and finite.
    #[error("transition interval {0} is out of range: dt > 0, finite")]
    BadDt(f64),
    /// Too many frames for one realization.
    #[error(
        "the transition intervals need {0} stops per realization; at most 10000000 are allowed"
    )]
    TooMany(usize),
}

/// Where the engine stops: an observation time (its index in the schedule), or only a
/// frame for the rates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stop {
    /// The time.
    pub time: f64,
    /// The schedule index, if this is an observation time.
    pub observation: Option<usize>,
}

/// One interval of a rate set: the row it counts in and its two stops.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Interval {
    /// The schedule index of the row's base time.
    pub row: usize,
    /// Index in [`RatePlan::stops`] of its start.
    pub start: usize,
    /// Index of its end.
    pub end: usize,
}

/// The intervals of one rate set.
#[derive(Debug, Clone, PartialEq)]
pub struct RateSet {
    spec: RateSpec,
    intervals: Vec<Interval>,
    spans: Vec<Option<(f64, f64, u32)>>,
}

impl RateSet {
    /// What the set counts.
    #[must_use]
    pub fn spec(&self) -> RateSpec {
        self.spec
    }

    /// Its intervals, by end stop.
    #[must_use]
    pub fn intervals(&self) -> &[Interval] {
        &self.intervals
    }

    /// The number of schedule times (rows or not).
    #[must_use]
    pub fn rows(&self) -> usize {
        self.spans.len()
    }

    /// The span the row of schedule index `row` averages: `(t_from, t_to, intervals)`,
    /// the intervals covering `[t_from, t_to]`; `None` for a time that is not a base
    /// time with transitions.
    #[must_use]
    pub fn span(&self, row: usize) -> Option<(f64, f64, u32)> {
        self.spans.get(row).copied().flatten()
    }
}

/// The stops of a realization and the intervals of every rate set (see the module
/// docs).
#[derive(Debug, Clone, PartialEq)]
pub struct RatePlan {
    stops: Vec<Stop>,
    sets: Vec<RateSet>,
    variants: Vec<Variant>,
    separators: Vec<Separator>,
}

impl RatePlan {
    /// The plan of `schedule` with the `nominal` rates and the `variants` (in order:
    /// set `k + 1` is variant `k`). A schedule with `dt = 0` has no transitions: the
    /// stops are its observation times and the sets have no intervals.
    pub fn new(
        schedule: &Schedule,
        nominal: RateSpec,
        variants: &[Variant],
    ) -> Result<Self, RateError> {
        let on = schedule.dt() > 0.0;
        let specs: Vec<RateSpec> = std::iter::once(nominal)
            .chain(variants.iter().map(|v| v.apply(nominal)))
            .collect();
        for s in &specs {
            if on && !(s.dt.is_finite() && s.dt > 0.0) {
                return Err(RateError::BadDt(s.dt));
            }
        }
        let times = schedule.times();
        let raw = if on {
            intervals_of(schedule, &specs)?
        } else {
            vec![Vec::new(); specs.len()]
        };
        // the stops: every observation time and every interval's ends, once each
        let mut all: Vec<f64> = times.to_vec();
        all.extend(raw.iter().flatten().flat_map(|&(_, a, b)| [a, b]));
        all.sort_by(f64::total_cmp);
        all.dedup();
        let stops: Vec<Stop> = all
            .iter()
            .map(|&time| Stop {
                time,
                observation: times.binary_search_by(|x| x.total_cmp(&time)).ok(),
            })
            .collect();
        let sets = (specs.iter().zip(raw))
            .map(|(&spec, v)| RateSet::of(spec, &v, &all, schedule.len()))
            .collect();
        let mut separators: Vec<Separator> = specs.iter().map(|s| s.separator).collect();
        separators.extend(variants.iter().filter_map(Variant::clusters));
        separators.sort();
        separators.dedup();
        Ok(RatePlan {
            stops,
            sets,
            variants: variants.to_vec(),
            separators,
        })
    }

    /// Every time the engine stops, in order.
    #[must_use]
    pub fn stops(&self) -> &[Stop] {
        &self.stops
    }

    /// The rate sets: the nominal one first, then one per variant.
    #[must_use]
    pub fn sets(&self) -> &[RateSet] {
        &self.sets
    }

    /// Rate set `k`.
    #[must_use]
    pub fn set(&self, k: usize) -> &RateSet {
        &self.sets[k]
    }

    /// The variants, in the order of sets `1..`.
    #[must_use]
    pub fn variants(&self) -> &[Variant] {
        &self.variants
    }

    /// Every separator a frame is needed for, in increasing order (the nominal one,
    /// [`Separator::ONE`], first unless no set uses it).
    #[must_use]
    pub fn separators(&self) -> &[Separator] {
        &self.separators
    }
}

/// An interval as times: its row (schedule index), start and end.
type Timed = (usize, f64, f64);

/// Every set's intervals `(row, start, end)` as times, the nominal set (`specs[0]`)
/// first: each row's starts on the nominal grid, each set's end from the row's time and
/// a whole offset, so that the nominal intervals' ends are the next starts, number for
/// number.
fn intervals_of(schedule: &Schedule, specs: &[RateSpec]) -> Result<Vec<Vec<Timed>>, RateError> {
    let nominal = specs[0];
    let times = schedule.times();
    let base: Vec<usize> = (0..schedule.len())
        .filter(|&i| schedule.is_base(i))
        .collect();
    let mut raw: Vec<Vec<Timed>> = vec![Vec::new(); specs.len()];
    let mut total = times.len();
    for (k, &i) in base.iter().enumerate() {
        let next = base.get(k + 1).map(|&j| times[j]);
        let starts = row_starts(times[i], next, &nominal);
        for (s, v) in specs.iter().zip(raw.iter_mut()) {
            let take = if s.sampling == Sampling::Points {
                1
            } else {
                starts.len()
            };
            for (j, &a) in starts[..take]
                .iter()
                .enumerate()
                .step_by(stride(s, &nominal))
            {
                let offset = match whole_multiple(s.dt, nominal.dt) {
                    // on the nominal grid: the same arithmetic as the nominal ends
                    Some(k) => (j as f64 + k) * nominal.dt,
                    None => j as f64 * nominal.dt + s.dt,
                };
                v.push((i, a, times[i] + offset));
                total += 2;
            }
        }
        if total > 10_000_000 {
            return Err(RateError::TooMany(total));
        }
    }
    Ok(raw)
}

/// `dt / dt0` when it is a whole number (to rounding), so that an interval of `dt` from
/// a nominal start ends on a nominal end, number for number.
fn whole_multiple(dt: f64, dt0: f64) -> Option<f64> {
    let k = (dt / dt0).round();
    (k >= 1.0 && (k * dt0 - dt).abs() <= 1e-12 * dt).then_some(k)
}

impl RateSet {
    /// The set of `spec` from its intervals `v` (as times) on the sorted stop times
    /// `all`, for a schedule of `rows` times.
    fn of(spec: RateSpec, v: &[(usize, f64, f64)], all: &[f64], rows: usize) -> RateSet {
        let index = |t: f64| all.partition_point(|&x| x < t);
        let mut spans = vec![None; rows];
        for &(row, a, b) in v {
            let e: &mut Option<(f64, f64, u32)> = &mut spans[row];
            *e = Some(e.map_or((a, b, 1), |(lo, hi, c)| (lo.min(a), hi.max(b), c + 1)));
        }
        let mut intervals: Vec<Interval> = v
            .iter()
            .map(|&(row, a, b)| Interval {
                row,
                start: index(a),
                end: index(b),
            })
            .collect();
        intervals.sort_by_key(|x| (x.end, x.start));
        RateSet {
            spec,
            intervals,
            spans,
        }
    }
}

/// Every how many nominal starts a set starts an interval: each one, but for an
/// interval that is not a whole multiple of the nominal one, whose ends need frames of
/// their own: every [`OFF_GRID_STRIDE`]-th.
fn stride(s: &RateSpec, nominal: &RateSpec) -> usize {
    let ratio = s.dt / nominal.dt;
    if ratio >= 1.0 && ratio.fract() == 0.0 {
        1
    } else {
        OFF_GRID_STRIDE
    }
}

/// The stride of a set whose interval ends fall between the nominal frames (e.g.
/// `dt = 0.5` beside the nominal 1): each of its intervals costs a snapshot of its own.
pub const OFF_GRID_STRIDE: usize = 4;

/// The starts of the row of base time `t` (the next base time `next`, none for the
/// last) on the grid of the nominal rates `s`: `t + k dt` for `k = 0, 1, ...` while
/// `t + (k + 1) dt` does not pass `next`, at most the nominal cap, at least one.
fn row_starts(t: f64, next: Option<f64>, s: &RateSpec) -> Vec<f64> {
    let fit = next.map_or(1.0, |n| ((n - t) / s.dt).floor());
    let mut k = if fit.is_finite() && fit >= 1.0 {
        fit.min(1e9) as u64
    } else {
        1
    };
    match s.sampling {
        Sampling::Points => k = 1,
        Sampling::Intervals { max: Some(m) } => k = k.min(u64::from(m.max(1))),
        Sampling::Intervals { max: None } => {}
    }
    (0..k).map(|j| t + j as f64 * s.dt).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::schedule::Times;

    fn plan(times: &[f64], dt: f64, max: Option<u32>, variants: &[Variant]) -> RatePlan {
        let s = Schedule::new(
            &Times::List {
                times: times.to_vec(),
            },
            dt,
        )
        .unwrap();
        RatePlan::new(&s, RateSpec::nominal(dt, max), variants).unwrap()
    }

    #[test]
    fn rows_tile_the_gap_to_the_next_base_time() {
        // base times 1, 8; partners 2, 9 (dt = 1)
        let p = plan(&[1.0, 8.0], 1.0, None, &[]);
        let times: Vec<f64> = p.stops().iter().map(|s| s.time).collect();
        assert_eq!(times, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
        let obs: Vec<Option<usize>> = p.stops().iter().map(|s| s.observation).collect();
        assert_eq!(obs[0], Some(0));
        assert_eq!(obs[1], Some(1)); // t = 2 is the partner of t = 1
        assert_eq!(obs[2], None);
        let set = p.set(0);
        assert_eq!(set.span(0), Some((1.0, 8.0, 7)));
        assert_eq!(set.span(2), Some((8.0, 9.0, 1)));
        assert_eq!(set.span(1), None);
        // each interval's end is the next one's start
        let iv = set.intervals();
        assert!(
            iv.windows(2)
                .all(|w| w[0].end == w[1].start || w[0].row != w[1].row)
        );
    }

    #[test]
    fn a_whole_multiple_of_a_decimal_dt_ends_on_the_nominal_stops() {
        // dt = 0.1 and its multiple 0.3: 0.1 + 0.2 is not 0.3 in floating point, so the
        // variant's ends are computed as the nominal ends are, and add no stop
        let times = [0.5, 1.7, 3.1];
        let nominal = plan(&times, 0.1, None, &[]);
        let with = plan(&times, 0.1, None, &[Variant::Dt(0.3)]);
        let t = |p: &RatePlan| p.stops().iter().map(|s| s.time).collect::<Vec<f64>>();
        let (a, b) = (t(&nominal), t(&with));
        // only the last row's longer interval (3.1 .. 3.4) ends past the nominal stops
        let last = a[a.len() - 1];
        let extra: Vec<f64> = (b.iter().copied())
            .filter(|x| !a.contains(x) && *x <= last)
            .collect();
        assert_eq!(extra, Vec::<f64>::new(), "nominal stops {a:?}");
        assert_eq!(b.len(), a.len() + 1);
        assert_eq!(whole_multiple(0.3, 0.1), Some(3.0));
        assert_eq!(whole_multiple(0.5, 1.0), None);
        assert_eq!(whole_multiple(4.0, 1.0), Some(4.0));
    }

    #[test]
    fn caps_points_and_other_intervals() {
        let p = plan(
            &[0.0625, 0.125, 16.0],
            1.0,
            Some(4),
            &[Variant::Dt(0.5), Variant::Dt(4.0), Variant::PointRates],
        );
        // base times closer than dt: one interval, overlapping the next row
        assert_eq!(p.set(0).span(0), Some((0.0625, 1.0625, 1)));
        // the gap 0.125 .. 16 holds 15 intervals of 1, capped at 4; every set starts
        // at the same four times 0.125, 1.125, 2.125, 3.125
        let i = p.stops().iter().position(|s| s.time == 0.125).unwrap();
        let row = p.stops()[i].observation.unwrap();
        assert_eq!(p.set(0).span(row), Some((0.125, 4.125, 4)));
        // dt = 0.5 ends off the nominal grid: every fourth start
        assert_eq!(p.set(1).span(row), Some((0.125, 0.625, 1)));
        assert_eq!(p.set(2).span(row), Some((0.125, 7.125, 4)));
        assert_eq!(p.set(3).span(row), Some((0.125, 1.125, 1)));
        let starts = |k: usize| -> Vec<usize> {
            let mut v: Vec<usize> = (p.set(k).intervals().iter())
                .filter(|iv| iv.row == row)
                .map(|iv| iv.start)
                .collect();
            v.sort_unstable();
            v
        };
        assert_eq!(starts(0)[..1], starts(1)[..]);
        assert_eq!(starts(0), starts(2));
        // shared frames: one stop per time
        for t in [1.125, 2.125, 4.125] {
            assert_eq!(p.stops().iter().filter(|s| s.time == t).count(), 1);
        }
        assert_eq!(p.separators(), &[Separator::ONE]);
    }

    #[test]
    fn no_transitions_and_bad_intervals() {
        let p = plan(&[1.0, 2.0], 0.0, None, &[Variant::Dt(2.0)]);
        assert_eq!(p.stops().len(), 2);
        assert!(p.sets().iter().all(|s| s.intervals().is_empty()));
        let s = Schedule::new(&Times::List { times: vec![1.0] }, 1.0).unwrap();
        assert_eq!(
            RatePlan::new(&s, RateSpec::nominal(1.0, None), &[Variant::Dt(-1.0)]),
            Err(RateError::BadDt(-1.0))
        );
        let two = Variant::Separator(Separator::TWO);
        let p = RatePlan::new(&s, RateSpec::nominal(1.0, None), &[two]).unwrap();
        assert_eq!(p.separators(), &[Separator::ONE, Separator::TWO]);
        assert_eq!(two.name(), "separator_2");
        assert_eq!(Variant::Dt(0.5).name(), "dt_0.5");
    }
}
