//! Families of cases: cases whose laws differ only in `delta`, analysed together.
//!
//! The paper's family is the step law at one `r0` over several `delta`. A study may hold
//! several families, e.g. soft contacts at `chi = 1/5, 1, 2`, each over several
//! `delta` (the `chi` preset). [`StudyData::step_cases`] takes the step
//! family, or, without step cases, the largest other family; [`families`] lists them
//! all, and `granular analyze` / `granular figures` write one analysis and one set of
//! figures per family under `DIR/families/<key>/` when there is more than one.

use granular_core::restitution::Law;

use super::text::key_number;
use super::{CaseData, StudyData};

/// One family of cases.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseFamily {
    /// Directory name, e.g. `soft_chi_0.2`.
    pub key: String,
    /// Its cases, in study order.
    pub cases: Vec<String>,
}

/// The family key of a case with a velocity scale (`step_r0_0.1`, `soft_chi_0.2`);
/// `None` for laws without one.
#[must_use]
pub fn key(case: &CaseData) -> Option<String> {
    let part = |name: &str, v: Option<f64>| {
        v.map_or(String::new(), |v| format!("_{name}_{}", key_number(v)))
    };
    let chi = part("chi", case.chi());
    match case.law {
        Law::Step { r0, .. } => Some(format!("step{}", part("r0", Some(r0)))),
        Law::Smooth { r0, .. } => Some(format!("smooth{}{chi}", part("r0", Some(r0)))),
        Law::Soft(_) => case.delta().map(|_| format!("soft{chi}")),
        Law::Tabulated(_) => case.delta().map(|_| format!("tabulated{chi}")),
        Law::Constant { .. } | Law::Sticky => None,
    }
}

/// The families of `data`, in the order their first case appears.
#[must_use]
pub fn families(data: &StudyData) -> Vec<CaseFamily> {
    let mut out: Vec<CaseFamily> = Vec::new();
    for c in &data.cases {
        let Some(k) = key(c) else { continue };
        match out.iter_mut().find(|f| f.key == k) {
            Some(f) => f.cases.push(c.name.clone()),
            None => out.push(CaseFamily {
                key: k,
                cases: vec![c.name.clone()],
            }),
        }
    }
    out
}

/// The cases of the largest family (the first of equal size), with their `delta`,
/// sorted by `delta`.
#[must_use]
pub fn largest(data: &StudyData) -> Vec<(&CaseData, f64)> {
    let fams = families(data);
    let Some(best) = fams.iter().fold(None::<&CaseFamily>, |b, f| match b {
        Some(b) if b.cases.len() >= f.cases.len() => Some(b),
        _ => Some(f),
    }) else {
        return Vec::new();
    };
    let mut out: Vec<(&CaseData, f64)> = data
        .cases
        .iter()
        .filter(|c| best.cases.contains(&c.name))
        .filter_map(|c| {
            c.delta()
                .filter(|d| *d > 0.0 && d.is_finite())
                .map(|d| (c, d))
        })
        .collect();
    out.sort_by(|a, b| a.1.total_cmp(&b.1));
    out
}

/// The study restricted to the cases named.
#[must_use]
pub fn subset(data: &StudyData, names: &[String]) -> StudyData {
    StudyData {
        cases: data
            .cases
            .iter()
            .filter(|c| names.contains(&c.name))
            .cloned()
            .collect(),
        dt: data.dt,
        schedule_dt: data.schedule_dt,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn soft_cases_group_by_chi_and_sort_by_delta() {
        use granular_core::engine::soft::{SoftLaw, SoftSettings};
        use granular_ensemble::config::ContactScale;
        let scales = [
            (0.2, 0.02),
            (0.2, 0.01),
            (1.0, 0.01),
            (1.0, 0.02),
            (1.0, 0.04),
        ];
        let cases = scales
            .iter()
            .map(|&(chi, delta)| {
                let law = SoftLaw::from_chi_delta(chi, delta, &SoftSettings::default()).unwrap();
                let mut c =
                    CaseData::empty(&format!("soft_chi_{chi}_delta_{delta}"), Law::Soft(law));
                c.contact = Some(ContactScale { chi, delta });
                c
            })
            .collect();
        let data = StudyData {
            cases,
            dt: Some(1.0),
            schedule_dt: None,
        };
        let f = families(&data);
        assert_eq!(f.len(), 2);
        assert_eq!(f[0].key, "soft_chi_0.2");
        assert_eq!(f[1].cases.len(), 3);
        let big = largest(&data);
        let deltas: Vec<f64> = big.iter().map(|(_, d)| *d).collect();
        assert_eq!(deltas, [0.01, 0.02, 0.04]);
        // without step cases, the paper's family is the largest soft family
        assert_eq!(data.step_cases().len(), 3);
        assert_eq!(subset(&data, &f[0].cases).step_cases().len(), 2);
        // a tabulated case belongs to the family of the contact it measures; one
        // given by points has no delta, hence no family
        let mut tab = CaseData::empty(
            "tabulated_chi_2_delta_0.5",
            Law::Tabulated(
                granular_core::restitution::Tabulated::new(&[0.1, 1.0], &[0.9, 0.5]).unwrap(),
            ),
        );
        assert_eq!(key(&tab), None);
        tab.contact = Some(ContactScale {
            chi: 2.0,
            delta: 0.5,
        });
        assert_eq!(key(&tab).as_deref(), Some("tabulated_chi_2"));
        let step = CaseData::empty(
            "delta_0.004",
            Law::Step {
                r0: 0.1,
                delta: 0.004,
            },
        );
        assert_eq!(key(&step).as_deref(), Some("step_r0_0.1"));
    }
}
