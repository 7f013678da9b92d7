//! Figs. 3-4, the energy figure and the largest cluster: `<u_c^2>`, `sigma_max`,
//! `E t^(2/3)` and `M_max t^(-2/3)` against `t`.

use super::panel::{Figure, Legend, Panel, Style};
use super::{
    Builder, FigureInfo, T_AXIS, figure, fit_label, in_range, paper_guide, part_line, pts,
};
use crate::data::StudyData;
use crate::data::text::short;
use crate::estimate::{EstimateId as I, Part, Status};
use crate::regime::series::Qty;
use crate::theory;
use granular_core::restitution::Law;

/// The figures of this family.
pub const FIGURES: [FigureInfo; 4] = [
    FigureInfo {
        name: "fig03_uc2",
        caption: "Fig. 3: <u_c^2> vs t for several delta, (a) m = 19, (b) m = 76; lines: own fits; dashed black: the paper's slope -2/3",
    },
    FigureInfo {
        name: "fig04_sigma_max",
        caption: "Fig. 4: sigma_max (largest cluster) vs t for several delta; lines: own fits; dashed black: the paper's slope -1.22; dashed: delta^2",
    },
    FigureInfo {
        name: "fig10_energy",
        caption: "Energy: E t^(2/3) vs t for every delta: Haff's law at early times, t^(-2/3), the sticky-gas constant",
    },
    FigureInfo {
        name: "fig16_largest_cluster",
        caption: "The largest cluster: M_max t^(-2/3) vs t for every case (the sticky control too); lines: own fits of M_max ~ t^mu; dashed: the exact sticky gas's expected largest of N t^(-2/3) independent aggregates at each N",
    },
];

/// Builds the figures of this family.
pub(crate) fn build(b: &Builder<'_>) -> Vec<Figure> {
    vec![b.fig3(), b.fig4(), b.energy(), b.largest()]
}

