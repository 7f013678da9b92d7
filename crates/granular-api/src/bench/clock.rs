//! The bench's clock: the CPU time of the measuring thread, so that the other jobs of a
//! shared machine do not count, or the wall clock (asked for, or where the system has
//! no fine thread clock).
//!
//! The thread clock is `CLOCK_THREAD_CPUTIME_ID` in nanoseconds, not
//! `/proc/thread-self/schedstat`, which advances only at scheduler ticks of a few
//! milliseconds and read short phases as 0 s. A clock whose resolution is a millisecond
//! or coarser is not used.

use granular_core::engine::throughput::Clock;

/// CPU time of the calling thread and the clock's resolution, where the system has a
/// fine one.
#[cfg(unix)]
fn thread_cpu() -> Option<Clock> {
    use rustix::time::{ClockId, Timespec, clock_getres, clock_gettime};
    fn seconds_of(t: Timespec) -> f64 {
        t.tv_sec as f64 + 1e-9 * t.tv_nsec as f64
    }
    fn seconds() -> f64 {
        seconds_of(clock_gettime(ClockId::ThreadCPUTime))
    }
    let resolution = seconds_of(clock_getres(ClockId::ThreadCPUTime));
    (resolution > 0.0 && resolution < 1e-3).then_some(Clock {
        name: "thread-cpu",
        seconds,
        resolution,
    })
}

#[cfg(not(unix))]
fn thread_cpu() -> Option<Clock> {
    None
}

/// The measuring thread's CPU time, or the wall clock (with `wall`, or where the
/// system has no fine thread clock).
#[must_use]
pub fn clock(wall: bool) -> Clock {
    match thread_cpu() {
        Some(c) if !wall => c,
        _ => Clock::wall(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_wall_flag_chooses_the_wall_clock() {
        assert_eq!(clock(true).name, "wall");
        let c = clock(false);
        assert!(c.name == "thread-cpu" || c.name == "wall");
        assert!(c.resolution > 0.0 && c.resolution < 1e-3);
        // the clock moves forward while this thread works
        let start = (c.seconds)();
        let mut x = 0u64;
        while (c.seconds)() <= start {
            x = std::hint::black_box(x.wrapping_add(1));
        }
        assert!((c.seconds)() > start);
    }
}
