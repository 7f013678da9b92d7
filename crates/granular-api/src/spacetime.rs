//! `spacetime`: the trajectories of one realization as a picture (position across,
//! time up), clusters visible as dark lines ([`granular_analysis::figures::spacetime`]).

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

use granular_analysis::figures::spacetime::{Frames, render_spacetime};

use crate::error::{Error, input};
use crate::system::{System, SystemPlan, SystemRequest};

/// A space-time picture as a front end asked for it, before any check.
#[derive(Debug, Clone, PartialEq)]
pub struct SpacetimeRequest {
    /// The system (particles, law, engine, seed).
    pub system: SystemRequest,
    /// First time shown (log axis) or 0 (linear axis).
    pub t_min: f64,
    /// Last time shown.
    pub t_max: f64,
    /// Number of frames (picture rows).
    pub frames: usize,
    /// Logarithmic time axis.
    pub log_time: bool,
    /// The PNG to write (default `spacetime.png`).
    pub out: Option<PathBuf>,
}

impl SpacetimeRequest {
    /// The default system: 2000 particles of the paper's system, delta = 0.008.
    pub const SYSTEM: SystemRequest = SystemRequest {
        n: 2000,
        delta: 0.008,
        ..SystemRequest::DEFAULT
    };

    /// The defaults: 2000 particles of the paper's system, delta = 0.008, t in
    /// [1, 4096] on a log axis, 600 frames.
    pub const DEFAULT: SpacetimeRequest = SpacetimeRequest {
        system: Self::SYSTEM,
        t_min: 1.0,
        t_max: 4096.0,
        frames: 600,
        log_time: true,
        out: None,
    };
}

/// A checked space-time request.
#[derive(Debug, Clone, PartialEq)]
pub struct SpacetimePlan {
    /// The realization.
    pub system: SystemPlan,
    /// Frame times, increasing.
    pub times: Vec<f64>,
    /// Logarithmic time axis.
    pub log_time: bool,
    /// The PNG to write.
    pub out: PathBuf,
}

impl SpacetimePlan {
    /// Checks a request; errors name the flag.
    pub fn resolve(req: &SpacetimeRequest) -> Result<Self, Error> {
        let system = req.system.resolve()?;
        let (a, b) = (req.t_min, req.t_max);
        if !(b.is_finite() && b > 0.0) {
            return Err(input(format!("--t-max {b}: must be positive and finite")));
        }
        let lowest_ok = if req.log_time { a > 0.0 } else { a >= 0.0 };
        if !(a.is_finite() && lowest_ok && a < b) {
            let need = if req.log_time {
                "a log time axis needs 0 < t-min"
            } else {
                "need 0 <= t-min"
            };
            return Err(input(format!("--t-min {a}: {need} < t-max = {b}")));
        }
        if !(2..=4000).contains(&req.frames) {
            return Err(input(format!(
                "--frames {}: need 2 <= frames <= 4000",
                req.frames
            )));
        }
        let out = req
            .out
            .clone()
            .unwrap_or_else(|| PathBuf::from("spacetime.png"));
        if out.extension().is_none_or(|e| e != "png") {
            return Err(input(format!(
                "--out {}: the picture is a .png file",
                out.display()
            )));
        }
        if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty())
            && !dir.is_dir()
        {
            return Err(input(format!(
                "--out {}: {} is not a directory",
                out.display(),
                dir.display()
            )));
        }
        let k = req.frames;
        let times = (0..k)
            .map(|i| {
                let u = i as f64 / (k - 1) as f64;
                if req.log_time {
                    a * (b / a).powf(u)
                } else {
                    a + u * (b - a)
                }
            })
            .collect();
        Ok(SpacetimePlan {
            system,
            times,
            log_time: req.log_time,
            out,
        })
    }

    /// Runs the realization, records the wrapped positions at every frame time and
    /// draws the picture; returns the file written.
    pub fn exec(&self, cancel: Option<&AtomicBool>) -> Result<PathBuf, Error> {
        let mut system = System::new(&self.system)?;
        let mut frames = Frames {
            length: 0.0,
            times: self.times.clone(),
            positions: Vec::with_capacity(self.times.len()),
            log_time: self.log_time,
        };
        for &t in &self.times {
            if t > system.time() {
                system.advance(t, cancel)?;
            }
            let s = system.snapshot();
            frames.length = s.length;
            frames
                .positions
                .push(s.x.iter().map(|x| x.rem_euclid(s.length)).collect());
        }
        let title = format!(
            "{} particles, {}, seed {}, realization {}",
            self.system.init.n,
            self.system.law.label(),
            self.system.seed,
            self.system.realization
        );
        render_spacetime(&frames, &self.out, &title).map_err(|e| Error::Failed(Box::new(e)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn req() -> SpacetimeRequest {
        SpacetimeRequest {
            out: Some("st.png".into()),
            ..SpacetimeRequest::DEFAULT
        }
    }

    #[test]
    fn frames_are_spaced_on_the_chosen_axis() {
        let p = SpacetimePlan::resolve(&SpacetimeRequest { frames: 3, ..req() }).unwrap();
        assert_eq!(p.times.len(), 3);
        assert!((p.times[1] - 64.0).abs() < 1e-9);
        let lin = SpacetimeRequest {
            frames: 3,
            log_time: false,
            t_min: 0.0,
            ..req()
        };
        let p = SpacetimePlan::resolve(&lin).unwrap();
        assert!((p.times[1] - 2048.0).abs() < 1e-9);
    }

    #[test]
    fn bad_requests_name_the_flag() {
        for (r, flag) in [
            (
                SpacetimeRequest {
                    t_min: 0.0,
                    ..req()
                },
                "--t-min",
            ),
            (SpacetimeRequest { frames: 1, ..req() }, "--frames"),
            (
                SpacetimeRequest {
                    out: Some("a.svg".into()),
                    ..req()
                },
                "--out",
            ),
            (
                SpacetimeRequest {
                    t_max: -1.0,
                    ..req()
                },
                "--t-max",
            ),
        ] {
            let e = SpacetimePlan::resolve(&r).unwrap_err();
            assert!(e.to_string().contains(flag), "{e}");
        }
    }
}
