//! Measuring one realization along a plan of stops.
//!
//! The [`Observer`] takes the snapshot at each stop of its [`RatePlan`]: at an
//! observation time it coarse-grains the snapshot and adds it to the realization's
//! [`Tally`] (and each separator variant's clusters); at every stop it closes the
//! intervals that end there, recording where the clusters of their start frame went,
//! and keeps the frames that later intervals start from. It never touches the engine.
//! Where the engine stops is the plan's business ([`RatePlan::stops`]): a trigger,
//! not a measurement.
//!
//! ```
//! use granular_core::{engine::{Engine, fast::FastEngine}, init::InitialState, restitution::Step};
//! use granular_observe::{observer::Observer, rates::{RatePlan, RateSpec}};
//! use granular_observe::schedule::{Schedule, Times};
//! let schedule = Schedule::new(&Times::PowersOfTwo { t_min: None, t_max: 16.0, per_octave: None }, 1.0).unwrap();
//! let plan = RatePlan::new(&schedule, RateSpec::nominal(1.0, None), &[]).unwrap();
//! let ring = InitialState { n: 500, density: 1.0, zero_momentum: true }.sample(1, 0).unwrap();
//! let mut engine = FastEngine::new(ring, Step { r0: 0.1, delta: 0.01 });
//! let mut obs = Observer::new(&schedule, &plan, 500);
//! for (k, stop) in plan.stops().iter().enumerate() {
//!     engine.advance(stop.time).unwrap();
//!     obs.observe(k, &engine.snapshot(), &|| engine.counters());
//! }
//! let tally = obs.finish();
//! assert_eq!(tally.realizations, 1);
//! // every particle is in exactly one cluster
//! let n: u64 = tally.times[3].by_size.iter().map(|(m, s)| u64::from(*m) * s.clusters).sum();
//! assert_eq!(n, 500);
//! ```

use crate::clusters::{Frame, Separator};
use crate::correlations::{CorrelationSpec, Correlator};
use crate::rates::RatePlan;
use crate::schedule::Schedule;
use crate::tally::{Tally, record_transitions};
use granular_core::engine::Counters;
use granular_core::ring::Snapshot;
use std::collections::BTreeMap;

/// Observes one realization (see the module docs).
#[derive(Debug)]
pub struct Observer<'a> {
    schedule: &'a Schedule,
    plan: &'a RatePlan,
    boxes: usize,
    tally: Tally,
    /// Frames kept for intervals still open, by stop, one per plan separator.
    kept: BTreeMap<usize, Vec<Frame>>,
    /// Per stop, the last stop at which an interval starting there ends.
    last_use: Vec<Option<usize>>,
    /// Per rate set, the next interval (they are sorted by end).
    next: Vec<usize>,
    correlator: Option<Correlator>,
    /// The further correlation grids, in the study's order.
    grids: Vec<Correlator>,
}

impl<'a> Observer<'a> {
    /// An observer with `boxes` boxes, the observation times of `schedule` and the stops
    /// and intervals of `plan` (made from the same schedule).
    #[must_use]
    pub fn new(schedule: &'a Schedule, plan: &'a RatePlan, boxes: usize) -> Self {
        let mut last_use = vec![None; plan.stops().len()];
        for set in plan.sets() {
            for iv in set.intervals() {
                let e: &mut Option<usize> = &mut last_use[iv.start];
                *e = Some(e.map_or(iv.end, |x| x.max(iv.end)));
            }
        }
        Observer {
            schedule,
            plan,
            boxes,
            tally: Tally::new(schedule.len()),
            kept: BTreeMap::new(),
            last_use,
            next: vec![0; plan.sets().len()],
            correlator: None,
            grids: Vec::new(),
        }
    }

    /// Also measures the correlation observables of `spec` at every base time
    /// ([`crate::correlations`]); `None` leaves the observer as it is.
    #[must_use]
    pub fn with_correlations(mut self, spec: Option<&CorrelationSpec>) -> Self {
        self.correlator = spec.map(Correlator::new);
        self
    }

    /// Also measures the correlation observables on each further grid of `specs`
    /// (after the nominal one of [`Self::with_correlations`]), into
    /// [`crate::tally::TimeTally::correlation_grids`] in their order.
    #[must_use]
    pub fn with_correlation_grids(mut self, specs: &[CorrelationSpec]) -> Self {
        self.grids = specs.iter().map(Correlator::new).collect();
        self
    }

    /// Measures the snapshot of stop `stop` of the plan (stops must come in order);
    /// `counters` is asked for only at an observation time.
    pub fn observe(&mut self, stop: usize, snapshot: &Snapshot, counters: &dyn Fn() -> Counters) {
        let observation = self.plan.stops()[stop].observation;
        let seps = self.plan.separators();
        let frames = match observation {
            Some(_) => Frame::separated(snapshot, self.boxes, seps),
            None => Frame::partitions(snapshot, self.boxes, seps),
        };
        if let Some(i) = observation {
            self.record(i, snapshot, &frames, &counters());
        }
        self.close_intervals(stop, snapshot, &frames);
        let last_use = &self.last_use;
        self.kept
            .retain(|&k, _| last_use[k].is_some_and(|e| e > stop));
        if self.last_use[stop].is_some_and(|e| e > stop) {
            self.kept.insert(stop, frames);
        }
    }

    /// The index of `sep` among the plan's separators.
    fn slot(&self, sep: Separator) -> usize {
        self.plan
            .separators()
            .iter()
            .position(|&s| s == sep)
            .unwrap_or(0)
    }

