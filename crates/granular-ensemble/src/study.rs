//! A resolved study: configuration, cases, schedule, and the identity that shards and
//! resumed runs must share.

use crate::config::{Case, Config, ConfigError};
use granular_core::engine::EngineKind;
use granular_core::init::InitialState;
use granular_observe::correlations::CorrelationSpec;
use granular_observe::correlations::tables::CorrelationContext;
use granular_observe::rates::RatePlan;
use granular_observe::schedule::Schedule;
use granular_observe::tables::{Context, SizeBins};
use serde::{Deserialize, Serialize};

/// The program that ran a study.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ProgramInfo {
    /// Program name.
    pub name: String,
    /// Program version.
    pub version: String,
    /// Git revision it was built from (`unknown` outside a checkout); for people, not
    /// part of the identity (a tarball of the same sources is the same build).
    pub git_revision: String,
    /// Build id: a hash of the sources the program was built from, the compiler and the
    /// profile (see the CLI's `build.rs`). Part of the study's identity: shards and
    /// resumes made by another build are refused. `unknown` in manifests written
    /// before it was recorded.
    #[serde(default = "unknown")]
    pub build: String,
    /// Compiler, profile and target of the build, for people (e.g. `rustc 1.95.0
    /// (59807616e 2026-04-14), release, opt-level 3, x86_64-unknown-linux-gnu`).
    #[serde(default)]
    pub toolchain: String,
}

fn unknown() -> String {
    "unknown".to_string()
}

impl ProgramInfo {
    /// Why a run made by `self` cannot be continued or merged by `this` program, in a
    /// few words (`None` if it can): another version (`granular 0.1.0 vs 0.2.0`) or
    /// another build of the same version (`build A vs B`).
    #[must_use]
    pub fn mismatch(&self, this: &ProgramInfo) -> Option<String> {
        if self.version != this.version {
            Some(format!(
                "{} {} vs {}",
                self.name, self.version, this.version
            ))
        } else if self.build != this.build {
            Some(format!("build {} vs {}", self.build, this.build))
        } else {
            None
        }
    }
}

/// What makes two runs belong to different studies, in one line: the first of engine,
/// program version, build and configuration that differs (`None` if they are the same
/// study). `a` and `b` are each a resolved configuration and the program that ran it.
#[must_use]
pub fn difference(a: (&Config, &ProgramInfo), b: (&Config, &ProgramInfo)) -> Option<String> {
    let ((ca, pa), (cb, pb)) = (a, b);
    let (ea, eb) = (
        ca.dynamics.engine.unwrap_or_default(),
        cb.dynamics.engine.unwrap_or_default(),
    );
    if ea != eb {
        return Some(format!("engine {} vs {}", ea.name(), eb.name()));
    }
    if let Some(why) = pa.mismatch(pb) {
        return Some(why);
    }
    let (ta, tb) = (ca.to_toml(), cb.to_toml());
    (ta != tb).then(|| format!("configurations differ: {}", first_difference(&ta, &tb)))
}

/// The first line where two TOML texts differ, as `a` vs `b`.
fn first_difference(a: &str, b: &str) -> String {
    let mut la = a.lines();
    let mut lb = b.lines();
    loop {
        match (la.next(), lb.next()) {
            (Some(x), Some(y)) if x == y => {}
            (None, None) => return "same configuration".into(),
            (x, y) => {
                return format!(
                    "`{}` vs `{}`",
                    x.unwrap_or("(nothing)").trim(),
                    y.unwrap_or("(nothing)").trim()
                );
            }
        }
    }
}

/// A configuration checked and expanded, ready to run.
#[derive(Debug, Clone)]
pub struct Study {
    /// The resolved configuration (every default filled).
    pub config: Config,
    /// One case per law.
    pub cases: Vec<Case>,
    /// Observation times.
    pub schedule: Schedule,
    /// Where a realization stops: the observation times and the transition intervals
    /// of the nominal rates and every coarse-graining variant.
    pub plan: RatePlan,
    /// Initial conditions of the first size (a study of several sizes:
    /// [`Study::init_of`] for each case's).
    pub init: InitialState,
    /// Number of boxes of the first size ([`Study::boxes_of`] for each case's).
    pub boxes: usize,
    /// The correlation grid (`[correlations]`) of the first size, if the study
    /// measures correlations ([`Study::correlations_of`] for each case's).
    pub correlations: Option<CorrelationSpec>,
    /// The further correlation grids (`correlations.boxes` a list), in its order.
    pub correlation_grids: Vec<CorrelationSpec>,
    /// Engine for inelastic laws.
    pub engine: EngineKind,
    /// Jackknife blocks.
    pub blocks: usize,
    /// Program identity.
    pub program: ProgramInfo,
    /// Hash of the resolved configuration (engine included), program version and build
    /// id.
    pub fingerprint: String,
}

