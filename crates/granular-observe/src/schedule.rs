//! When to observe: the observation schedule.
//!
//! A schedule is a list of *base times* (by default `t = 2^k`, `k = 0, 1, ...` up to
//! `t_max`) and an interval `dt` (default 1): the observer measures at every base time
//! `t` and at every `t + dt`, and the pair `(t, t + dt)` gives the transition rates
//! (SPEC §3). Times shared by both lists are measured once. `dt = 0` turns transitions off.
//!
//! ```
//! use granular_observe::schedule::{Schedule, Times};
//! let s = Schedule::new(&Times::PowersOfTwo { t_min: None, t_max: 8.0, per_octave: None }, 1.0).unwrap();
//! assert_eq!(s.times(), &[1.0, 2.0, 3.0, 4.0, 5.0, 8.0, 9.0]);
//! assert_eq!(s.partner(0), Some(1)); // 1 -> 2
//! assert_eq!(s.partner(1), Some(2)); // 2 -> 3
//! assert_eq!(s.partner(2), None);    // 3 is only a partner
//! ```

use serde::{Deserialize, Serialize};

/// The base times of a schedule, as a configuration names them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Times {
    /// `t = t_min 2^(k/p)` for `k = 0, 1, ...` while `t <= t_max`, `p = per_octave`
    /// points per factor of two (default 1: `t_min 2^k`; `t_min` defaults to 1, e.g.
    /// `t_min = 0.0625` adds the Haff regime before the first collisions pile up).
    /// Every `p`-th time is an exact power of two times `t_min`.
    PowersOfTwo {
        /// Smallest base time (default 1).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        t_min: Option<f64>,
        /// Largest base time.
        t_max: f64,
        /// Points per octave, 1 to 64 (default 1).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        per_octave: Option<u32>,
    },
    /// An explicit list (`t = 0`, the initial state, is allowed here).
    List {
        /// The base times.
        times: Vec<f64>,
    },
    /// `per_decade` logarithmically spaced times from `start` to `stop` inclusive.
    Log {
        /// First time.
        start: f64,
        /// Last time.
        stop: f64,
        /// Points per decade.
        per_decade: u32,
    },
}

/// A schedule that cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScheduleError {
    /// A time that is not positive and finite.
    #[error(
        "{key} = {value} is out of range: times must be positive and finite (0 is allowed in a list)"
    )]
    BadTime {
        /// Which setting.
        key: &'static str,
        /// Its value.
        value: f64,
    },
    /// No times at all.
    #[error("observe.times is empty: the schedule needs at least one time")]
    Empty,
    /// Too many times.
    #[error("observe.times has {0} times; at most 100000 are allowed")]
    TooMany(usize),
    /// `dt` not usable.
    #[error("observe.dt = {0} is out of range: 0 <= dt, finite (0 turns transitions off)")]
    BadDt(f64),
    /// `per_octave` outside 1..=64.
    #[error("observe.times.per_octave = {0} is out of range: 1 <= per_octave <= 64")]
    BadPerOctave(u32),
    /// Log schedule with zero points per decade or start > stop.
    #[error("observe.times: log schedule needs 0 < start <= stop and per_decade >= 1")]
    BadLog,
}

impl Times {
    /// The base times, sorted, without repeats.
    pub fn expand(&self) -> Result<Vec<f64>, ScheduleError> {
        let mut out = match self {
            Times::PowersOfTwo {
                t_min,
                t_max,
                per_octave,
            } => powers_of_two(*t_min, *t_max, *per_octave)?,
            Times::List { times } => list(times)?,
            Times::Log {
                start,
                stop,
                per_decade,
            } => log_spaced(*start, *stop, *per_decade)?,
        };
        if out.is_empty() {
            return Err(ScheduleError::Empty);
        }
        if out.len() > 100_000 {
            return Err(ScheduleError::TooMany(out.len()));
        }
        out.sort_by(f64::total_cmp);
        out.dedup();
        Ok(out)
    }
}

/// `v` if it is positive and finite; otherwise the error naming `key`.
fn positive(key: &'static str, v: f64) -> Result<f64, ScheduleError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(ScheduleError::BadTime { key, value: v })
    }
}

/// [`Times::PowersOfTwo`]: `t_min 2^(k/p)` up to `t_max`, exact at every octave.
fn powers_of_two(
    t_min: Option<f64>,
    t_max: f64,
    per_octave: Option<u32>,
) -> Result<Vec<f64>, ScheduleError> {
    let t_max = positive("observe.times.t_max", t_max)?;
    let t0 = positive("observe.times.t_min", t_min.unwrap_or(1.0))?;
    let p = per_octave.unwrap_or(1);
    if !(1..=64).contains(&p) {
        return Err(ScheduleError::BadPerOctave(p));
    }
    let mut v = Vec::new();
    for k in 0..100_000u32 {
        // exact at every octave: t0 2^j * 2^(i/p)
        let (j, i) = (k / p, k % p);
        let t = t0 * 2f64.powi(j as i32) * 2f64.powf(f64::from(i) / f64::from(p));
        if t > t_max * (1.0 + 1e-12) {
            break;
        }
        v.push(t.min(t_max));
    }
    if v.is_empty() {
        return Err(ScheduleError::BadTime {
            key: "observe.times.t_max (needs >= 1)",
            value: t_max,
        });
    }
    Ok(v)
}

/// [`Times::List`]: the times as given, each finite and `>= 0`.
fn list(times: &[f64]) -> Result<Vec<f64>, ScheduleError> {
    for &t in times {
        if !(t.is_finite() && t >= 0.0) {
            return Err(ScheduleError::BadTime {
                key: "observe.times.times",
                value: t,
            });
        }
    }
    Ok(times.to_vec())
}

