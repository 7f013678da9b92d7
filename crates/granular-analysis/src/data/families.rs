//! Families of cases: cases whose laws differ only in `delta`, analysed together.
//!
//! The paper's family is the step law at one `r0` over several `delta`. A study may hold
//! several families, e.g. soft contacts at `chi = 1/5, 1, 2`, each over several
//! `delta` (the `chi` preset), the step law at several `r0` (the `universality` preset)
//! or at several `N` (the `finite-size` preset). [`StudyData::step_cases`] takes the step
//! family, or, without step cases, the largest other family; [`families`] lists them
//! all, and `granular analyze` / `granular figures` write one analysis and one set of
//! figures per family under `DIR/families/<key>/` when there is more than one.
//!
//! A study of several sizes keys its families by `N` too (`step_r0_0.1_n_100000`). A
//! family's sticky control is the sticky case of its `N` ([`CaseFamily::control`]): it
//! goes into the family's analysis ([`subset_family`]) so the family's estimates are
//! measured again on the sticky gas of the same size.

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
    /// The sticky case of the same `N`, its control, if the study has one.
    pub control: Option<String>,
    /// The `r0` of a step or smooth family.
    pub r0: Option<f64>,
    /// Its `N`, when the cases say it.
    pub particles: Option<u64>,
    /// Its law's name (`step`, `smooth`, `soft`, `tabulated`).
    pub law: &'static str,
}

impl CaseFamily {
    /// Its cases and its control: the cases of its analysis.
    #[must_use]
    pub fn members(&self) -> Vec<String> {
        let mut m = self.cases.clone();
        m.extend(self.control.iter().cloned());
        m
    }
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

/// Whether the cases of `data` have more than one `N`.
fn several_sizes(data: &StudyData) -> bool {
    let mut sizes: Vec<u64> = data.cases.iter().filter_map(|c| c.particles).collect();
    sizes.sort_unstable();
    sizes.dedup();
    sizes.len() > 1
}

/// The families of `data`, in the order their first case appears, each with the
/// sticky case of its `N` as its control.
#[must_use]
pub fn families(data: &StudyData) -> Vec<CaseFamily> {
    let by_size = several_sizes(data);
    let mut out: Vec<CaseFamily> = Vec::new();
    for c in &data.cases {
        let Some(mut k) = key(c) else { continue };
        if by_size && let Some(n) = c.particles {
            k.push_str(&format!("_n_{n}"));
        }
        match out.iter_mut().find(|f| f.key == k) {
            Some(f) => f.cases.push(c.name.clone()),
            None => out.push(CaseFamily {
                key: k,
                cases: vec![c.name.clone()],
                control: None,
                r0: c.r0(),
                particles: c.particles,
                law: c.law.kind().name(),
            }),
        }
    }
    let sticky: Vec<&CaseData> = (data.cases.iter())
        .filter(|c| matches!(c.law, Law::Sticky))
        .collect();
    for f in &mut out {
        let same = sticky.iter().find(|s| s.particles == f.particles);
        let only = (sticky.len() == 1).then(|| &sticky[0]);
        f.control = same.or(only).map(|s| s.name.clone());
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

/// The study restricted to a family and its control ([`CaseFamily::members`]).
#[must_use]
pub fn subset_family(data: &StudyData, family: &CaseFamily) -> StudyData {
    subset(data, &family.members())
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

    fn sized(name: &str, law: Law, n: u64) -> CaseData {
        let mut c = CaseData::empty(name, law);
        c.particles = Some(n);
        c
    }

    /// Several sizes key the families by N, each with the sticky case of its N; one
    /// size keeps the old keys, and its one sticky case controls every family.
    #[test]
    fn families_of_several_sizes_take_the_sticky_case_of_their_size() {
        let step = |r0, delta| Law::Step { r0, delta };
        let data = StudyData {
            cases: vec![
                sized("n_100_delta_0.01", step(0.1, 0.01), 100),
                sized("n_100_delta_0.02", step(0.1, 0.02), 100),
                sized("sticky_n_100", Law::Sticky, 100),
                sized("n_300_delta_0.01", step(0.1, 0.01), 300),
                sized("n_300_delta_0.02", step(0.1, 0.02), 300),
                sized("sticky_n_300", Law::Sticky, 300),
            ],
            dt: Some(1.0),
            schedule_dt: None,
        };
        let f = families(&data);
        let keys: Vec<(&str, Option<&str>)> = f
            .iter()
            .map(|f| (f.key.as_str(), f.control.as_deref()))
            .collect();
        assert_eq!(
            keys,
            [
                ("step_r0_0.1_n_100", Some("sticky_n_100")),
                ("step_r0_0.1_n_300", Some("sticky_n_300"))
            ]
        );
        assert_eq!(f[1].particles, Some(300));
        let sub = subset_family(&data, &f[1]);
        assert_eq!(sub.cases.len(), 3);
        // the paper's family is one size's, not every step case
        let top: Vec<&str> = data
            .step_cases()
            .iter()
            .map(|(c, _)| c.name.as_str())
            .collect();
        assert_eq!(top, ["n_100_delta_0.01", "n_100_delta_0.02"]);
        let r0s = StudyData {
            cases: vec![
                sized("r0_0.1_delta_0.01", step(0.1, 0.01), 100),
                sized("r0_0.3_delta_0.01", step(0.3, 0.01), 100),
                sized("sticky", Law::Sticky, 100),
            ],
            dt: Some(1.0),
            schedule_dt: None,
        };
        let f = families(&r0s);
        assert_eq!(f[1].key, "step_r0_0.3");
        assert_eq!(f[1].r0, Some(0.3));
        assert!(f.iter().all(|f| f.control.as_deref() == Some("sticky")));
    }
}
