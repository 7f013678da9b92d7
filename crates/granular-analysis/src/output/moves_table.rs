//! The table "which choice moves what": for every estimate a coarse-graining variant
//! moves, its shift under each variant in units of its statistical error, and the
//! choice (rule or coarse graining) that moves it most; and every estimate no variant
//! moves, with the choices it depends on that no variant varies.

use serde::Serialize;

use granular_observe::rates::Variant;

use super::Row;
use crate::data::StudyData;
use crate::data::variants::describe;
use crate::estimate::Key;
use crate::estimate::systematic::{ChoiceKind, Shift};

/// A coarse-graining variant the study lists (`[observe.variants]`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CoarseVariant {
    /// Its name (`tables/<case>/variants/<name>/`).
    pub name: String,
    /// What it changes, against the nominal choice.
    pub description: String,
    /// The cases that have none of its tables (neither in the accumulator states nor
    /// under `tables/<case>/variants/<name>/`): not measured there, so the estimates
    /// over those cases have no value under it.
    pub not_measured: Vec<String>,
    /// Whether any case has its tables.
    pub measured: bool,
}

impl CoarseVariant {
    /// `variant` as `data` holds it, among the cases of `data`.
    #[must_use]
    pub fn of(variant: Variant, data: &StudyData) -> Self {
        let not_measured: Vec<String> = (data.cases.iter())
            .filter(|c| c.variant_tables(variant).is_none())
            .map(|c| c.name.clone())
            .collect();
        CoarseVariant {
            name: variant.name(),
            description: describe(variant, data.dt),
            measured: not_measured.len() < data.cases.len(),
            not_measured,
        }
    }
}

/// One estimate's shift under one choice.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MoveCell {
    /// The choice.
    pub choice: String,
    /// Rule or coarse graining.
    pub kind: ChoiceKind,
    /// The shift (alternative minus nominal).
    pub shift: f64,
    /// The shift in units of the estimate's statistical error (`None` without one).
    pub sigmas: Option<f64>,
}

impl MoveCell {
    fn of(s: &Shift, stat: Option<f64>) -> Self {
        MoveCell {
            choice: s.choice.clone(),
            kind: s.kind,
            shift: s.shift,
            sigmas: stat
                .filter(|u| *u > 0.0 && u.is_finite())
                .map(|u| s.shift / u),
        }
    }
}

/// One estimate that a coarse-graining variant moves.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MoveRow {
    /// The estimate.
    pub id: Key,
    /// Its symbol.
    pub symbol: String,
    /// Its value.
    pub value: Option<f64>,
    /// Its statistical error.
    pub stat: Option<f64>,
    /// The shift under each coarse-graining variant, in [`MovesTable::choices`] order
    /// (`None`: the variant gives no value, or was not measured:
    /// [`CoarseVariant::measured`]).
    pub coarse: Vec<Option<MoveCell>>,
    /// The largest shift under a rule variant.
    pub rules: Option<MoveCell>,
    /// The largest shift of all: the choice that moves it most.
    pub most: Option<MoveCell>,
}

/// An estimate that no variant moves.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Unmoved {
    /// The estimate.
    pub id: Key,
    /// Its symbol.
    pub symbol: String,
    /// Alternatives that gave a value (all equal to the nominal one).
    pub alternatives: usize,
    /// Every choice it depends on.
    pub depends: Vec<String>,
    /// Those of them that no variant varies.
    pub unvaried: Vec<String>,
}

/// The table "which choice moves what".
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MovesTable {
    /// The coarse-graining variants the study lists, in its order (measured or not).
    pub choices: Vec<CoarseVariant>,
    /// The estimates a coarse-graining variant moves, in the report's order.
    pub rows: Vec<MoveRow>,
    /// The estimates with a value that no variant (rule or coarse graining) moves.
    pub unmoved: Vec<Unmoved>,
    /// The estimates that rule variants move but no coarse-graining variant does.
    pub rules_only: Vec<Key>,
}

/// The table from the rows of the exponent table.
#[must_use]
pub fn moves_table(rows: &[Row], choices: Vec<CoarseVariant>) -> MovesTable {
    let mut table = MovesTable {
        choices,
        rows: Vec::new(),
        unmoved: Vec::new(),
        rules_only: Vec::new(),
    };
    for r in rows.iter().filter(|r| r.value.is_some()) {
        let shifts = &r.systematic_shifts;
        let moved = |k: ChoiceKind| shifts.iter().any(|s| s.kind == k && s.shift != 0.0);
        if moved(ChoiceKind::CoarseGraining) {
            table.rows.push(move_row(r, &table.choices));
        } else if moved(ChoiceKind::Rule) {
            table.rules_only.push(r.id.clone());
        } else {
            table.unmoved.push(Unmoved {
                id: r.id.clone(),
                symbol: r.symbol.clone(),
                alternatives: shifts.len(),
                depends: r.systematic_depends.clone(),
                unvaried: r.systematic_unvaried.clone(),
            });
        }
    }
    table
}

fn move_row(r: &Row, choices: &[CoarseVariant]) -> MoveRow {
    let largest = |k: Option<ChoiceKind>| {
        r.systematic_shifts
            .iter()
            .filter(|s| k.is_none_or(|k| s.kind == k))
            .max_by(|a, b| a.shift.abs().total_cmp(&b.shift.abs()))
            .map(|s| MoveCell::of(s, r.uncertainty))
    };
    MoveRow {
        id: r.id.clone(),
        symbol: r.symbol.clone(),
        value: r.value,
        stat: r.uncertainty,
        coarse: choices
            .iter()
            .map(|c| {
                (r.systematic_shifts.iter())
                    .find(|s| s.kind == ChoiceKind::CoarseGraining && s.choice == c.name)
                    .map(|s| MoveCell::of(s, r.uncertainty))
            })
            .collect(),
        rules: largest(Some(ChoiceKind::Rule)),
        most: largest(None).filter(|m| m.shift != 0.0),
    }
}
