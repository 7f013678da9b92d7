//! A study's axes beside `delta`: several system sizes (`system.n` a list), several
//! `r0` (`dynamics.r0` a list) and the smooth law as a control of the step law
//! (`dynamics.smooth_control`), and the case names that say them.
//!
//! A study with one `n` and one `r0` keeps the names it always had (`delta_0.004`,
//! `sticky`). With several `r0` the step cases are `r0_0.3_delta_0.004` (smooth:
//! `smooth_r0_0.3_delta_0.004_chi_2`); with several `n` every case of one size is
//! prefixed by it, `n_100000_delta_0.004`, and the sticky control is one case per
//! size, `sticky_n_100000`, on the same initial states as the cases of that size.
//! Every case carries its `N` ([`Case::particles`]); its boxes default to its `N`, so
//! `observe.boxes` and `correlations.boxes` are refused with several sizes.

use std::fmt;

use serde::de::{self, Deserializer, SeqAccess, Unexpected, Visitor};
use serde::{Deserialize, Serialize};

use crate::config::{Case, ConfigError};

/// `system.n`: one number of particles or a list of them (one set of cases each).
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
#[serde(untagged)]
pub enum Sizes {
    /// One size (written back as a number).
    One(u64),
    /// Several sizes.
    Many(Vec<u64>),
}

impl Sizes {
    /// The sizes, in the order given.
    #[must_use]
    pub fn values(&self) -> Vec<u64> {
        match self {
            Sizes::One(n) => vec![*n],
            Sizes::Many(v) => v.clone(),
        }
    }

    /// The first size (the study's size when it has one); 0 for an empty list, which
    /// the configuration refuses.
    #[must_use]
    pub fn first(&self) -> u64 {
        self.values().first().copied().unwrap_or(0)
    }

    /// Whether more than one size is listed.
    #[must_use]
    pub fn several(&self) -> bool {
        self.values().len() > 1
    }

    /// Every size in range, listed once, at least one.
    pub(crate) fn check(&self) -> Result<(), ConfigError> {
        let v = self.values();
        if v.is_empty() {
            return Err(ConfigError(
                "system.n is empty: list at least one value".into(),
            ));
        }
        for (i, n) in v.iter().enumerate() {
            if !(2..=100_000_000).contains(n) {
                return Err(ConfigError(format!(
                    "system.n = {n} is out of range: 2 <= n <= 100000000"
                )));
            }
            if v[..i].contains(n) {
                return Err(ConfigError(format!("system.n lists {n} twice")));
            }
        }
        Ok(())
    }
}

impl From<u64> for Sizes {
    fn from(n: u64) -> Self {
        Sizes::One(n)
    }
}

