//! Which engine to run: [`EngineKind`], the one place that maps an engine's name to its
//! type ([`EngineKind::build`], [`EngineKind::build_for`]), and the names that were
//! retired.
//!
//! A name is read from a study file (`dynamics.engine`, through serde) and from the
//! command line (`--engine`, through [`std::str::FromStr`]); both refuse an unknown
//! name with the list of the known ones, and a retired one with what to use instead:
//!
//! ```
//! use granular_core::engine::EngineKind;
//! assert_eq!("ghost".parse::<EngineKind>(), Ok(EngineKind::Ghost));
//! assert_eq!(
//!     "runs".parse::<EngineKind>().unwrap_err(),
//!     "the runs engine was retired: use ghost (the same pass-through picture, faster) \
//!      or hybrid (the default)"
//! );
//! ```

use super::{Engine, fast, ghost, heap, hybrid, soft, sticky};
use crate::restitution::{Law, LawVisitor, Restitution};
use crate::ring::Ring;
use serde::{Deserialize, Serialize};

/// Which engine to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum EngineKind {
    /// The binary-heap engine with a total order of its entries ([`heap::Total`]).
    Reference,
    /// The straightforward binary-heap engine (the benchmarks' baseline).
    Heap,
    /// The tournament-tree engine.
    Fast,
    /// The ghost engine (elastic trains with kinetic envelopes).
    Ghost,
    /// The fast engine while trains are short, then the ghost engine (the default: the
    /// fastest exact engine over a whole run).
    #[default]
    Hybrid,
    /// Soft contacts in time steps (for `law = "soft"` only).
    Soft,
}

/// Engine names that were once valid, each with the message that refuses it.
const RETIRED: &[(&str, &str)] = &[(
    "runs",
    "the runs engine was retired: use ghost (the same pass-through picture, faster) or \
     hybrid (the default)",
)];

impl EngineKind {
    /// Every engine, in the order help texts and messages list them. A new engine is a
    /// variant, its [`EngineKind::name`], an entry here and an arm in
    /// [`EngineKind::build`]; command lines and configurations take it from there.
    pub const ALL: &'static [EngineKind] = &[
        EngineKind::Reference,
        EngineKind::Heap,
        EngineKind::Fast,
        EngineKind::Ghost,
        EngineKind::Hybrid,
        EngineKind::Soft,
    ];

    /// The name used on the command line and in files: `reference`, `heap`, `fast`,
    /// `ghost`, `hybrid` or `soft` (what [`Engine::name`] of the engine it builds
    /// returns; the sticky gas runs the `sticky` engine whatever the kind).
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            EngineKind::Reference => "reference",
            EngineKind::Heap => "heap",
            EngineKind::Fast => "fast",
            EngineKind::Ghost => "ghost",
            EngineKind::Hybrid => "hybrid",
            EngineKind::Soft => "soft",
        }
    }

    /// The names of all engines in words: `reference, heap, fast, ghost, hybrid or soft`.
    #[must_use]
    pub fn names() -> String {
        let names: Vec<&str> = Self::ALL.iter().map(|k| k.name()).collect();
        match names.split_last() {
            Some((last, [])) => (*last).to_string(),
            Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
            None => String::new(),
        }
    }

    /// The engine named `name`; for a name that is not one, the message that refuses
    /// it if it was retired (else `Ok(None)`).
    fn named(name: &str) -> Result<Option<Self>, &'static str> {
        if let Some((_, message)) = RETIRED.iter().find(|(n, _)| *n == name) {
            return Err(message);
        }
        Ok(Self::ALL.iter().copied().find(|k| k.name() == name))
    }

    /// Builds this engine on `ring` with the concrete law `law` and hands it to
    /// `visitor`, so the engine is monomorphized for the law. The one place that maps
    /// an engine name to its type. The soft engine runs no restitution law (it runs
    /// contact forces; see [`EngineKind::build_for`]).
    pub fn build<R: Restitution, V: EngineVisitor>(
        self,
        ring: Ring,
        law: R,
        visitor: V,
    ) -> Result<V::Output, BuildError> {
        Ok(match self {
            EngineKind::Reference => visitor.visit(heap::ReferenceEngine::with_order(ring, law)),
            EngineKind::Heap => visitor.visit(heap::HeapEngine::new(ring, law)),
            EngineKind::Fast => visitor.visit(fast::FastEngine::new(ring, law)),
            EngineKind::Ghost => visitor.visit(ghost::GhostEngine::new(ring, law)),
            EngineKind::Hybrid => visitor.visit(hybrid::HybridEngine::new(ring, law)),
            EngineKind::Soft => {
                return Err(BuildError::Unsupported {
                    engine: self.name(),
                    law: format!("{law:?}"),
                });
            }
        })
    }

    /// [`EngineKind::build`] for a law a configuration names: the sticky gas gets its
    /// own aggregation engine whatever the kind, the soft law the soft engine (and only
    /// it). An error for a law this engine cannot run.
    pub fn build_for<V: EngineVisitor>(
        self,
        ring: Ring,
        law: &Law,
        visitor: V,
    ) -> Result<V::Output, BuildError> {
        struct Concrete<V> {
            kind: EngineKind,
            ring: Ring,
            visitor: V,
        }
        impl<V: EngineVisitor> LawVisitor for Concrete<V> {
            type Output = Result<V::Output, BuildError>;
            fn visit<R: Restitution>(self, law: R) -> Self::Output {
                self.kind.build(self.ring, law, self.visitor)
            }
        }
        let unsupported = || BuildError::Unsupported {
            engine: self.name(),
            law: law.label(),
        };
        match law {
            Law::Sticky => Ok(visitor.visit(sticky::StickyEngine::new(ring))),
            Law::Soft(soft) if self == EngineKind::Soft => {
                match soft::SoftEngine::new(ring, *soft) {
                    Ok(engine) => Ok(visitor.visit(engine)),
                    Err(e) => Err(BuildError::Contact {
                        law: law.label(),
                        reason: e.to_string(),
                    }),
                }
            }
            _ => law
                .visit(Concrete {
                    kind: self,
                    ring,
                    visitor,
                })
                .unwrap_or_else(|| Err(unsupported())),
        }
    }
}