impl Builder<'_> {
    pub(crate) fn fig3(&self) -> Figure {
        let y = "<u_c^2>  [initial velocity width^2]";
        let panels = self.size_panels(Qty::Uc2, I::UC2_SLOPE, "<u_c^2>", y, false);
        figure(&FIGURES[0], panels)
    }

    pub(crate) fn fig4(&self) -> Figure {
        let mut p = Panel::new(
            "sigma_max of the largest cluster vs t",
            T_AXIS,
            "sigma_max  [initial velocity width^2]",
        );
        let mc = self.mc();
        for (i, (case, delta)) in self.cases.iter().enumerate() {
            let Some(s) = &case.largest_sigma else {
                continue;
            };
            let part = self.est.part(I::SIGMA_MAX_SLOPE, Some(&case.name), None);
            let range = part.and_then(|p| p.range.clone());
            let used = |x: f64| range.as_ref().is_none_or(|r| in_range(x, r.lo, r.hi));
            p.data(format!("delta={delta}"), pts(&s.samples, mc), i, &used);
            if let Some(part) = part {
                part_line(
                    &mut p,
                    part,
                    0.0,
                    0.0,
                    None,
                    fit_label(part, "fit, slope"),
                    Some(i),
                );
            }
        }
        if let Some(v) = I::SIGMA_MAX_SLOPE.paper()
            && let Some(part) = self
                .cases
                .iter()
                .find_map(|(case, _)| self.est.part(I::SIGMA_MAX_SLOPE, Some(&case.name), None))
        {
            paper_guide(&mut p, part, v.value);
        }
        for (i, (_, delta)) in self.cases.iter().enumerate() {
            p.level(
                format!("delta^2 = {}", short(delta * delta)),
                delta * delta,
                Some(i),
            );
        }
        if !p.has_data() {
            p.missing(format!(
                "no largest_sigma.csv points with {} or more realizations (min_count)",
                self.cfg.min_count
            ));
        }
        p.legend = Legend::LowerLeft;
        figure(&FIGURES[1], vec![p])
    }

    pub(crate) fn energy(&self) -> Figure {
        let mc = self.mc();
        let mut p = Panel::new(
            "E t^(2/3) vs t",
            T_AXIS,
            "E t^(2/3)  [initial velocity width^2 t^(2/3)]",
        );
        for (i, case) in self.data.cases.iter().enumerate() {
            let Some(e) = &case.energy else { continue };
            let label = match case.delta() {
                Some(d) => format!("delta={d}"),
                None => case.name.clone(),
            };
            let part = self.est.part(I::ENERGY_SLOPE, Some(&case.name), None);
            let range = part.and_then(|p| p.range.clone());
            let used = |x: f64| range.as_ref().is_none_or(|r| in_range(x, r.lo, r.hi));
            let data: Vec<(f64, f64, f64)> = pts(&e.samples, mc)
                .into_iter()
                .map(|(t, y, s)| {
                    let f = t.powf(2.0 / 3.0);
                    (t, y * f, s * f)
                })
                .collect();
            p.data(label, data, i, &used);
            if let Some(part) = part {
                // E t^(2/3) = exp(A) t^(s + 2/3)
                let s = part.get("slope").unwrap_or(f64::NAN);
                let shifted = steeper(part, 2.0 / 3.0);
                part_line(
                    &mut p,
                    &shifted,
                    0.0,
                    0.0,
                    None,
                    format!(
                        "fit E ~ t^{}{}",
                        short(s),
                        if part.status == Status::Ok {
                            ""
                        } else {
                            " (unreliable)"
                        }
                    ),
                    Some(i),
                );
            }
        }
        energy_guides(&mut p, self.data);
        let cases = if p.has_data() { self.cases } else { &[] };
        for (case, delta) in cases {
            if let Some(tc) = self.crossover(I::TC, case) {
                p.notes.push(format!(
                    "t_c = {} (delta = {delta}): fits start there",
                    short(tc)
                ));
                break;
            }
        }
        if !p.has_data() {
            p.missing(format!(
                "no energy.csv points with {} or more realizations (min_count)",
                self.cfg.min_count
            ));
        }
        p.legend = Legend::LowerRight;
        figure(&FIGURES[2], vec![p])
    }
}

impl Builder<'_> {
    /// `M_max t^(-2/3)` of every case, labelled by case (a study over `N` or `r0` has
    /// several cases of one delta), with its fit of `M_max ~ t^mu` and, per `N`, the
    /// exact sticky gas's expected largest aggregate.
    pub(crate) fn largest(&self) -> Figure {
        let mc = self.mc();
        let mut p = Panel::new(
            "M_max t^(-2/3) vs t",
            T_AXIS,
            "M_max t^(-2/3)  [particles / t^(2/3)]",
        );
        for (i, case) in self.data.cases.iter().enumerate() {
            let Some(m) = &case.largest_size else {
                continue;
            };
            let part = self.est.part(I::M_MAX_SLOPE, Some(&case.name), None);
            let range = part.and_then(|p| p.range.clone());
            let used = |x: f64| range.as_ref().is_none_or(|r| in_range(x, r.lo, r.hi));
            let data: Vec<(f64, f64, f64)> = pts(&m.samples, mc)
                .into_iter()
                .map(|(t, y, s)| {
                    let f = t.powf(-2.0 / 3.0);
                    (t, y * f, s * f)
                })
                .collect();
            p.data(case.name.clone(), data, i, &used);
            if let Some(part) = part {
                // M_max t^(-2/3) = exp(A) t^(mu - 2/3)
                let mu = part.get("slope").unwrap_or(f64::NAN);
                let shifted = steeper(part, -2.0 / 3.0);
                let label = format!("fit M_max ~ t^{}", short(mu));
                part_line(&mut p, &shifted, 0.0, 0.0, None, label, Some(i));
            }
        }
        let mut sizes: Vec<u64> = self.data.cases.iter().filter_map(|c| c.particles).collect();
        sizes.sort_unstable();
        sizes.dedup();
        if let Some((lo, hi)) = p.xrange() {
            for n in sizes {
                let curve: Vec<(f64, f64)> = (0..=60)
                    .map(|i| lo * (hi / lo).powf(f64::from(i) / 60.0))
                    .map(|t| {
                        let m = theory::sticky_expected_largest_mass(n as f64, t);
                        (t, m * t.powf(-2.0 / 3.0))
                    })
                    .filter(|&(_, y)| y.is_finite() && y > 0.0)
                    .collect();
                let label = format!("exact sticky gas E[M_max] t^(-2/3), N = {n}");
                p.line(label, curve, Style::Guide, None);
            }
        }
        if !p.has_data() {
            p.missing("no largest_size.csv points with enough realizations (min_count)".into());
        }
        p.legend = Legend::LowerLeft;
        figure(&FIGURES[3], vec![p])
    }
}