/// Reads a number as before (`invalid value: integer `-5`, expected u64`) or a list.
impl<'de> Deserialize<'de> for Sizes {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Sizes;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                // as a plain number said it: a list is the exception
                f.write_str("u64")
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Sizes, E> {
                Ok(Sizes::One(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Sizes, E> {
                u64::try_from(v)
                    .map(Sizes::One)
                    .map_err(|_| E::invalid_value(Unexpected::Signed(v), &"u64"))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Sizes, A::Error> {
                let mut out = Vec::new();
                while let Some(n) = seq.next_element::<u64>()? {
                    out.push(n);
                }
                Ok(Sizes::Many(out))
            }
        }
        d.deserialize_any(V)
    }
}

/// `dynamics.smooth_control`: the smooth law `r = 1 - (1 - r0) min(1, (g/delta)^chi)`
/// at every `delta` of a step study, one more family beside the step law's (the
/// universality of the exponents in the form of the law).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SmoothControl {
    /// Its `r0`.
    pub r0: f64,
    /// Its exponent (`>= 1`).
    pub chi: f64,
}

impl SmoothControl {
    /// Checks the ranges, naming the key.
    pub(crate) fn check(&self) -> Result<(), ConfigError> {
        if !(0.0..=1.0).contains(&self.r0) {
            return Err(ConfigError(format!(
                "dynamics.smooth_control.r0 = {} is out of range: 0 <= r0 <= 1",
                self.r0
            )));
        }
        if !(self.chi.is_finite() && self.chi >= 1.0) {
            return Err(ConfigError(format!(
                "dynamics.smooth_control.chi = {} is out of range: chi >= 1, finite",
                self.chi
            )));
        }
        Ok(())
    }
}

/// The part of a step or smooth case's name that says its `r0`: empty when the study
/// has one `r0`, `r0_0.3_` when it has several.
#[must_use]
pub fn r0_part(several: bool, r0: f64) -> String {
    if several {
        format!("r0_{r0}_")
    } else {
        String::new()
    }
}

/// The cases of one size repeated for every size of `sizes`, each carrying its `N`:
/// unchanged names with one size, `n_<N>_<name>` (the sticky control `sticky_n_<N>`)
/// with several.
#[must_use]
pub fn over_sizes(cases: Vec<Case>, sizes: &Sizes) -> Vec<Case> {
    let sizes = sizes.values();
    if sizes.len() <= 1 {
        let n = sizes.first().copied().unwrap_or(0);
        return cases
            .into_iter()
            .map(|c| Case { particles: n, ..c })
            .collect();
    }
    let mut out = Vec::with_capacity(cases.len() * sizes.len());
    for &n in &sizes {
        for c in &cases {
            let name = if c.name == "sticky" {
                format!("sticky_n_{n}")
            } else {
                format!("n_{n}_{}", c.name)
            };
            out.push(Case {
                name,
                particles: n,
                ..c.clone()
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use crate::config::Config;
    use granular_core::restitution::Law;

    fn config(system: &str, dynamics: &str) -> Result<Config, String> {
        let text = format!(
            "version = 1\n[system]\n{system}\n[dynamics]\n{dynamics}\n[ensemble]\n\
             realizations = 2\nseed = 1\n[observe]\ntimes = {{ kind = \"powers_of_two\", t_max = 4 }}\n"
        );
        Config::from_toml(&text, "t.toml")
            .and_then(|c| c.resolve())
            .map_err(|e| e.0)
    }

    fn names(c: &Config) -> Vec<(String, u64)> {
        c.cases()
            .unwrap()
            .into_iter()
            .map(|c| (c.name, c.particles))
            .collect()
    }

    #[test]
    fn one_size_and_one_r0_keep_the_old_names() {
        let c = config(
            "n = 100",
            "law = \"step\"\nr0 = 0.1\ndelta = [0.01, 0.02]\nsticky_control = true",
        )
        .unwrap();
        let n: Vec<(String, u64)> = ["delta_0.01", "delta_0.02", "sticky"]
            .iter()
            .map(|s| (s.to_string(), 100))
            .collect();
        assert_eq!(names(&c), n);
        assert_eq!(c.observe.boxes, Some(100));
        // a one-element list is one size, but written as a list it stays one
        let l = config("n = [100]", "law = \"step\"\nr0 = [0.1]\ndelta = 0.01").unwrap();
        assert_eq!(names(&l), [("delta_0.01".to_string(), 100)]);
    }

    #[test]
    fn several_sizes_prefix_every_case_and_a_sticky_control_per_size() {
        let c = config(
            "n = [100, 300]",
            "law = \"step\"\nr0 = 0.1\ndelta = 0.01\nsticky_control = true",
        )
        .unwrap();
        assert_eq!(
            names(&c),
            [
                ("n_100_delta_0.01".to_string(), 100),
                ("sticky_n_100".to_string(), 100),
                ("n_300_delta_0.01".to_string(), 300),
                ("sticky_n_300".to_string(), 300),
            ]
        );
        // boxes follow each case's N: not filled into the configuration
        assert_eq!(c.observe.boxes, None);
        let again = Config::from_toml(&c.to_toml(), "resolved")
            .unwrap()
            .resolve()
            .unwrap();
        assert_eq!(again, c);
    }

    #[test]
    fn several_r0_and_the_smooth_control_name_their_cases() {
        let c = config(
            "n = 100",
            "law = \"step\"\nr0 = [0.1, 0.3]\ndelta = 0.01\nsmooth_control = { r0 = 0.1, chi = 2.0 }",
        )
        .unwrap();
        let cases = c.cases().unwrap();
        let n: Vec<&str> = cases.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(
            n,
            [
                "r0_0.1_delta_0.01",
                "r0_0.3_delta_0.01",
                "smooth_r0_0.1_delta_0.01_chi_2"
            ]
        );
        assert_eq!(
            cases[2].law,
            Law::Smooth {
                r0: 0.1,
                delta: 0.01,
                chi: 2.0
            }
        );
    }

    #[test]
    fn bad_sizes_and_controls_name_the_key() {
        let step = "law = \"step\"\nr0 = 0.1\ndelta = 0.01";
        let e = |s: &str, d: &str| config(s, d).unwrap_err();
        assert_eq!(
            e("n = []", step),
            "system.n is empty: list at least one value"
        );
        assert_eq!(e("n = [100, 100]", step), "system.n lists 100 twice");
        assert!(e("n = [100, 1]", step).starts_with("system.n = 1 is out of range"));
        assert!(e("n = -5", step).contains("invalid value: integer `-5`, expected u64"));
        assert_eq!(
            e("n = 100", "law = \"step\"\nr0 = [0.1, 0.1]\ndelta = 0.01"),
            "dynamics.r0 lists 0.1 twice"
        );
        assert!(
            e(
                "n = 100",
                &format!("{step}\nsmooth_control = {{ r0 = 0.1, chi = 0.5 }}")
            )
            .starts_with("dynamics.smooth_control.chi = 0.5 is out of range")
        );
        assert!(
            e(
                "n = 100",
                "law = \"smooth\"\nr0 = 0.1\nchi = 2.0\ndelta = 0.01\nsmooth_control = { r0 = 0.1, chi = 2.0 }"
            )
            .starts_with("dynamics.smooth_control is used only by law \"step\"")
        );
    }
}
