//! Figs. 11-14: the correlation functions and the Porod law (`docs/correlations.md`):
//! length scales against `t`, the velocity field's collapse with `L_v` (cusp and
//! `k^-2` tail), the occupation field's structure factor with its white-noise
//! floor and the cusp exponents by time, and the two crossover times `t1` (sigma) and
//! `t_P` (every correlation grid) against `delta`.

use super::panel::{Figure, Legend, Panel, Style};
use super::{Builder, FigureInfo, T_AXIS, figure, spread};
use crate::data::CaseData;
use crate::data::correlations::{BinnedRows, Field, base_times};
use crate::data::text::short;
use crate::estimate::correlations::{BREAKDOWN_BOXES, LATE_FACTOR};
use crate::estimate::{EstimateId as I, Key};
use crate::fit::porod::{length, length_curve};

/// The figures of this family.
pub const FIGURES: [FigureInfo; 4] = [
    FigureInfo {
        name: "fig11_correlation_length",
        caption: "Fig. 11: length scales L_v (half-height of the velocity correlation) and L_phi (first zero of the occupation correlation) vs t, with t^(2/3), the breakdown level and t_P",
    },
    FigureInfo {
        name: "fig12_velocity_porod",
        caption: "Fig. 12: velocity field, (a) cusp 1 - C_v/C_v(0) vs r/L_v (Porod: slope 1), (b) collapse S_v/(C_v(0) L_v) vs k L_v (Porod: k^-2)",
    },
    FigureInfo {
        name: "fig13_occupation_floor",
        caption: "Fig. 13: occupation field after 4 t1, (a) S_phi/C_phi(0) vs k L_phi with each time's fitted white-noise floor F, (b) the tail S_phi - F with k^-2; (c) cusp exponents (floor separated) by time with t1",
    },
    FigureInfo {
        name: "fig14_crossover_times",
        caption: "Fig. 14: the crossover t1 of sigma and the Porod breakdown time t_P (on every correlation grid) vs delta, with their fitted lines and the slope -1",
    },
];

/// Builds the figures of this family.
pub(crate) fn build(b: &Builder<'_>) -> Vec<Figure> {
    vec![b.fig11(), b.fig12(), b.fig13(), b.fig14()]
}

const NO_CORR: &str = "no correlation tables in this run (add a [correlations] section)";

fn corr(case: &CaseData, f: Field) -> Option<(&BinnedRows, &BinnedRows)> {
    let t = case.correlations.as_ref()?.field(f);
    Some((t.c.as_ref()?, t.s.as_ref()?))
}

