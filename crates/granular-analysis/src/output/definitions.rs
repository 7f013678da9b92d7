//! The report's table of the crossover times by definition: `t_c`, `t1`, `t_f` and
//! `t_P` of every case under each alternative rule that defines them another way
//! ([`crate::estimate::systematic::definitions`]), beside the nominal definition. The
//! spread along a row is part of the time's systematic error; the table shows which
//! definition makes it.

use std::fmt::Write;

use super::{AnalysisOutput, Row};
use crate::data::text::short;
use crate::estimate::claims::pm;
use crate::estimate::systematic::{ALTERNATIVE_RULES, ChoiceKind, definitions, nominal_definition};
use crate::estimate::{EstimateId, Kind};

/// The crossover times the table shows, in its order.
const TIMES: [EstimateId; 4] = [
    EstimateId::TC,
    EstimateId::T1,
    EstimateId::TF,
    EstimateId::POROD_BREAKDOWN,
];

/// The value of `r` under the rule named `rule`: its nominal value plus the shift
/// recorded under the rule, `—` where the rule gave none.
fn under(r: &Row, rule: &str) -> String {
    let shift = (r.systematic_shifts.iter())
        .find(|s| s.kind == ChoiceKind::Rule && s.choice == rule)
        .map(|s| s.shift);
    match (r.value, shift) {
        (Some(v), Some(s)) => four(v + s),
        _ => "—".into(),
    }
}

/// `v` to four significant digits (`190.4`, `21.52`, `6.847`).
fn four(v: f64) -> String {
    if !v.is_finite() || v == 0.0 {
        return short(v);
    }
    let digits = (3 - v.abs().log10().floor() as i32).max(0);
    format!("{v:.*}", digits as usize)
}

/// The section's markdown, empty when no crossover time was estimated.
#[must_use]
pub fn section(out: &AnalysisOutput) -> String {
    tables(&out.rows)
}

/// The tables of [`section`] from the report's rows.
fn tables(all: &[Row]) -> String {
    let mut s = String::new();
    for id in TIMES {
        let rows: Vec<&Row> = (all.iter())
            .filter(|r| r.kind == Kind::Crossover && r.id.id == id && r.value.is_some())
            .collect();
        let defs: Vec<(&str, String)> = (ALTERNATIVE_RULES.iter())
            .flat_map(|rule| {
                definitions(rule)
                    .into_iter()
                    .filter(|(of, _)| *of == id)
                    .map(|(_, words)| (rule.name, words))
            })
            .collect();
        let Some(nominal) = nominal_definition(id) else {
            continue;
        };
        if rows.is_empty() || defs.is_empty() {
            continue;
        }
        if s.is_empty() {
            s.push_str("## Crossover times by definition\n\n");
            s.push_str("Each crossover time under the nominal definition (with its statistical error) and under every other definition the alternative rules give it, on the same data. The spread along a row is in the time's systematic error (*syst*: the largest shift under any rule or coarse-graining variant, so it may be set by a choice outside this table).\n\n");
        }
        let _ = writeln!(s, "**{}**\n", id.symbol());
        let mut head = vec![format!("case ({nominal})")];
        head.extend(defs.iter().map(|(_, words)| words.clone()));
        head.push("syst".into());
        let _ = writeln!(s, "| {} |", head.join(" | "));
        let _ = writeln!(s, "|{}", " --- |".repeat(head.len()));
        for r in rows {
            let mut cells = vec![format!("{}: {}", r.symbol, pm(r.value, r.uncertainty))];
            cells.extend(defs.iter().map(|(rule, _)| under(r, rule)));
            cells.push(r.systematic.map_or("—".into(), four));
            let _ = writeln!(s, "| {} |", cells.join(" | "));
        }
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimate::claims::Measured;
    use crate::estimate::jackknife::Uncertainties;
    use crate::estimate::systematic::{Shift, Systematic};
    use crate::estimate::{Estimate, Key};
    use crate::regime::AnalysisConfig;

    #[test]
    fn each_definition_is_a_column_with_the_value_under_it() {
        let key = Key::of_case(EstimateId::T1, "delta_0.008");
        let mut e = Estimate::new(key.clone(), "test");
        e.symbol = "t1(delta=0.008)".into();
        e.set(115.4, 2.0);
        let shift = |rule: usize, by: f64| Shift {
            choice: ALTERNATIVE_RULES[rule].name.to_string(),
            kind: ChoiceKind::Rule,
            shift: by,
        };
        let at = |name: &str| {
            (ALTERNATIVE_RULES.iter())
                .position(|r| r.name == name)
                .unwrap_or(usize::MAX)
        };
        let knee = at("t1 at the knee of sigma (the threshold crossing)");
        let third = at("t1 where sigma stays below delta^2/3 (delta^2)");
        let syst = Systematic {
            id: key,
            shift: Some(40.0),
            by: None,
            variants: 2,
            shifts: vec![shift(third, 40.0), shift(knee, -10.6)],
            depends: Vec::new(),
            unvaried: Vec::new(),
        };
        let cfg = AnalysisConfig::default();
        let m = Measured {
            estimate: &e,
            stat: Some(2.2),
            syst: Some(40.0),
        };
        let unc = Uncertainties {
            items: Vec::new(),
            replicas: 0,
        };
        let row = crate::output::row(&m, &[], &unc, &[syst], &cfg);
        let text = tables(&[row]);
        assert!(
            text.starts_with("## Crossover times by definition"),
            "{text}"
        );
        assert!(
            text.contains("| case (sigma = delta^2, m_ref = 19) | sigma = 0.3333 delta^2 | sigma = 3 delta^2 | knee | m_ref = 10 | m_ref = 38 | syst |"),
            "{text}"
        );
        // the rules that gave no value read as a dash
        assert!(
            text.contains("| t1(delta=0.008): 115.4 ± 2.2 | 155.4 | — | 104.8 | — | — | 40.00 |"),
            "{text}"
        );
        // no t_c, t_f or t_P rows: no table of theirs
        assert!(!text.contains("**t_c**"), "{text}");
        assert!(tables(&[]).is_empty());
        assert_eq!(
            [four(21.5221), four(190.41), four(6.84741), four(12345.6)],
            ["21.52", "190.4", "6.847", "12346"]
        );
    }
}
