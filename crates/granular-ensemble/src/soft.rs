//! `law = "soft"` and `law = "tabulated"` in a configuration.
//!
//! ```toml
//! [dynamics]
//! law = "soft"              # the soft engine (engine = "soft", the default for this law)
//! chi = [0.2, 1.0, 2.0]     # 1 - r ≈ (v/delta)^chi at small v; one case per (chi, delta)
//! delta = 0.02
//!
//! [dynamics.soft]           # all optional; defaults shown
//! a = 1.5                   # elastic exponent (Hertz); b = (chi (a+1) + a - 1)/2
//! contact_time = 0.01       # elastic contact duration at unit approach speed (sets k)
//! diameter = 0.05           # the largest overlap allowed
//! steps_per_contact = 40    # the accuracy parameter, >= 16
//! elastic_restitution = 0.9 # contacts with r >= this count as elastic
//! # b = 0.5, k = 3e5, gamma = 2e3   # an explicit force instead of chi and delta (one case)
//! ```
//!
//! `law = "tabulated"` runs an event-driven engine with `r(g)` interpolated between
//! points: either `points = [[g, r], ...]`, or the two-body curve of the soft contact
//! given exactly as for `law = "soft"` (chi, delta and `[dynamics.soft]`), measured with
//! the soft engine when the study is set up
//! ([`granular_core::engine::soft::two_body::tabulate`], 48 points).

use crate::config::{Case, ConfigError, ContactScale, DynamicsConfig, OneOrMany};
use granular_core::engine::EngineKind;
use granular_core::engine::soft::contact::{Contact, ContactError};
use granular_core::engine::soft::two_body::tabulate;
use granular_core::engine::soft::{SoftLaw, SoftSettings};
use granular_core::restitution::{Law, LawKind, Tabulated};
use serde::{Deserialize, Serialize};

/// Points of a table measured from a soft contact.
pub const TABLE_POINTS: usize = 48;

/// `[dynamics.soft]`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SoftConfig {
    /// Elastic exponent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub a: Option<f64>,
    /// Damping exponent (explicit force).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub b: Option<f64>,
    /// Stiffness (explicit force).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k: Option<f64>,
    /// Damping constant (explicit force).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gamma: Option<f64>,
    /// Elastic contact duration at unit approach speed (with chi and delta).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact_time: Option<f64>,
    /// Particle diameter: the largest overlap allowed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub diameter: Option<f64>,
    /// Time steps per contact.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steps_per_contact: Option<f64>,
    /// Restitution from which a contact counts as elastic.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub elastic_restitution: Option<f64>,
}

impl SoftConfig {
    fn explicit(&self) -> bool {
        self.b.is_some() || self.k.is_some() || self.gamma.is_some()
    }

    fn settings(&self) -> SoftSettings {
        let d = SoftSettings::default();
        SoftSettings {
            a: self.a.unwrap_or(d.a),
            contact_time: self.contact_time.unwrap_or(d.contact_time),
            diameter: self.diameter.unwrap_or(d.diameter),
            steps_per_contact: self.steps_per_contact.unwrap_or(d.steps_per_contact),
            elastic_restitution: self.elastic_restitution.unwrap_or(d.elastic_restitution),
        }
    }
}

fn err<T>(msg: impl Into<String>) -> Result<T, ConfigError> {
    Err(ConfigError(msg.into()))
}

/// Where a soft-contact parameter lives in the file: `chi` and `delta` in
/// `[dynamics]`, the rest in `[dynamics.soft]`.
#[must_use]
pub fn key_prefix(key: &str) -> &'static str {
    match key {
        "a"
        | "b"
        | "k"
        | "gamma"
        | "contact_time"
        | "diameter"
        | "steps_per_contact"
        | "elastic_restitution" => "dynamics.soft.",
        _ => "dynamics.",
    }
}

fn contact_error(e: &ContactError) -> ConfigError {
    ConfigError(format!("{}{e}", key_prefix(e.key)))
}

/// Checks the keys of a soft or tabulated law and fills the defaults.
pub(crate) fn resolve(d: &mut DynamicsConfig) -> Result<(), ConfigError> {
    let law = d.law.name();
    let unused = |key: &str, present: bool| {
        if present {
            err(format!(
                "dynamics.{key} is not used by law \"{law}\"; remove it"
            ))
        } else {
            Ok(())
        }
    };
    unused("r", d.r.is_some())?;
    unused("r0", d.r0.is_some())?;
    if d.law == LawKind::Soft {
        unused("points", d.points.is_some())?;
        match d.engine {
            None | Some(EngineKind::Soft) => d.engine = Some(EngineKind::Soft),
            Some(other) => {
                return err(format!(
                    "dynamics.engine = \"{}\" cannot run law \"soft\": contact forces need \
                     engine = \"soft\" (the default for this law)",
                    other.name()
                ));
            }
        }
    } else if d.points.is_some() {
        for (key, present) in [
            ("chi", d.chi.is_some()),
            ("delta", d.delta.is_some()),
            ("soft", d.soft.is_some()),
        ] {
            if present {
                return err(format!(
                    "dynamics.{key} is not used with dynamics.points: a table is either \
                     points or the curve of a soft contact"
                ));
            }
        }
        return Ok(());
    }
    let (chi, delta) = (d.chi.is_some(), d.delta.is_some());
    d.soft
        .get_or_insert_with(SoftConfig::default)
        .resolve(law, chi, delta)
}