    /// Records observation time `i`: the nominal frame, each separator variant's
    /// clusters and the correlations (base times).
    fn record(&mut self, i: usize, snapshot: &Snapshot, frames: &[Frame], counters: &Counters) {
        let nominal = self.slot(Separator::ONE);
        self.tally.times[i].record(&frames[nominal], counters);
        for (k, v) in self.plan.variants().iter().enumerate() {
            if let Some(sep) = v.clusters() {
                let f = &frames[self.slot(sep)];
                self.tally.times[i].variant(k).clusters.record(f);
            }
        }
        if let Some(c) = self
            .correlator
            .as_mut()
            .filter(|_| self.schedule.is_base(i))
        {
            self.tally.times[i].correlations = Some(Box::new(c.measure(snapshot)));
        }
        if self.schedule.is_base(i) {
            let grids = self.grids.iter_mut().map(|c| c.measure(snapshot)).collect();
            self.tally.times[i].correlation_grids = grids;
        }
    }

    /// Records every interval of every rate set that ends at `stop` (intervals are in
    /// order of their ends, and every end is a stop, so none is skipped). The owners of
    /// each frame's particles are made once, for every set that ends on it.
    fn close_intervals(&mut self, stop: usize, snapshot: &Snapshot, frames: &[Frame]) {
        let mut owners: Vec<Option<Vec<u32>>> = vec![None; frames.len()];
        for (r, set) in self.plan.sets().iter().enumerate() {
            let spec = set.spec();
            let slot = self.slot(spec.separator);
            let intervals = set.intervals();
            while let Some(iv) = intervals.get(self.next[r]).filter(|iv| iv.end <= stop) {
                self.next[r] += 1;
                debug_assert_eq!(iv.end, stop, "an interval's end is a stop");
                let Some(kept) = self.kept.get(&iv.start) else {
                    debug_assert!(
                        false,
                        "the start frame of an interval is kept until its end"
                    );
                    continue;
                };
                let start = &kept[slot];
                let later = &frames[slot];
                let owner = owners[slot].get_or_insert_with(|| later.owners());
                let succ = start.successors_owned(later, owner, spec.rule, snapshot);
                record_transitions(self.tally.times[iv.row].transitions_of(r), start, &succ);
            }
        }
    }

    /// The realization's tally.
    #[must_use]
    pub fn finish(mut self) -> Tally {
        self.tally.realizations = 1;
        self.tally
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::clusters::SuccessorRule;
    use crate::rates::{RateSpec, Variant};
    use crate::schedule::Times;
    use granular_core::engine::{Engine, fast::FastEngine};
    use granular_core::init::InitialState;
    use granular_core::restitution::Step;

    fn tally(times: Vec<f64>, max: Option<u32>, variants: &[Variant]) -> (RatePlan, Tally) {
        let schedule = Schedule::new(&Times::List { times }, 1.0).unwrap();
        let plan = RatePlan::new(&schedule, RateSpec::nominal(1.0, max), variants).unwrap();
        let ring = InitialState::paper().sample(3, 0).unwrap();
        let mut engine = FastEngine::new(
            ring,
            Step {
                r0: 0.1,
                delta: 0.01,
            },
        );
        let mut obs = Observer::new(&schedule, &plan, 20_000);
        for (k, stop) in plan.stops().iter().enumerate() {
            engine.advance(stop.time).unwrap();
            obs.observe(k, &engine.snapshot(), &|| engine.counters());
        }
        (plan.clone(), obs.finish())
    }

    /// The row of a base time counts, in every interval, each cluster of the
    /// interval's start frame once; the point-in-time variant counts the first
    /// interval only, which is the nominal row of a time followed at `dt` by the next.
    #[test]
    fn every_interval_counts_its_start_frame_once() {
        let variants = [
            Variant::PointRates,
            Variant::Dt(2.0),
            Variant::Separator(Separator::TWO),
            Variant::Successor(SuccessorRule::CentreOfMass),
        ];
        let (plan, t) = tally(vec![64.0, 72.0, 73.0], None, &variants);
        let seen = |m: &BTreeMap<u32, crate::tally::TransitionTally>| -> u64 {
            m.values().flat_map(|x| x.to.values()).sum()
        };
        // clusters in frames at 64..71 (8 intervals) against one frame (point rates)
        let row = &t.times[0];
        let nominal = seen(&row.transitions);
        let point = seen(&row.variants[0].transitions);
        assert_eq!(plan.set(0).span(0), Some((64.0, 72.0, 8)));
        assert_eq!(point, row.clusters, "one frame's clusters at t = 64");
        assert!(
            nominal > 6 * point && nominal < 10 * point,
            "{nominal} {point}"
        );
        // the centre-of-mass rule sees the same clusters, the separator variant fewer
        assert_eq!(seen(&row.variants[3].transitions), nominal);
        let two = &row.variants[2];
        assert!(two.clusters.clusters < row.clusters && two.clusters.clusters > 0);
        let mass: u64 = two
            .clusters
            .by_size
            .iter()
            .map(|(m, s)| u64::from(*m) * s.clusters)
            .sum();
        assert_eq!(mass, 20_000);
        // dt = 2: from the same eight starts, to 73
        assert_eq!(plan.set(2).span(0), Some((64.0, 73.0, 8)));
        // 72 and 73 are one apart: the point and nominal rows of 72 agree (the
        // schedule's times are 64, 65, 72, 73, 74: base times and their partners)
        assert_eq!(row.variants.len(), 4);
        let r72 = &t.times[2];
        assert_eq!(r72.transitions, r72.variants[0].transitions);
    }

    /// A cap keeps the first intervals of a row.
    #[test]
    fn a_cap_keeps_the_first_intervals() {
        let (plan, t) = tally(vec![64.0, 72.0], Some(3), &[]);
        assert_eq!(plan.set(0).span(0), Some((64.0, 67.0, 3)));
        assert!(!t.times[0].transitions.is_empty());
    }
}