/// [`Times::Log`]: `per_decade` points per decade from `start`, the last one `stop`.
fn log_spaced(start: f64, stop: f64, per_decade: u32) -> Result<Vec<f64>, ScheduleError> {
    let (a, b) = (
        positive("observe.times.start", start)?,
        positive("observe.times.stop", stop)?,
    );
    if per_decade == 0 || a > b {
        return Err(ScheduleError::BadLog);
    }
    let steps = ((b / a).log10() * f64::from(per_decade)).round() as usize;
    if steps > 100_000 {
        return Err(ScheduleError::TooMany(steps));
    }
    let mut v: Vec<f64> = (0..=steps)
        .map(|k| a * 10f64.powf(k as f64 / f64::from(per_decade)))
        .collect();
    if let Some(last) = v.last_mut() {
        *last = b;
    }
    Ok(v)
}

/// Observation times with their transition partners.
#[derive(Debug, Clone, PartialEq)]
pub struct Schedule {
    times: Vec<f64>,
    base: Vec<bool>,
    partner: Vec<Option<usize>>,
    dt: f64,
}

impl Schedule {
    /// The schedule of base times `times` with transition interval `dt`.
    pub fn new(times: &Times, dt: f64) -> Result<Self, ScheduleError> {
        if !(dt.is_finite() && dt >= 0.0) {
            return Err(ScheduleError::BadDt(dt));
        }
        let base_times = times.expand()?;
        let mut all: Vec<f64> = base_times.clone();
        if dt > 0.0 {
            all.extend(base_times.iter().map(|t| t + dt));
        }
        all.sort_by(f64::total_cmp);
        all.dedup();
        let index = |t: f64| all.binary_search_by(|x| x.total_cmp(&t)).ok();
        let mut base = vec![false; all.len()];
        let mut partner = vec![None; all.len()];
        for &t in &base_times {
            if let Some(i) = index(t) {
                base[i] = true;
                if dt > 0.0 {
                    partner[i] = index(t + dt);
                }
            }
        }
        Ok(Schedule {
            times: all,
            base,
            partner,
            dt,
        })
    }

    /// Every observation time, sorted.
    #[must_use]
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// Number of observation times.
    #[must_use]
    pub fn len(&self) -> usize {
        self.times.len()
    }

    /// True when there is nothing to observe.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    /// Whether time `i` is a base time (as opposed to only a `t + dt` partner).
    #[must_use]
    pub fn is_base(&self, i: usize) -> bool {
        self.base[i]
    }

    /// The index of `t_i + dt`, if time `i` is a base time and transitions are on.
    #[must_use]
    pub fn partner(&self, i: usize) -> Option<usize> {
        self.partner[i]
    }

    /// The transition interval.
    #[must_use]
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The last observation time.
    #[must_use]
    pub fn t_max(&self) -> f64 {
        self.times.last().copied().unwrap_or(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_bad_schedules() {
        assert!(matches!(
            Schedule::new(&Times::List { times: vec![] }, 1.0),
            Err(ScheduleError::Empty)
        ));
        assert!(
            Schedule::new(
                &Times::List {
                    times: vec![1.0, -2.0]
                },
                1.0
            )
            .is_err()
        );
        assert!(
            Schedule::new(
                &Times::PowersOfTwo {
                    t_min: None,
                    t_max: 0.5,
                    per_octave: None,
                },
                1.0
            )
            .is_err()
        );
        let early = Schedule::new(
            &Times::PowersOfTwo {
                t_min: Some(0.25),
                t_max: 1.0,
                per_octave: None,
            },
            0.0,
        )
        .unwrap();
        assert_eq!(early.times(), &[0.25, 0.5, 1.0]);
        assert!(
            Schedule::new(
                &Times::PowersOfTwo {
                    t_min: None,
                    t_max: 8.0,
                    per_octave: None,
                },
                f64::NAN
            )
            .is_err()
        );
        assert!(
            Schedule::new(
                &Times::Log {
                    start: 10.0,
                    stop: 1.0,
                    per_decade: 3
                },
                1.0
            )
            .is_err()
        );
    }

    #[test]
    fn points_per_octave_are_exact_at_every_octave() {
        let t = Times::PowersOfTwo {
            t_min: Some(0.5),
            t_max: 64.0,
            per_octave: Some(8),
        };
        let v = t.expand().unwrap();
        assert_eq!(v.len(), 7 * 8 + 1);
        for (k, x) in v.iter().enumerate() {
            assert!((x / (0.5 * 2f64.powf(k as f64 / 8.0)) - 1.0).abs() < 1e-14);
            if k % 8 == 0 {
                assert_eq!(*x, 0.5 * 2f64.powi(k as i32 / 8));
            }
        }
        assert_eq!(v.last(), Some(&64.0));
        let bad = Times::PowersOfTwo {
            t_min: None,
            t_max: 8.0,
            per_octave: Some(0),
        };
        assert!(matches!(bad.expand(), Err(ScheduleError::BadPerOctave(0))));
    }

    #[test]
    fn log_schedule_and_no_transitions() {
        let s = Schedule::new(
            &Times::Log {
                start: 1.0,
                stop: 100.0,
                per_decade: 2,
            },
            0.0,
        )
        .unwrap();
        assert_eq!(s.len(), 5);
        assert_eq!(s.times()[4], 100.0);
        assert!((s.times()[1] - 10f64.sqrt()).abs() < 1e-12);
        assert!((0..s.len()).all(|i| s.is_base(i) && s.partner(i).is_none()));
    }
}
