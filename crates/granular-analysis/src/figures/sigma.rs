//! Figs. 1-2: `sigma` against `t` at `m = 19, 76`, and its two collapses.

use super::panel::{Figure, Legend, Panel};
use super::{
    Builder, FigureInfo, NO_STEP, T_AXIS, figure, fit_label, in_range, paper_guide, part_line, pts,
    reason, scaled,
};
use crate::data::same;
use crate::data::text::short;
use crate::estimate::EstimateId as I;
use crate::regime::series::{Qty, size_series};

/// The figures of this family.
pub const FIGURES: [FigureInfo; 2] = [
    FigureInfo {
        name: "fig01_sigma",
        caption: "Fig. 1: sigma vs t for several delta, (a) m = 19, (b) m = 76; lines: own power-law fits over their ranges; dashed black: the paper's slope -3.0; dashed: delta^2",
    },
    FigureInfo {
        name: "fig02_sigma_collapse",
        caption: "Fig. 2: collapse of sigma delta^-2 (a) as the paper: by t delta^0.66 (m = 19), line of slope -3.0, with the paper's S beside the best free S; (b) the program's own: by t delta^(2/x1), line of slope -x1; (c) as the paper: by t m^-0.88 (delta = 0.004); (d) the program's own: by t m^(-x2/x1)",
    },
];

/// Builds the figures of this family.
pub(crate) fn build(b: &Builder<'_>) -> Vec<Figure> {
    vec![b.fig1(), b.fig2()]
}