impl SoftConfig {
    /// Checks `[dynamics.soft]` of a soft contact (an explicit force, or `chi` and
    /// `delta`, whose presence is given) and fills the defaults.
    fn resolve(&mut self, law: &str, chi: bool, delta: bool) -> Result<(), ConfigError> {
        let soft = self;
        if soft.explicit() {
            for key in ["b", "k", "gamma"] {
                let present = match key {
                    "b" => soft.b.is_some(),
                    "k" => soft.k.is_some(),
                    _ => soft.gamma.is_some(),
                };
                if !present {
                    return err(format!(
                        "dynamics.soft.{key} is required with an explicit force (b, k and gamma)"
                    ));
                }
            }
            for (key, present) in [
                ("chi", chi),
                ("delta", delta),
                ("soft.contact_time", soft.contact_time.is_some()),
            ] {
                if present {
                    return err(format!(
                        "dynamics.{key} is not used with an explicit force (dynamics.soft.b, k, \
                     gamma); give either chi and delta or the force"
                    ));
                }
            }
        } else {
            for (key, present) in [("chi", chi), ("delta", delta)] {
                if !present {
                    return err(format!(
                        "dynamics.{key} is required by law \"{law}\" (or an explicit force: \
                     dynamics.soft.b, k and gamma)"
                    ));
                }
            }
            let s = SoftSettings::default();
            soft.contact_time.get_or_insert(s.contact_time);
        }
        let s = SoftSettings::default();
        soft.a.get_or_insert(s.a);
        soft.diameter.get_or_insert(s.diameter);
        soft.steps_per_contact.get_or_insert(s.steps_per_contact);
        soft.elastic_restitution
            .get_or_insert(s.elastic_restitution);
        Ok(())
    }
}

type List<'a> = &'a dyn Fn(&str, &Option<OneOrMany>) -> Result<Vec<f64>, ConfigError>;

/// A soft law of a configuration with its case-name stem and, when given by `chi` and
/// `delta`, those values.
type SoftCase = (String, Option<ContactScale>, SoftLaw);

/// The soft laws of a (resolved) soft or tabulated configuration, with their case-name
/// stems: one per (chi, delta), or the explicit force.
fn soft_laws(d: &DynamicsConfig, list: List<'_>) -> Result<Vec<SoftCase>, ConfigError> {
    let soft = d.soft.clone().unwrap_or_default();
    let settings = soft.settings();
    let fmt = |v: f64| format!("{v}");
    if soft.explicit() {
        let c = Contact {
            a: settings.a,
            b: soft.b.unwrap_or(f64::NAN),
            k: soft.k.unwrap_or(f64::NAN),
            gamma: soft.gamma.unwrap_or(f64::NAN),
        };
        let law = SoftLaw::with_contact(c, &settings).map_err(|e| contact_error(&e))?;
        return Ok(vec![(String::new(), None, law)]);
    }
    let mut out = Vec::new();
    for chi in list("chi", &d.chi)? {
        for delta in list("delta", &d.delta)? {
            let law =
                SoftLaw::from_chi_delta(chi, delta, &settings).map_err(|e| contact_error(&e))?;
            let stem = format!("_chi_{}_delta_{}", fmt(chi), fmt(delta));
            out.push((stem, Some(ContactScale { chi, delta }), law));
        }
    }
    Ok(out)
}

/// The cases of a (resolved) soft or tabulated configuration.
pub(crate) fn cases(d: &DynamicsConfig, list: List<'_>) -> Result<Vec<Case>, ConfigError> {
    if d.law == LawKind::Tabulated
        && let Some(points) = &d.points
    {
        let g: Vec<f64> = points.iter().map(|p| p[0]).collect();
        let r: Vec<f64> = points.iter().map(|p| p[1]).collect();
        let t = Tabulated::new(&g, &r).map_err(|e| ConfigError(format!("dynamics.points: {e}")))?;
        return Ok(vec![Case {
            name: "tabulated".into(),
            law: Law::Tabulated(t),
            contact: None,
            particles: 0, // each size's, from Config::cases
        }]);
    }
    let mut cases = Vec::new();
    for (stem, contact, law) in soft_laws(d, list)? {
        let case = if d.law == LawKind::Soft {
            Case {
                name: format!("soft{stem}"),
                law: Law::Soft(law),
                contact,
                particles: 0,
            }
        } else {
            let t = tabulate(&law, TABLE_POINTS).map_err(|e| {
                ConfigError(format!(
                    "dynamics: the two-body restitution of the soft contact could not be \
                     tabulated: {e}"
                ))
            })?;
            Case {
                name: format!("tabulated{stem}"),
                law: Law::Tabulated(t),
                contact,
                particles: 0,
            }
        };
        cases.push(case);
    }
    Ok(cases)
}