/// A power-law fit's part with its slope raised by `by`: the line of `y t^by` for a fit
/// of `y`.
fn steeper(part: &Part, by: f64) -> Part {
    let mut shifted = part.clone();
    let slope = part.get("slope").unwrap_or(f64::NAN);
    shifted.other.retain(|o| o.0 != "slope");
    shifted.other.push(("slope".into(), slope + by));
    shifted
}

/// The energy figure's guides over the data's time range: the sticky gas's
/// `E t^(2/3)` and Haff's law of the first case with a known `r0`.
fn energy_guides(p: &mut Panel, data: &StudyData) {
    if let Some((lo, hi)) = p.xrange() {
        let k = theory::sticky_energy();
        p.line(
            format!("sticky gas E t^(2/3) = {k:.4} (exact)"),
            vec![(lo, k), (hi, k)],
            Style::Guide,
            None,
        );
        // Haff's law E0 / (1 + t/t0)^2 for the first step case
        if let Some(h) = haff(data) {
            let ymin = p.yrange().map_or(0.0, |r| r.0) * 0.7;
            let curve: Vec<(f64, f64)> = (0..=60)
                .map(|i| lo * (hi / lo).powf(f64::from(i) / 60.0))
                .map(|t| (t, h.e0 / (1.0 + t / h.t0).powi(2) * t.powf(2.0 / 3.0)))
                .take_while(|&(_, y)| y >= ymin)
                .collect();
            p.line(
                format!(
                    "Haff E0/(1+t/t0)^2, t0 = {} (r0 = {})",
                    short(h.t0),
                    short(h.r0)
                ),
                curve,
                Style::Guide,
                Some(9),
            );
        }
    }
}

/// Haff's law for the first step case: `t0 = sqrt(pi) / ((1 - r0^2) rho sqrt(T0))`,
/// `T0 = 2 E(0)` (from `energy.csv` at `t = 0` when observed, else the initial
/// condition's unit-variance velocities, `T0 = 1`), `rho = 1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Haff {
    /// Initial energy per particle.
    pub e0: f64,
    /// Haff time.
    pub t0: f64,
    /// Restitution coefficient used.
    pub r0: f64,
}

/// Haff's law for the first case with a known `r0` (see [`Haff`]).
#[must_use]
pub fn haff(data: &StudyData) -> Option<Haff> {
    data.cases.iter().find_map(|c| {
        let r0 = match c.law {
            Law::Step { r0, .. } | Law::Smooth { r0, .. } => Some(r0),
            Law::Constant { r } => Some(r),
            _ => None,
        }?;
        let e0 = c
            .energy
            .as_ref()
            .and_then(|e| e.at(0.0))
            .map_or(0.5, |s| s.mean);
        let t0 = std::f64::consts::PI.sqrt() / ((1.0 - r0 * r0) * (2.0 * e0).sqrt());
        Some(Haff { e0, t0, r0 })
    })
}