impl Builder<'_> {
    /// Every case with correlation tables, with its label (`delta=...` or the name).
    fn corr_cases(&self) -> Vec<(&CaseData, String)> {
        self.data
            .cases
            .iter()
            .filter(|c| c.correlations.is_some())
            .map(|c| {
                let label = self
                    .cases
                    .iter()
                    .find(|(s, _)| s.name == c.name)
                    .map_or(c.name.clone(), |(_, d)| format!("delta={d}"));
                (c, label)
            })
            .collect()
    }

    /// The case the single-case panels show: the reference delta, else the first.
    fn corr_ref(&self) -> Option<(&CaseData, String)> {
        let all = self.corr_cases();
        let name = self.ref_case.map(|(c, _)| c.name.clone());
        all.iter()
            .find(|(c, _)| Some(&c.name) == name.as_ref())
            .or(all.first())
            .cloned()
    }

    pub(crate) fn fig11(&self) -> Figure {
        let mut p = Panel::new(
            "length scales: L_v (velocity) and L_phi (occupation)",
            T_AXIS,
            "L  [initial spacing]",
        );
        let mut width = None;
        for (i, (case, label)) in self.corr_cases().iter().enumerate() {
            for (f, tag) in [
                (Field::Velocity, "L_v (half-height)"),
                (Field::Occupation, "L_phi (first zero)"),
            ] {
                let Some((c, _)) = corr(case, f) else {
                    continue;
                };
                if width.is_none() {
                    width = c.times().first().and_then(|&t| {
                        c.at(t)
                            .iter()
                            .find(|r| r.hi > 0.0)
                            .map(|r| r.x / (0.5 * (r.lo + r.hi)))
                    });
                }
                let pts: Vec<(f64, f64, f64)> = length_curve(c, f)
                    .iter()
                    .filter(|s| s.x >= 1.0)
                    .map(|s| (s.x, s.mean, s.stderr))
                    .collect();
                let style_used = |_: f64| f == Field::Velocity;
                p.data(format!("{tag}, {label}"), pts, i, &style_used);
            }
        }
        if p.has_data() {
            p.power_law(
                "t^(2/3)".into(),
                2.0 / 3.0,
                64.0,
                15.0,
                4.0,
                4096.0,
                Style::Guide,
                None,
            );
            if let Some(w) = width {
                p.level(
                    format!("breakdown level {BREAKDOWN_BOXES} boxes"),
                    BREAKDOWN_BOXES * w,
                    None,
                );
            }
            for (i, (case, label)) in self.corr_cases().iter().enumerate() {
                if let Some(t) = self.est.value(Key::of_case(I::POROD_BREAKDOWN, &case.name)) {
                    p.vertical(format!("t_P ({label}) = {}", short(t)), t, Some(i));
                }
            }
        } else {
            p.missing(NO_CORR.into());
        }
        p.legend = Legend::UpperLeft;
        figure(&FIGURES[0], vec![p])
    }

    pub(crate) fn fig12(&self) -> Figure {
        let mut a = Panel::new(
            "velocity cusp: 1 - C_v(r)/C_v(0) vs r/L_v",
            "r / L_v",
            "1 - C_v(r) / C_v(0)",
        );
        let mut b = Panel::new(
            "velocity structure factor: S_v / (C_v(0) L_v) vs k L_v",
            "k L_v",
            "S_v(k) / (C_v(0) L_v)",
        );
        if let Some((case, label)) = self.corr_ref() {
            a.title = format!("velocity cusp, {label}");
            b.title = format!("S_v collapse, {label}");
            if let Some((c, s)) = corr(case, Field::Velocity) {
                let times: Vec<f64> = base_times(&c.times(), self.data.partner_dt().unwrap_or(1.0))
                    .into_iter()
                    .filter(|&t| t >= 8.0)
                    .collect();
                for (i, t) in spread(&times, 6).into_iter().enumerate() {
                    let rows = c.at(t);
                    let Some((l, _)) = length(Field::Velocity, &rows) else {
                        continue;
                    };
                    let c0 = rows[0].mean;
                    let pa: Vec<(f64, f64, f64)> = rows
                        .iter()
                        .filter(|r| r.x > 0.0 && r.x <= 2.0 * l)
                        .map(|r| (r.x / l, 1.0 - r.mean / c0, r.stderr / c0))
                        .collect();
                    a.all(format!("t = {}", short(t)), pa, i);
                    let pb: Vec<(f64, f64, f64)> = s
                        .at(t)
                        .iter()
                        .map(|r| (r.x * l, r.mean / (c0 * l), r.stderr / (c0 * l)))
                        .collect();
                    b.all(format!("t = {}", short(t)), pb, i);
                }
            }
        }
        if a.has_data() {
            a.power_law(
                "Porod: slope 1".into(),
                1.0,
                0.1,
                0.05,
                0.02,
                2.0,
                Style::Guide,
                None,
            );
            b.power_law(
                "Porod: k^-2".into(),
                -2.0,
                10.0,
                0.006,
                0.75,
                75.0,
                Style::Guide,
                None,
            );
        } else {
            a.missing(NO_CORR.into());
            b.missing(NO_CORR.into());
        }
        a.notes.push(
            "error bars: of C_v(r) alone; C_v(0) - C_v(r) is known better (the two are correlated)"
                .into(),
        );
        a.legend = Legend::LowerRight;
        b.legend = Legend::LowerLeft;
        figure(&FIGURES[1], vec![a, b])
    }

    pub(crate) fn fig13(&self) -> Figure {
        let mut a = Panel::new(
            "occupation structure factor and its floor",
            "k L_phi",
            "S_phi(k) / C_phi(0)",
        );
        let mut t_panel = Panel::new(
            "the tail above the floor",
            "k L_phi",
            "(S_phi(k) - F) / C_phi(0)",
        );
        if let Some((case, label)) = self.corr_ref() {
            a.title = format!("S_phi / C_phi(0), {label}, t >= {LATE_FACTOR} t1");
            t_panel.title = format!("S_phi minus its fitted floor, {label}");
            let key = Key::of_case(I::OCCUPATION_FLOOR, &format!("{}:late", case.name));
            let parts = self
                .est
                .get(key)
                .map(|e| e.parts.clone())
                .unwrap_or_default();
            // at most six times, spread over the window (8 per octave would bury them)
            let times: Vec<f64> = parts.iter().filter_map(|p| p.get("t")).collect();
            let shown = spread(&times, 6);
            if let Some((c, s)) = corr(case, Field::Occupation) {
                for (i, part) in parts
                    .iter()
                    .filter(|p| p.get("t").is_some_and(|t| shown.contains(&t)))
                    .enumerate()
                {
                    let (Some(t), Some(floor)) = (part.get("t"), part.get("floor")) else {
                        continue;
                    };
                    let rows = c.at(t);
                    let Some((l, _)) = length(Field::Occupation, &rows) else {
                        continue;
                    };
                    let c0 = rows[0].mean;
                    let sr = s.at(t);
                    let pa: Vec<(f64, f64, f64)> = sr
                        .iter()
                        .map(|r| (r.x * l, r.mean / c0, r.stderr / c0))
                        .collect();
                    a.all(format!("t = {}", short(t)), pa, i);
                    let (klo, khi) = part
                        .range
                        .as_ref()
                        .map_or((0.0, f64::MAX), |r| (r.lo, r.hi));
                    let pt: Vec<(f64, f64, f64)> = sr
                        .iter()
                        .map(|r| (r.x * l, (r.mean - floor) / c0, r.stderr / c0))
                        .collect();
                    let used = |x: f64| x >= klo * l * (1.0 - 1e-9) && x <= khi * l * (1.0 + 1e-9);
                    let th = part.get("theta").map_or(String::new(), short);
                    t_panel.data(format!("t = {}, theta = {th}", short(t)), pt, i, &used);
                    a.level(
                        format!("F/C(0) = {}", short(floor / c0)),
                        floor / c0,
                        Some(i),
                    );
                }
            }
        }
        if a.has_data() {
            t_panel.power_law("k^-2".into(), -2.0, 5.0, 0.3, 2.0, 60.0, Style::Guide, None);
            t_panel
                .notes
                .push("filled: the fit range of S = F + A k^-theta".into());
        } else {
            a.missing("no occupation floor fit after 4 t1 (L_phi below the grid)".into());
            t_panel.missing("no occupation floor fit after 4 t1".into());
        }
        a.legend = Legend::LowerLeft;
        t_panel.legend = Legend::LowerLeft;
        figure(&FIGURES[2], vec![a, t_panel, self.cusps_by_time()])
    }

    /// Fig. 13 (c): the cusp exponents of the velocity and occupation fields by time,
    /// with each case's `t1`.
    fn cusps_by_time(&self) -> Panel {
        let mut b = Panel::new("cusp exponents by time (1: Porod)", T_AXIS, "cusp exponent");
        for (i, (case, label)) in self.corr_cases().iter().enumerate() {
            for (id, tag, fill) in [
                (I::CUSP_EXPONENT, "velocity", true),
                (I::OCCUPATION_CUSP_EXPONENT, "occupation", false),
            ] {
                let mut pts = Vec::new();
                for w in ["early", "late", "all"] {
                    if let Some(e) = self
                        .est
                        .get(Key::of_case(id, &format!("{}:{w}", case.name)))
                    {
                        pts.extend(
                            e.parts
                                .iter()
                                .filter_map(|p| Some((p.get("t")?, p.value, p.se))),
                        );
                    }
                }
                pts.sort_by(|x, y| x.0.total_cmp(&y.0));
                b.data(format!("{tag}, {label}"), pts, i, &|_| fill);
            }
        }
        if b.has_data() {
            b.level("Porod: 1".into(), 1.0, None);
            for (i, (case, label)) in self.corr_cases().iter().enumerate() {
                if let Some(t1) = self.crossover(I::T1, case) {
                    b.vertical(format!("t1 ({label}) = {}", short(t1)), t1, Some(i));
                }
            }
            b.notes
                .push("filled: velocity field; open: occupation field".into());
        } else {
            b.missing("no cusp exponent measured".into());
        }
        b.legend = Legend::LowerRight;
        b
    }

    /// Fig. 14: `t1` and `t_P` (each grid) against `delta`, with the lines fitted
    /// through them (`t1_delta_exponent`, `porod_breakdown_delta_exponent`) and the
    /// slope -1 of `t ~ 1/delta` for reference.
    pub(crate) fn fig14(&self) -> Figure {
        let mut p = Panel::new(
            "crossover times vs delta: t1 (sigma) and t_P (Porod breakdown)",
            "delta",
            "crossover time",
        );
        let point = |key: Key, delta: f64| {
            let e = self.est.get(key)?;
            Some((delta, e.value?, e.fit_se.unwrap_or(f64::NAN)))
        };
        let mut grids: Vec<Option<usize>> = vec![None];
        for g in self.cases.iter().flat_map(|(c, _)| &c.correlation_grids) {
            if !grids.contains(&Some(g.boxes)) {
                grids.push(Some(g.boxes));
            }
        }
        let t1: Vec<_> = (self.cases.iter())
            .filter_map(|(c, d)| point(Key::of_case(I::T1, &c.name), *d))
            .collect();
        let mut anchor = t1.clone();
        p.all("t1 (sigma = delta^2)".into(), t1, 0);
        self.fitted_line(&mut p, I::T1_DELTA_EXPONENT.into(), "t1", 0);
        for (k, grid) in grids.iter().enumerate() {
            let (suffix, tag, exponent) = match grid {
                None => (
                    String::new(),
                    "t_P".to_string(),
                    I::POROD_BREAKDOWN_DELTA_EXPONENT.into(),
                ),
                Some(b) => (
                    format!(":B{b}"),
                    format!("t_P (B = {b})"),
                    Key::of_case(I::POROD_BREAKDOWN_DELTA_EXPONENT, &format!("B{b}")),
                ),
            };
            let tp: Vec<_> = (self.cases.iter())
                .filter_map(|(c, d)| {
                    point(
                        Key::of_case(I::POROD_BREAKDOWN, &format!("{}{suffix}", c.name)),
                        *d,
                    )
                })
                .collect();
            let nominal = grid.is_none();
            if nominal && !tp.is_empty() {
                anchor.clone_from(&tp);
            }
            p.data(
                format!("{tag}{}", if nominal { " (nominal grid)" } else { "" }),
                tp,
                k + 1,
                &|_| nominal,
            );
            self.fitted_line(&mut p, exponent, &tag, k + 1);
        }
        if p.has_data() {
            // through the middle (in logs) of the nominal t_P, else of t1
            let mid = |v: &[(f64, f64, f64)]| {
                let n = v.len() as f64;
                let (x, y) = v
                    .iter()
                    .fold((0.0, 0.0), |(a, b), q| (a + q.0.ln(), b + q.1.ln()));
                (n > 0.0).then(|| ((x / n).exp(), (y / n).exp()))
            };
            if let (Some((x0, y0)), Some((lo, hi))) = (mid(&anchor), p.xrange()) {
                p.power_law(
                    "slope -1 (t ~ 1/delta)".into(),
                    -1.0,
                    x0,
                    y0,
                    lo,
                    hi,
                    Style::Guide,
                    None,
                );
            }
            p.notes.push(
                "error bars: fit-based (the report gives jackknife and systematic errors); filled t_P: the nominal grid, open: the further grids"
                    .into(),
            );
        } else {
            p.missing("no step-law case with t1 or t_P in this run".into());
        }
        p.legend = Legend::UpperRight;
        figure(&FIGURES[3], vec![p])
    }

    /// The line `exp(amplitude_ln) delta^slope` of a fitted delta exponent, over its
    /// range of deltas, labelled with the slope.
    fn fitted_line(&self, p: &mut Panel, key: Key, tag: &str, color: usize) {
        let Some(e) = self.est.get(key) else {
            return;
        };
        let (Some(slope), Some(part)) = (e.value, e.parts.first()) else {
            return;
        };
        let (Some(a), Some(r)) = (part.get("amplitude_ln"), part.range.as_ref()) else {
            return;
        };
        let se = e
            .fit_se
            .map_or(String::new(), |s| format!(" ± {}", short(s)));
        p.power_law(
            format!("{tag} fit: slope {}{se}", short(slope)),
            slope,
            1.0,
            a.exp(),
            r.lo,
            r.hi,
            Style::Line,
            Some(color),
        );
    }
}
