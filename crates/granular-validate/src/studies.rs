//! The validation studies and what each checks.

use crate::ValidateError;
use crate::checks::{self, Check};
use std::path::Path;

/// How thorough a validation is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Tier {
    /// Small systems and loose tolerances: seconds, for the default tests.
    Fast,
    /// Sized so the statistical error is well below the tolerance.
    Full,
}

/// One study and the checks on its tables.
#[derive(Debug)]
pub struct ValidationStudy {
    /// Name (also its run directory under the validation output).
    pub name: &'static str,
    /// Its configuration (TOML).
    pub toml: String,
    /// Reads the run directory (and, for cross-checks, the sibling runs under `all`).
    pub evaluate: fn(dir: &Path, all: &Path, tier: Tier) -> Result<Vec<Check>, ValidateError>,
}

fn sticky_toml(tier: Tier) -> String {
    let (n, r, t_max) = match tier {
        Tier::Fast => (20_000, 16, 256),
        Tier::Full => (100_000, 256, 4096),
    };
    format!(
        r#"version = 1
name = "sticky"
description = "Ballistic aggregation against the exact solution"
[system]
n = {n}
[dynamics]
law = "sticky"
[ensemble]
realizations = {r}
seed = 5151
blocks = 16
[observe]
times = {{ kind = "powers_of_two", t_max = {t_max} }}
dt = 0
bins_per_octave = 4
"#
    )
}

fn haff_toml(tier: Tier) -> String {
    let (n, r) = match tier {
        Tier::Fast => (20_000, 4),
        Tier::Full => (100_000, 16),
    };
    format!(
        r#"version = 1
name = "haff"
description = "Homogeneous cooling at constant r near 1"
[system]
n = {n}
[dynamics]
law = "constant"
r = 0.99
[ensemble]
realizations = {r}
seed = 7272
blocks = 4
[observe]
times = {{ kind = "list", times = [0, 2, 5, 10] }}
dt = 0
"#
    )
}

/// The inelastic study run with another engine than the default one (the hybrid
/// engine, which by `t = 256` has not handed over: there it is the fast engine). In the
/// full tier it is half the default engine's study (its first 20 realizations), run to
/// `t = 64`, the last time its checks read: the ghost engine from `t = 0` is slower than
/// the fast engine (its trains are short early), and its checks are the same exact
/// values at the same tolerance.
fn inelastic_engine_toml(tier: Tier, engine: &str) -> String {
    let toml = inelastic_toml(tier)
        .replace(
            "name = \"inelastic\"",
            &format!("name = \"inelastic-{engine}\""),
        )
        .replace(
            "delta = 0.001\n",
            &format!("delta = 0.001\nengine = \"{engine}\"\n"),
        );
    match tier {
        Tier::Fast => toml,
        Tier::Full => toml
            .replace("realizations = 40\n", "realizations = 20\n")
            .replace("t_max = 256 }", "t_max = 64 }"),
    }
}

/// The step law past the hybrid engine's hand-off (t = 609-1218 on the paper's system,
/// by delta; before t = 1024 here, which `checks::late_hybrid` checks), run by
/// `engine`: the same seeds, so the two runs are the same realizations up to the
/// hand-off and statistically equal after it.
fn late_toml(tier: Tier, engine: &str) -> String {
    let (n, r) = match tier {
        Tier::Fast => (1_000, 4),
        Tier::Full => (5_000, 16),
    };
    format!(
        r#"version = 1
name = "late-{engine}"
description = "Step law to t = 2048, past the hybrid engine's hand-off"
[system]
n = {n}
[dynamics]
law = "step"
r0 = 0.1
delta = 0.004
engine = "{engine}"
[ensemble]
realizations = {r}
seed = 4848
blocks = 4
[observe]
times = {{ kind = "powers_of_two", t_max = 2048 }}
dt = 0
bins_per_octave = 4
"#
    )
}

fn inelastic_toml(tier: Tier) -> String {
    let (n, r, t_max) = match tier {
        Tier::Fast => (5_000, 8, 64),
        Tier::Full => (20_000, 40, 256),
    };
    format!(
        r#"version = 1
name = "inelastic"
description = "Step law in its sticky regime t_c << t << t1"
[system]
n = {n}
[dynamics]
law = "step"
r0 = 0.1
delta = 0.001
[ensemble]
realizations = {r}
seed = 9393
blocks = 8
[observe]
times = {{ kind = "powers_of_two", t_max = {t_max} }}
dt = 0
bins_per_octave = 4
"#
    )
}

/// The studies of a tier, in the order they run.
#[must_use]
pub fn studies(tier: Tier) -> Vec<ValidationStudy> {
    vec![
        ValidationStudy {
            name: "sticky",
            toml: sticky_toml(tier),
            evaluate: checks::sticky,
        },
        ValidationStudy {
            name: "haff",
            toml: haff_toml(tier),
            evaluate: checks::haff,
        },
        ValidationStudy {
            name: "inelastic",
            toml: inelastic_toml(tier),
            evaluate: checks::inelastic,
        },
        ValidationStudy {
            name: "inelastic-ghost",
            toml: inelastic_engine_toml(tier, "ghost"),
            evaluate: checks::inelastic_ghost,
        },
        ValidationStudy {
            name: "late-fast",
            toml: late_toml(tier, "fast"),
            evaluate: checks::none,
        },
        ValidationStudy {
            name: "late-hybrid",
            toml: late_toml(tier, "hybrid"),
            evaluate: checks::late_hybrid,
        },
        ValidationStudy {
            name: "soft",
            toml: crate::soft::gas_toml(tier, "soft"),
            evaluate: |_, _, _| Ok(Vec::new()),
        },
        ValidationStudy {
            name: "tabulated",
            toml: crate::soft::gas_toml(tier, "tabulated"),
            evaluate: crate::soft::soft_vs_tabulated,
        },
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_full_tier_ghost_engine_study_is_the_smaller_one() {
        let full = inelastic_engine_toml(Tier::Full, "ghost");
        assert!(full.contains("realizations = 20\n"), "{full}");
        assert!(full.contains("t_max = 64 }"), "{full}");
        assert!(full.contains("engine = \"ghost\""), "{full}");
        assert_eq!(
            inelastic_engine_toml(Tier::Fast, "ghost"),
            inelastic_toml(Tier::Fast)
                .replace("name = \"inelastic\"", "name = \"inelastic-ghost\"")
                .replace("delta = 0.001\n", "delta = 0.001\nengine = \"ghost\"\n")
        );
    }
}