/// Why [`EngineKind::build_for`] built no engine.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BuildError {
    /// The engine does not run this law (the soft engine runs only `law = "soft"`, the
    /// event-driven engines every other law).
    #[error("the {engine} engine cannot run law {law}")]
    Unsupported {
        /// The engine's name.
        engine: &'static str,
        /// The law's label.
        law: String,
    },
    /// The soft contact law could not be set up.
    #[error("{law}: {reason}")]
    Contact {
        /// The law's label.
        law: String,
        /// What is wrong with it.
        reason: String,
    },
}

/// Something to do with an engine once it is built; see [`EngineKind::build`].
pub trait EngineVisitor {
    /// What the visit returns.
    type Output;
    /// Called with the engine.
    fn visit<E: Engine + Send + 'static>(self, engine: E) -> Self::Output;
}

impl std::str::FromStr for EngineKind {
    type Err = String;
    /// An engine by its [`EngineKind::name`] (see the module docs for the refusals).
    ///
    /// ```
    /// use granular_core::engine::EngineKind;
    /// assert_eq!("hybrid".parse::<EngineKind>(), Ok(EngineKind::Hybrid));
    /// assert_eq!(
    ///     "warp".parse::<EngineKind>().unwrap_err(),
    ///     "unknown engine 'warp' (expected reference, heap, fast, ghost, hybrid or soft)"
    /// );
    /// ```
    fn from_str(s: &str) -> Result<Self, String> {
        match Self::named(s) {
            Ok(Some(kind)) => Ok(kind),
            Ok(None) => Err(format!("unknown engine '{s}' (expected {})", Self::names())),
            Err(retired) => Err(retired.to_string()),
        }
    }
}

/// The names of [`EngineKind::ALL`], for serde's "unknown variant" message.
const NAMES: [&str; EngineKind::ALL.len()] = {
    let mut names = [""; EngineKind::ALL.len()];
    let mut i = 0;
    while i < names.len() {
        names[i] = EngineKind::ALL[i].name();
        i += 1;
    }
    names
};

/// From a name, as the derived implementation reads it (an unknown name gets serde's
/// "unknown variant" message with the list of names), except that a retired name is
/// refused with its own message.
impl<'de> Deserialize<'de> for EngineKind {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Name;
        impl serde::de::Visitor<'_> for Name {
            type Value = EngineKind;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                write!(f, "an engine name: {}", EngineKind::names())
            }
            fn visit_str<E: serde::de::Error>(self, s: &str) -> Result<EngineKind, E> {
                match EngineKind::named(s) {
                    Ok(Some(kind)) => Ok(kind),
                    Ok(None) => Err(E::unknown_variant(s, &NAMES)),
                    Err(retired) => Err(E::custom(retired)),
                }
            }
        }
        deserializer.deserialize_str(Name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Names round-trip through serde as the derived implementation wrote and read
    /// them; an unknown name gets serde's message, a retired one its own.
    #[test]
    fn names_through_serde() {
        #[derive(Debug, PartialEq, Serialize, Deserialize)]
        struct Holder {
            engine: EngineKind,
        }
        for &kind in EngineKind::ALL {
            let text = serde_json::to_string(&Holder { engine: kind }).unwrap();
            assert_eq!(text, format!("{{\"engine\":\"{}\"}}", kind.name()));
            assert_eq!(serde_json::from_str::<Holder>(&text).unwrap().engine, kind);
        }
        let e = serde_json::from_str::<Holder>(r#"{"engine":"warp"}"#).unwrap_err();
        assert!(
            e.to_string().starts_with(
                "unknown variant `warp`, expected one of `reference`, `heap`, `fast`, `ghost`, \
                 `hybrid`, `soft`"
            ),
            "{e}"
        );
        let e = serde_json::from_str::<Holder>(r#"{"engine":"runs"}"#).unwrap_err();
        assert!(e.to_string().starts_with(RETIRED[0].1), "{e}");
        assert_eq!("runs".parse::<EngineKind>(), Err(RETIRED[0].1.to_string()));
    }
}