#[cfg(test)]
mod tests {
    use crate::config::Config;
    use granular_core::engine::EngineKind;
    use granular_core::restitution::{Law, Restitution};

    fn config(dynamics: &str) -> Result<Config, String> {
        let text = format!(
            "version = 1\n[system]\nn = 100\n[dynamics]\n{dynamics}\n[ensemble]\nrealizations = 2\n\
             seed = 1\n[observe]\ntimes = {{ kind = \"powers_of_two\", t_max = 4 }}\n"
        );
        Config::from_toml(&text, "t.toml")
            .and_then(|c| c.resolve())
            .map_err(|e| e.0)
    }

    #[test]
    fn soft_cases_one_per_chi_and_delta_with_defaults_filled() {
        let c = config("law = \"soft\"\nchi = [0.2, 2.0]\ndelta = [0.01, 0.02]").unwrap();
        assert_eq!(c.dynamics.engine, Some(EngineKind::Soft));
        let s = c.dynamics.soft.clone().unwrap();
        assert_eq!(
            (s.a, s.contact_time, s.diameter),
            (Some(1.5), Some(0.01), Some(0.05))
        );
        let cases = c.cases().unwrap();
        let names: Vec<&str> = cases.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "soft_chi_0.2_delta_0.01",
                "soft_chi_0.2_delta_0.02",
                "soft_chi_2_delta_0.01",
                "soft_chi_2_delta_0.02"
            ]
        );
        let Law::Soft(l) = cases[3].law else {
            panic!("not soft")
        };
        assert!((l.chi() - 2.0).abs() < 1e-12);
        assert!((l.delta().unwrap() - 0.02).abs() < 1e-12);
        // the resolved file runs again as the same study
        let again = Config::from_toml(&c.to_toml(), "resolved")
            .unwrap()
            .resolve()
            .unwrap();
        assert_eq!(again, c);
        assert_eq!(again.cases().unwrap(), cases);
    }

    #[test]
    fn an_explicit_force_is_one_case() {
        let c = config("law = \"soft\"\n[dynamics.soft]\na = 1.0\nb = 0.0\nk = 1e5\ngamma = 10.0")
            .unwrap();
        let cases = c.cases().unwrap();
        assert_eq!(cases.len(), 1);
        assert_eq!(cases[0].name, "soft");
        let Law::Soft(l) = cases[0].law else {
            panic!("not soft")
        };
        assert_eq!(l.chi(), 0.0); // the linear spring-dashpot: constant r
        assert_eq!(l.delta(), None);
    }

    #[test]
    fn tabulated_from_a_soft_contact_or_from_points() {
        let c = config("law = \"tabulated\"\nchi = 2.0\ndelta = 0.5").unwrap();
        assert_eq!(c.dynamics.engine, Some(EngineKind::Hybrid));
        let cases = c.cases().unwrap();
        assert_eq!(cases[0].name, "tabulated_chi_2_delta_0.5");
        // the contact it tabulates, as given (the points do not say)
        let contact = cases[0].contact.expect("a contact");
        assert_eq!((contact.chi, contact.delta), (2.0, 0.5));
        let Law::Tabulated(t) = cases[0].law else {
            panic!("not tabulated")
        };
        assert_eq!(t.len(), super::TABLE_POINTS);
        // below the slowest point (1 - r = 0.01 at v = delta/10) the tail is the exact
        // power v^chi, its amplitude that of the slowest point: 1 - r ≈ (v/delta)^2 up
        // to the O(beta^2) term of the measured curve there (1.6%)
        let (a, b) = (1.0 - t.coefficient(0.005), 1.0 - t.coefficient(0.0025));
        assert!((a / b - 4.0).abs() < 1e-9, "{a} / {b}");
        assert!((a / 1e-4 - 1.0).abs() < 0.03, "{a}");
        let c = config("law = \"tabulated\"\npoints = [[0.01, 0.9], [0.1, 0.5]]").unwrap();
        assert!(c.dynamics.soft.is_none());
        assert_eq!(c.cases().unwrap()[0].name, "tabulated");
        assert_eq!(c.cases().unwrap()[0].contact, None);
    }
}