/// FNV-1a, 64 bits: a stable hash for fingerprints (not for security).
fn fnv1a(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

impl Study {
    /// Resolves `config` and expands it.
    pub fn new(config: &Config, program: ProgramInfo) -> Result<Self, ConfigError> {
        let config = config.resolve()?;
        let cases = config.cases()?;
        let schedule = config.schedule()?;
        let plan = config.rate_plan()?;
        let s = &config.system;
        let n = s.n.first();
        let init = InitialState {
            n: n as usize,
            density: s.density.unwrap_or(1.0),
            zero_momentum: s.zero_momentum.unwrap_or(true),
        };
        let boxes = config.observe.boxes.unwrap_or(n) as usize;
        let mut grids = config
            .correlations
            .as_ref()
            .map_or_else(Vec::new, |c| c.specs(n));
        let correlations = (!grids.is_empty()).then(|| grids.remove(0));
        let correlation_grids = grids;
        let engine = config.dynamics.engine.unwrap_or_default();
        let blocks = config.ensemble.blocks.unwrap_or(16) as usize;
        let fingerprint = format!(
            "{:016x}",
            fnv1a(&format!(
                "{}\n{}\n{}",
                config.to_toml(),
                program.version,
                program.build
            ))
        );
        Ok(Study {
            config,
            cases,
            schedule,
            plan,
            init,
            boxes,
            correlations,
            correlation_grids,
            engine,
            blocks,
            program,
            fingerprint,
        })
    }

    /// Realizations per case.
    #[must_use]
    pub fn realizations(&self) -> u64 {
        self.config.ensemble.realizations
    }

    /// Master seed.
    #[must_use]
    pub fn seed(&self) -> u64 {
        self.config.ensemble.seed
    }

    /// Study name.
    #[must_use]
    pub fn name(&self) -> &str {
        self.config.name.as_deref().unwrap_or("study")
    }

    /// The tables' record of one correlation grid of a case with initial state `init`.
    fn correlation_context(spec: CorrelationSpec, init: &InitialState) -> CorrelationContext {
        CorrelationContext {
            spec,
            particles: init.n,
            length: init.length(),
        }
    }

    /// The initial conditions of case `case` (its number of particles).
    #[must_use]
    pub fn init_of(&self, case: usize) -> InitialState {
        InitialState {
            n: self.particles_of(case),
            ..self.init
        }
    }

    /// The number of particles of case `case` (the first size for an index out of
    /// range).
    #[must_use]
    pub fn particles_of(&self, case: usize) -> usize {
        self.cases
            .get(case)
            .map_or(self.init.n, |c| c.particles as usize)
    }

    /// The boxes of case `case`: `observe.boxes`, else its number of particles.
    #[must_use]
    pub fn boxes_of(&self, case: usize) -> usize {
        (self.config.observe.boxes).map_or_else(|| self.particles_of(case), |b| b as usize)
    }

    /// The correlation grid of case `case`, if the study measures correlations.
    #[must_use]
    pub fn correlations_of(&self, case: usize) -> Option<CorrelationSpec> {
        let n = self.particles_of(case) as u64;
        self.config.correlations.as_ref().map(|c| c.spec(n))
    }

    /// The further correlation grids of case `case` (`correlations.boxes` a list; a
    /// study of several sizes has none).
    #[must_use]
    pub fn correlation_grids_of(&self, case: usize) -> Vec<CorrelationSpec> {
        let n = self.particles_of(case) as u64;
        (self.config.correlations.as_ref()).map_or_else(Vec::new, |c| c.specs(n).split_off(1))
    }

    /// What the tables of case `case` need.
    #[must_use]
    pub fn table_context(&self, case: usize) -> Context<'_> {
        let init = self.init_of(case);
        Context {
            times: self.schedule.times(),
            rates: Context::rate_rows(&self.plan),
            boxes: self.boxes_of(case),
            length: init.length(),
            bins: SizeBins::new(self.config.observe.bins_per_octave.unwrap_or(4)),
            correlations: (self.correlations_of(case))
                .map(|spec| Self::correlation_context(spec, &init)),
            correlation_grids: (self.correlation_grids_of(case).into_iter())
                .map(|spec| Self::correlation_context(spec, &init))
                .collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn program(version: &str, build: &str) -> ProgramInfo {
        ProgramInfo {
            name: "granular".into(),
            version: version.into(),
            git_revision: "unknown".into(),
            build: build.into(),
            toolchain: String::new(),
        }
    }

    fn config(extra: &str) -> Config {
        let text = format!(
            "version = 1\n[system]\nn = 50\n[dynamics]\nlaw = \"step\"\nr0 = 0.1\ndelta = 0.01\n{extra}\
             [ensemble]\nrealizations = 2\nseed = 5\n[observe]\ntimes = {{ kind = \"powers_of_two\", t_max = 4 }}\n"
        );
        Config::from_toml(&text, "test")
            .and_then(|c| c.resolve())
            .expect("a valid configuration")
    }

    #[test]
    fn the_identity_covers_engine_version_and_build() {
        let (c, p) = (config(""), program("1", "a"));
        let base = Study::new(&c, p.clone()).expect("study").fingerprint;
        // the default engine is written into the resolved configuration
        let hybrid = config("engine = \"hybrid\"\n");
        assert_eq!(
            Study::new(&hybrid, p.clone()).expect("study").fingerprint,
            base
        );
        assert_eq!(difference((&c, &p), (&hybrid, &p)), None);
        let heap = config("engine = \"heap\"\n");
        assert_ne!(
            Study::new(&heap, p.clone()).expect("study").fingerprint,
            base
        );
        assert_eq!(
            difference((&c, &p), (&heap, &p)).as_deref(),
            Some("engine hybrid vs heap")
        );
        let rebuilt = program("1", "b");
        assert_ne!(
            Study::new(&c, rebuilt.clone()).expect("study").fingerprint,
            base
        );
        assert_eq!(
            difference((&c, &p), (&c, &rebuilt)).as_deref(),
            Some("build a vs b")
        );
        let newer = program("2", "b");
        assert_eq!(p.mismatch(&newer).as_deref(), Some("granular 1 vs 2"));
        // the git revision is for people: the same sources from a tarball are the same
        let tarball = ProgramInfo {
            git_revision: "0123456789ab".into(),
            ..p.clone()
        };
        assert_eq!(Study::new(&c, tarball).expect("study").fingerprint, base);
    }

    /// Each case of a study of several sizes starts from its own number of particles
    /// and is observed on its own boxes; one size keeps `observe.boxes`.
    #[test]
    fn every_case_has_its_own_size_and_boxes() {
        let text = "version = 1\n[system]\nn = [50, 120]\n[dynamics]\nlaw = \"step\"\nr0 = 0.1\n\
                    delta = 0.01\nsticky_control = true\n[ensemble]\nrealizations = 2\nseed = 5\n\
                    [observe]\ntimes = { kind = \"powers_of_two\", t_max = 4 }\n[correlations]\n";
        let c = Config::from_toml(text, "t").expect("a valid configuration");
        let s = Study::new(&c, program("1", "a")).expect("study");
        let sizes: Vec<(usize, usize, usize)> = (0..s.cases.len())
            .map(|k| {
                let grid = s.correlations_of(k).map_or(0, |g| g.boxes);
                (s.init_of(k).n, s.boxes_of(k), grid)
            })
            .collect();
        assert_eq!(
            sizes,
            [(50, 50, 50), (50, 50, 50), (120, 120, 120), (120, 120, 120)]
        );
        assert_eq!(s.table_context(2).boxes, 120);
        assert_eq!(s.init_of(3).length(), 120.0);
        let one = config("");
        let s = Study::new(&one, program("1", "a")).expect("study");
        assert_eq!((s.init_of(0).n, s.boxes_of(0)), (50, 50));
    }

    #[test]
    fn manifests_without_a_build_read_as_unknown() {
        let p: ProgramInfo =
            serde_json::from_str(r#"{"name":"granular","version":"0.1.0","git_revision":"x"}"#)
                .expect("an old program record");
        assert_eq!((p.build.as_str(), p.toolchain.as_str()), ("unknown", ""));
    }
}