impl Builder<'_> {
    /// A per-size time series panel (Figs. 1, 3): every delta at size `m`, filled
    /// from the fit range of `id`'s part on, with that part's fitted line.
    pub(crate) fn size_panel(
        &self,
        q: Qty,
        m: f64,
        id: I,
        title: &str,
        y: &str,
        levels: bool,
    ) -> Panel {
        let mut p = Panel::new(title, T_AXIS, y);
        let mc = self.mc();
        for (i, (case, delta)) in self.cases.iter().enumerate() {
            let Some((cv, src)) = size_series(case, q, m, mc, 1) else {
                continue;
            };
            let part = self.est.part(id, Some(&case.name), Some(m));
            let range = part.and_then(|p| p.range.clone());
            let used = |x: f64| range.as_ref().is_none_or(|r| in_range(x, r.lo, r.hi));
            p.data(
                format!("delta={delta}, {}", src.label()),
                pts(&cv, mc),
                i,
                &used,
            );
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
        // the paper's slope through the fit of the smallest delta that has one
        let paper = id
            .paper()
            .map(|v| if id == I::X1_SLOPE { -v.value } else { v.value });
        if let Some(slope) = paper
            && let Some(part) = self
                .cases
                .iter()
                .find_map(|(case, _)| self.est.part(id, Some(&case.name), Some(m)))
        {
            paper_guide(&mut p, part, slope);
        }
        if levels {
            for (i, (_, delta)) in self.cases.iter().enumerate() {
                p.level(
                    format!("delta^2 = {}", short(delta * delta)),
                    delta * delta,
                    Some(i),
                );
            }
        }
        if !p.has_data() {
            p.missing(if self.cases.is_empty() {
                NO_STEP.into()
            } else {
                format!("no data at m = {m} (never seen with >= {mc} clusters)")
            });
        }
        p.legend = Legend::LowerLeft;
        p
    }

    /// One [`Builder::size_panel`] per reference size (m = 19, 76), tagged (a), (b), ...
    pub(crate) fn size_panels(
        &self,
        q: Qty,
        id: I,
        what: &str,
        y: &str,
        levels: bool,
    ) -> Vec<Panel> {
        self.cfg
            .reference_sizes
            .iter()
            .zip(["(a)", "(b)", "(c)", "(d)"])
            .map(|(&m, tag)| {
                self.size_panel(q, m, id, &format!("{tag} {what} vs t, m = {m}"), y, levels)
            })
            .collect()
    }

    pub(crate) fn fig1(&self) -> Figure {
        let y = "sigma  [initial velocity width^2]";
        let panels = self.size_panels(Qty::Sigma, I::X1_SLOPE, "sigma", y, true);
        figure(&FIGURES[0], panels)
    }

    pub(crate) fn fig2(&self) -> Figure {
        let x1 = self.est.value(I::X1);
        let paper_x1 = I::X1.paper().map_or(f64::NAN, |v| v.value);
        let (ga, _) = I::PAPER_X1.form().unwrap_or((f64::NAN, f64::NAN));
        let (gc, _) = I::PAPER_X2_OVER_X1.form().unwrap_or((f64::NAN, f64::NAN));
        let mut pa = self.sigma_delta_panel("(a) paper:", ga, -paper_x1);
        pa.notes.push(self.paper_s_note(I::PAPER_X1));
        let pb = match x1 {
            Some(x1v) => self.sigma_delta_panel("(b) own:", 2.0 / x1v, -x1v),
            None => {
                let mut p = Panel::new("(b) own collapse in delta", "t delta^(2/x1)", SIGMA_D2);
                p.missing(format!("x1 not estimated: {}", reason(self.est, I::X1)));
                p
            }
        };
        let mut pc = self.sigma_size_panel("(c) paper:", -gc, -paper_x1);
        pc.notes.push(self.paper_s_note(I::PAPER_X2_OVER_X1));
        let pd = match self.est.value(I::X2_OVER_X1) {
            Some(c) => self.sigma_size_panel("(d) own:", c, -x1.unwrap_or(paper_x1)),
            None => {
                let mut p = Panel::new("(d) own collapse in m", "t m^(-x2/x1)", SIGMA_D2);
                p.missing(format!(
                    "x2/x1 not estimated: {}",
                    reason(self.est, I::X2_OVER_X1)
                ));
                p
            }
        };
        figure(&FIGURES[1], vec![pa, pb, pc, pd])
    }

    /// `sigma delta^-2` against `t delta^a` at the reference size, every delta; filled
    /// markers in the regions of the program's free collapse; a line of slope `slope`
    /// through the power-law fit of the smallest delta.
    fn sigma_delta_panel(&self, tag: &str, a: f64, slope: f64) -> Panel {
        let (mc, m0) = (self.mc(), self.cfg.m_ref());
        let mut p = Panel::new(
            &format!("{tag} sigma delta^-2 vs t delta^{}, m = {m0}", short(a)),
            &format!("t delta^{}", short(a)),
            SIGMA_D2,
        );
        p.legend = Legend::LowerLeft;
        let region = self
            .est
            .part(I::X1, None, Some(m0))
            .map(|p| p.regions.clone());
        for (i, (case, delta)) in self.cases.iter().enumerate() {
            let Some((cv, src)) = size_series(case, Qty::Sigma, m0, mc, 1) else {
                continue;
            };
            let r = region
                .as_ref()
                .and_then(|g| g.iter().find(|r| same(r.param, *delta)).cloned());
            let f = delta.powf(a);
            let used = |x: f64| r.as_ref().is_some_and(|r| in_range(x / f, r.lo, r.hi));
            p.data(
                format!("delta={delta}, {}", src.label()),
                scaled(&cv, mc, |t| t * f, delta.powi(-2)),
                i,
                &used,
            );
        }
        if let Some((case, delta)) = self.cases.first()
            && let Some(part) = self.est.part(I::X1_SLOPE, Some(&case.name), Some(m0))
        {
            part_line(
                &mut p,
                part,
                a * delta.ln(),
                -2.0 * delta.ln(),
                Some(slope),
                format!("slope {}", short(slope)),
                None,
            );
        }
        if !p.has_data() {
            p.missing(if self.cases.is_empty() {
                NO_STEP.into()
            } else {
                format!("no sigma data at m = {m0}")
            });
        }
        p
    }

    /// `sigma delta^-2` against `t m^-c` at the reference delta, the sizes of the
    /// program's free collapse; a line of slope `slope` through the reference size's fit.
    fn sigma_size_panel(&self, tag: &str, c: f64, slope: f64) -> Panel {
        let (mc, m0) = (self.mc(), self.cfg.m_ref());
        let mut p = Panel::new(
            &format!("{tag} sigma delta^-2 vs t m^-{}", short(c)),
            &format!("t m^-{}", short(c)),
            SIGMA_D2,
        );
        p.legend = Legend::LowerLeft;
        let Some((case, delta)) = self.ref_case else {
            p.missing(NO_STEP.into());
            return p;
        };
        p.title = format!("{}, delta = {delta}", p.title);
        let regions = self
            .est
            .part(I::X2_OVER_X1, Some(&case.name), None)
            .map(|p| p.regions.clone())
            .unwrap_or_default();
        if let Some(sig) = &case.sigma {
            for (i, r) in regions.iter().enumerate() {
                let m = r.param;
                let f = m.powf(-c);
                let used = |x: f64| in_range(x / f, r.lo, r.hi);
                p.data(
                    format!("m={m}"),
                    scaled(&sig.at_size(m), mc, |t| t * f, delta.powi(-2)),
                    i,
                    &used,
                );
            }
        }
        if let Some(part) = self.est.part(I::X1_SLOPE, Some(&case.name), Some(m0)) {
            part_line(
                &mut p,
                part,
                -c * m0.ln(),
                -2.0 * delta.ln(),
                Some(slope),
                format!("slope {}", short(slope)),
                None,
            );
        }
        if !p.has_data() {
            p.missing(format!(
                "no size family for {}: {}",
                case.name,
                reason(self.est, I::X2_OVER_X1)
            ));
        }
        p
    }
}

const SIGMA_D2: &str = "sigma / delta^2";
