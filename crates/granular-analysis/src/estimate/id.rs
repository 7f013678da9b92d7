//! Typed names of the estimates: [`EstimateId`] (what is estimated) and [`Key`] (an
//! id, for per-case quantities with its case). `analysis.json` writes a key as its
//! stable text (`x1`, `t1[delta_0.004]`); code never spells those strings.
//!
//! Every estimate is declared once, as one [`Declaration`] (name, symbol, relation,
//! kind, the paper's value and the paper's own collapse form) in the family module that
//! makes it, as an associated constant of [`EstimateId`]:
//!
//! ```ignore
//! impl EstimateId {
//!     /// `x1` from the collapse over `delta`.
//!     pub const X1: EstimateId = EstimateId::declare(&Declaration {
//!         name: "x1",
//!         symbol: "x1",
//!         relation: "sigma(t,delta) = delta^2 f1(t delta^(2/x1)) at fixed m",
//!         kind: Kind::Exponent,
//!         paper: paper(3.00, Some(0.06), "eq. (5a), collapse of Fig. 2a"),
//!         form: None,
//!     });
//! }
//! ```
//!
//! and listed in its family's `ESTIMATES` ([`super::Family::estimates`]), which is how
//! [`EstimateId::all`] and [`EstimateId::from_name`] find it.

use serde::{Serialize, Serializer};

use super::Kind;

/// A value quoted by the paper (or a law it quotes), for the comparison column of the
/// report only: no estimate, fit range or figure region is computed from it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PaperValue {
    /// The value.
    pub value: f64,
    /// Its quoted uncertainty, if any.
    pub uncertainty: Option<f64>,
    /// Where it comes from.
    pub source: &'static str,
}

/// The paper's value for a [`Declaration`].
#[must_use]
pub const fn paper(
    value: f64,
    uncertainty: Option<f64>,
    source: &'static str,
) -> Option<PaperValue> {
    Some(PaperValue {
        value,
        uncertainty,
        source,
    })
}

/// Everything about one estimate, in one record.
#[derive(Debug, PartialEq)]
pub struct Declaration {
    /// The stable name in `analysis.json` (`x1`; per-case keys add `[case]`).
    pub name: &'static str,
    /// The symbol as the paper writes it (per-case crossovers add their `delta`).
    pub symbol: &'static str,
    /// The scaling relation it belongs to (for checks: the relation that should hold).
    pub relation: &'static str,
    /// Exponent, crossover, check or test.
    pub kind: Kind,
    /// The paper's value (comparison only).
    pub paper: Option<PaperValue>,
    /// For a test of the paper's own collapse: the scaling coefficients `(gx, gy)` of
    /// `X = ln x + gx ln p`, `Y = ln y + gy ln p` with the exponents the paper's figure
    /// uses. The test compares them with the data; no estimate or region is computed
    /// from them.
    pub form: Option<(f64, f64)>,
}

/// What an estimate is: a reference to its [`Declaration`]. Ids compare, order and
/// hash by name.
#[derive(Clone, Copy)]
pub struct EstimateId(&'static Declaration);

impl EstimateId {
    /// The id of a declaration (for the associated constants of the family modules).
    #[must_use]
    pub const fn declare(declaration: &'static Declaration) -> Self {
        EstimateId(declaration)
    }

    /// Every id, family by family in the order the families run.
    pub fn all() -> impl Iterator<Item = EstimateId> {
        super::FAMILIES
            .iter()
            .flat_map(|f| f.estimates.iter().copied())
    }

    /// The id with this stable name.
    #[must_use]
    pub fn from_name(name: &str) -> Option<EstimateId> {
        EstimateId::all().find(|i| i.name() == name)
    }

    /// Its declaration.
    #[must_use]
    pub fn declaration(self) -> &'static Declaration {
        self.0
    }

    /// The stable name in `analysis.json`.
    #[must_use]
    pub fn name(self) -> &'static str {
        self.0.name
    }

    /// The symbol as the paper writes it (per-case crossovers add their `delta`).
    #[must_use]
    pub fn symbol(self) -> &'static str {
        self.0.symbol
    }

    /// The scaling relation it belongs to (for checks: the relation that should hold).
    #[must_use]
    pub fn relation(self) -> &'static str {
        self.0.relation
    }

    /// Exponent, crossover, check or test.
    #[must_use]
    pub fn kind(self) -> Kind {
        self.0.kind
    }

    /// The paper's value (comparison only).
    #[must_use]
    pub fn paper(self) -> Option<PaperValue> {
        self.0.paper
    }

    /// The paper's own collapse form `(gx, gy)`, for a test of it.
    #[must_use]
    pub fn form(self) -> Option<(f64, f64)> {
        self.0.form
    }
}

impl PartialEq for EstimateId {
    fn eq(&self, other: &Self) -> bool {
        self.name() == other.name()
    }
}

impl Eq for EstimateId {}

impl PartialOrd for EstimateId {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for EstimateId {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.name().cmp(other.name())
    }
}

impl std::hash::Hash for EstimateId {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        self.name().hash(state);
    }
}

impl std::fmt::Debug for EstimateId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "EstimateId({})", self.name())
    }
}

impl std::fmt::Display for EstimateId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// An estimate's key: its id and, for per-case quantities (`t_c`, `t1`), its case.
///
/// ```
/// use granular_analysis::estimate::{EstimateId, Key};
/// assert_eq!(Key::from(EstimateId::X1).to_string(), "x1");
/// let k = Key::of_case(EstimateId::T1, "delta_0.004");
/// assert_eq!(k.to_string(), "t1[delta_0.004]");
/// assert_eq!(Key::parse("t1[delta_0.004]"), Some(k));
/// ```
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Key {
    /// What is estimated.
    pub id: EstimateId,
    /// The case, for per-case quantities.
    pub case: Option<String>,
}

impl Key {
    /// The key of a per-case quantity.
    #[must_use]
    pub fn of_case(id: EstimateId, case: &str) -> Self {
        Key {
            id,
            case: Some(case.to_string()),
        }
    }

    /// The key written as `name` or `name[case]`.
    #[must_use]
    pub fn parse(text: &str) -> Option<Key> {
        match text.split_once('[') {
            Some((name, rest)) => Some(Key::of_case(
                EstimateId::from_name(name)?,
                rest.strip_suffix(']')?,
            )),
            None => EstimateId::from_name(text).map(Key::from),
        }
    }
}

impl From<EstimateId> for Key {
    fn from(id: EstimateId) -> Self {
        Key { id, case: None }
    }
}

impl std::fmt::Display for Key {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.case {
            Some(c) => write!(f, "{}[{c}]", self.id),
            None => write!(f, "{}", self.id),
        }
    }
}

impl Serialize for Key {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl Serialize for EstimateId {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_estimate_is_declared_once_with_a_unique_name() {
        let all: Vec<EstimateId> = EstimateId::all().collect();
        assert_eq!(all.len(), 64);
        for (i, a) in all.iter().enumerate() {
            assert!(
                all[..i].iter().all(|b| b.name() != a.name()),
                "{a} declared twice"
            );
            assert_eq!(EstimateId::from_name(a.name()), Some(*a));
            // a test of the paper's collapse has the paper's form; nothing else does
            assert_eq!(a.form().is_some(), a.name().starts_with("paper_"), "{a}");
        }
        assert_eq!(EstimateId::from_name("x3"), None);
    }
}
