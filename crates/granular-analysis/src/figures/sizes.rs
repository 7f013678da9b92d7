//! Figs. 7-9: the cluster-size distribution `N(m,t)`, its large-m (sticky-gas)
//! collapse and its small-m collapses in `t` and in `delta`.

use super::panel::{Figure, Legend, Panel, Style};
use super::{Builder, FigureInfo, NO_STEP, figure, in_range, part_line, pts, reason, scaled};
use super::{first_used, spread};
use crate::data::text::short;
use crate::data::{CaseData, Curve, same};
use crate::estimate::{EstimateId as I, Region, Status};
use crate::regime::rules::{fixed_time, large_region};
use crate::regime::series::{n_curve, n_times};
use crate::theory;

/// The figures of this family.
pub const FIGURES: [FigureInfo; 3] = [
    FigureInfo {
        name: "fig07_cluster_number",
        caption: "Fig. 7: N(m,t) (a) delta = 0.004, several t, (b) several delta at fixed t",
    },
    FigureInfo {
        name: "fig08_large_m_collapse",
        caption: "Fig. 8: large-m collapse (a) own exponents t^a N vs m/t^b, (b) sticky-gas scaling t^(4/3) N vs m/t^(2/3) with the exact sticky-gas f(z)",
    },
    FigureInfo {
        name: "fig09_small_m_collapse",
        caption: "Fig. 9: small-m collapses (a) as the paper: t^alpha N vs m/t^(x1/x2) with the predicted alpha = 1 + x1/(2 x2) = 1.564, x1/x2 = 1.128 (delta = 0.004), (b) the program's own collapse in t (alpha fitted, x1/x2 from sigma), (c) as the paper: delta^beta N vs m/delta^(2/x2) with beta = 1/x2 = 0.376 at fixed t, (d) the program's own collapse in delta; line of slope -tau; the paper's S beside the best free S in (a), (c)",
    },
];

/// Builds the figures of this family.
pub(crate) fn build(b: &Builder<'_>) -> Vec<Figure> {
    vec![b.fig7(), b.fig8(), b.fig9()]
}

impl Builder<'_> {
    pub(crate) fn fig7(&self) -> Figure {
        let mc = self.mc();
        let mut pa = Panel::new(
            "(a) N(m,t), several t",
            "m  [particles]",
            "N(m,t)  [clusters per box per unit m]",
        );
        match self.ref_case {
            Some((case, delta)) => {
                pa.title = format!("(a) N(m,t), delta = {delta}");
                let times = n_times(case);
                for (i, t) in spread(&times, 7).into_iter().enumerate() {
                    pa.all(format!("t={}", short(t)), pts(&n_curve(case, t), mc), i);
                }
                if !pa.has_data() {
                    pa.missing(format!("no cluster_number data for {}", case.name));
                }
            }
            None => pa.missing(NO_STEP.into()),
        }
        pa.legend = Legend::LowerLeft;
        let t_fix = fixed_time(self.data, self.cfg);
        let mut pb = Panel::new(
            "(b) N(m,t), several delta",
            "m  [particles]",
            "N(m,t)  [clusters per box per unit m]",
        );
        match t_fix {
            Some(t) => {
                pb.title = format!("(b) N(m, t = {t}), several delta");
                if !same(t, self.cfg.fixed_time) {
                    pb.notes.push(format!(
                        "t = {} not observed: t = {t} used",
                        self.cfg.fixed_time
                    ));
                }
                for (i, (case, delta)) in self.cases.iter().enumerate() {
                    pb.all(format!("delta={delta}"), pts(&n_curve(case, t), mc), i);
                }
            }
            None => pb.missing("no time observed by every step case".into()),
        }
        pb.legend = Legend::LowerLeft;
        figure(&FIGURES[0], vec![pa, pb])
    }

    pub(crate) fn fig8(&self) -> Figure {
        let mut pa = Panel::new("(a) own large-m collapse", "m / t^b", "t^a N(m,t)");
        let mut pb = Panel::new(
            "(b) sticky-gas scaling t^(4/3) N vs m / t^(2/3)",
            "z = m / t^(2/3)",
            "t^(4/3) N(m,t)",
        );
        let Some((case, delta)) = self.ref_case else {
            pa.missing(NO_STEP.into());
            pb.missing(NO_STEP.into());
            return figure(&FIGURES[1], vec![pa, pb]);
        };
        let pa_part = self.est.part(I::LARGE_M_AMPLITUDE, Some(&case.name), None);
        let pb_part = self.est.part(I::LARGE_M_EXPONENT, Some(&case.name), None);
        let regions = pa_part.map(|p| p.regions.clone()).unwrap_or_default();
        let times: Vec<f64> = if regions.is_empty() {
            spread(&n_times(case), 8)
        } else {
            let ts: Vec<f64> = regions.iter().map(|r| r.param).collect::<Vec<_>>();
            spread(&ts, 8)
        };
        let own = pa_part
            .zip(pb_part)
            .map(|(a, b)| (a.value, b.value))
            .or_else(|| {
                self.est
                    .value(I::LARGE_M_AMPLITUDE)
                    .zip(self.est.value(I::LARGE_M_EXPONENT))
            });
        match own {
            Some((a, b)) => {
                pa.title = format!(
                    "(a) t^{} N vs m / t^{}, delta = {delta} (own collapse)",
                    short(a),
                    short(b)
                );
                pa.x_label = format!("m / t^{}", short(b));
                pa.y_label = format!("t^{} N(m,t)", short(a));
            }
            None => pa.missing(format!(
                "large-m collapse not estimated: {}",
                reason(self.est, I::LARGE_M_AMPLITUDE)
            )),
        }
        self.large_m_curves(case, own, &regions, &times, [&mut pa, &mut pb]);
        if let Some((lo, hi)) = pb.xrange() {
            let curve: Vec<(f64, f64)> = (0..80)
                .map(|i| lo * (hi / lo).powf(f64::from(i) / 79.0))
                .filter_map(|z| drawn_sticky_scaling(z).map(|f| (z, f)))
                .collect();
            pb.line(
                "sticky gas f(z), exact (aggregates)".into(),
                curve,
                Style::Guide,
                None,
            );
        }
        pb.notes.push(
            "filled: the own collapse's region (m > 2 m*, compact); f(z) is the exact aggregate distribution, not fitted"
                .into(),
        );
        if !pb.has_data() {
            pb.missing(format!("no size distribution for {}", case.name));
        }
        pa.legend = Legend::LowerLeft;
        pb.legend = Legend::LowerLeft;
        figure(&FIGURES[1], vec![pa, pb])
    }

    /// Fig. 8's curves at each time: (a) scaled by the own collapse's exponents `own`,
    /// (b) by the sticky gas's; filled where the own collapse's region (or, without
    /// one, the large-m rule after `t_c`) holds them.
    fn large_m_curves(
        &self,
        case: &CaseData,
        own: Option<(f64, f64)>,
        regions: &[Region],
        times: &[f64],
        [pa, pb]: [&mut Panel; 2],
    ) {
        let mc = self.mc();
        let tc = self.crossover(I::TC, case);
        for (i, &t) in times.iter().enumerate() {
            let cv = n_curve(case, t);
            let r = regions
                .iter()
                .find(|r| same(r.param, t))
                .map(|r| (r.lo, r.hi))
                .or_else(|| {
                    if tc.is_some_and(|tc| t >= tc) {
                        large_region(case, t, self.cfg)
                    } else {
                        None
                    }
                });
            let used = |m: f64| r.is_some_and(|(lo, hi)| in_range(m, lo, hi));
            if let Some((a, b)) = own {
                let f = t.powf(-b);
                pa.data(
                    format!("t={}", short(t)),
                    scaled(&cv, mc, |m| m * f, t.powf(a)),
                    i,
                    &|x| used(x / f),
                );
            }
            let f = t.powf(-2.0 / 3.0);
            pb.data(
                format!("t={}", short(t)),
                scaled(&cv, mc, |m| m * f, t.powf(4.0 / 3.0)),
                i,
                &|x| used(x / f),
            );
        }
    }

    pub(crate) fn fig9(&self) -> Figure {
        let tau = self.est.get(I::TAU).and_then(|e| e.value);
        let pa = self.own_small_m_t();
        let pb = self.own_small_m_delta(tau);
        let (qa, qb) = (self.paper_small_m_t(), self.paper_small_m_delta());
        figure(&FIGURES[2], vec![qa, pa, qb, pb])
    }

    /// Fig. 9 (b): the own small-m collapse in `t` at the reference delta (or the
    /// nearest delta that has one), with the `-tau` line.
    fn own_small_m_t(&self) -> Panel {
        let mc = self.mc();
        let mut pa = Panel::new("(b) own small-m collapse in t", "m / t^b", "t^alpha N(m,t)");
        // the reference delta when its collapse exists, else the nearest delta with one
        let with_part = self
            .ref_case
            .filter(|(c, _)| self.est.part(I::ALPHA, Some(&c.name), None).is_some())
            .or_else(|| {
                let mut v: Vec<(&CaseData, f64)> = self
                    .cases
                    .iter()
                    .copied()
                    .filter(|(c, _)| self.est.part(I::ALPHA, Some(&c.name), None).is_some())
                    .collect();
                v.sort_by(|a, b| {
                    let d = |x: f64| (x.ln() - self.cfg.reference_delta.ln()).abs();
                    d(a.1).total_cmp(&d(b.1))
                });
                v.first().copied()
            });
        match (self.est.get(I::ALPHA), with_part) {
            (Some(e), Some((case, delta))) if e.value.is_some() => {
                let part = self.est.part(I::ALPHA, Some(&case.name), None);
                let al = part.map_or(e.value.unwrap_or(f64::NAN), |p| p.value);
                let bb = part.and_then(|p| p.get("b")).unwrap_or(f64::NAN);
                pa.title = format!(
                    "(b) own: t^{} N vs m / t^{}, delta = {delta}",
                    short(al),
                    short(bb)
                );
                pa.x_label = format!("m / t^{}  (x1/x2 from sigma)", short(bb));
                pa.y_label = format!("t^{} N(m,t)", short(al));
                let regions = part.map(|p| p.regions.clone()).unwrap_or_default();
                let times = spread(&regions.iter().map(|r| r.param).collect::<Vec<_>>(), 8);
                for (i, &t) in times.iter().enumerate() {
                    let Some(r) = regions.iter().find(|r| same(r.param, t)) else {
                        continue;
                    };
                    let f = t.powf(-bb);
                    let cv: Curve = n_curve(case, t)
                        .into_iter()
                        .filter(|s| s.x >= 1.0 && s.x < r.hi * self.cfg.small_m_margin * 2.0)
                        .collect();
                    pa.data(
                        format!("t={}", short(t)),
                        scaled(&cv, mc, |m| m * f, t.powf(al)),
                        i,
                        &|x| in_range(x / f, r.lo, r.hi),
                    );
                }
                self.tau_line(&mut pa, case, |t| (t.powf(-bb), t.powf(al)));
                if !pa.has_data() {
                    pa.missing("no sizes below m*(t)".into());
                }
            }
            (_, None) => pa.missing(NO_STEP.into()),
            _ => pa.missing(format!(
                "alpha not estimated: {}",
                reason(self.est, I::ALPHA)
            )),
        }
        pa.legend = Legend::LowerLeft;
        pa
    }

    /// Fig. 9 (d): the own small-m collapse in `delta` at its fixed time, with the
    /// `-tau` line.
    fn own_small_m_delta(&self, tau: Option<f64>) -> Panel {
        let mc = self.mc();
        let mut pb = Panel::new(
            "(d) own small-m collapse in delta",
            "m / delta^b'",
            "delta^beta N(m,t)",
        );
        match self.est.part(I::BETA, None, None) {
            Some(part) => {
                let be = part.value;
                let bp = part.get("b'").unwrap_or(f64::NAN);
                let t = part.get("t").unwrap_or(f64::NAN);
                pb.title = format!(
                    "(d) own: delta^{} N vs m / delta^{}, t = {t}",
                    short(be),
                    short(bp)
                );
                pb.x_label = format!("m / delta^{}  (2/x2 from sigma)", short(bp));
                pb.y_label = format!("delta^{} N(m,t)", short(be));
                for (i, (case, delta)) in self.cases.iter().enumerate() {
                    let r = part.regions.iter().find(|r| same(r.param, *delta));
                    let hi = r.map_or(f64::INFINITY, |r| r.hi * 4.0);
                    let cv: Curve = n_curve(case, t)
                        .into_iter()
                        .filter(|s| s.x >= 1.0 && s.x < hi)
                        .collect();
                    let f = delta.powf(-bp);
                    pb.data(
                        format!("delta={delta}"),
                        scaled(&cv, mc, |m| m * f, delta.powf(be)),
                        i,
                        &|x| r.is_some_and(|r| in_range(x / f, r.lo, r.hi)),
                    );
                }
                if let (Some(tv), Some((lo, hi)), Some((x0, y0))) =
                    (tau, pb.xrange(), first_used(&pb))
                {
                    pb.power_law(
                        format!("slope -tau = -{}", short(tv)),
                        -tv,
                        x0,
                        y0,
                        lo,
                        hi.min(lo * 30.0),
                        Style::Line,
                        None,
                    );
                }
            }
            None => pb.missing(format!("beta not estimated: {}", reason(self.est, I::BETA))),
        }
        pb.legend = Legend::LowerLeft;
        pb
    }

    /// The paper's test in words: `S` at its exponents beside the best free `S`.
    pub(crate) fn paper_s_note(&self, id: I) -> String {
        match self.est.get(id).and_then(|e| e.parts.first()) {
            Some(p) => format!(
                "S = {} at the paper's exponents, {} at the best free collapse ({:.1} sd apart)",
                short(p.value),
                p.get("S_free").map_or("?".into(), short),
                p.get("distance").unwrap_or(f64::NAN)
            ),
            None => format!("no paper's test: {}", reason(self.est, id)),
        }
    }

    /// Fig. 9a as the paper draws it: `t^alpha N` vs `m / t^(x1/x2)` with the
    /// predicted `alpha = 1 + x1/(2 x2)` at the paper's `x1 = 3.00`, `x2 = 2.66`;
    /// filled markers in the small-m region of the program's own collapse.
    fn paper_small_m_t(&self) -> Panel {
        let (gx, gy) = I::PAPER_ALPHA.form().unwrap_or((f64::NAN, f64::NAN));
        let mut p = Panel::new(
            &format!(
                "(a) paper: t^{} N vs m / t^{} (alpha = 1 + x1/(2 x2))",
                short(gy),
                short(-gx)
            ),
            &format!("m / t^{}", short(-gx)),
            &format!("t^{} N(m,t)", short(gy)),
        );
        p.legend = Legend::LowerLeft;
        let Some((case, delta)) = self.ref_case else {
            p.missing(NO_STEP.into());
            return p;
        };
        p.title = format!("{}, delta = {delta}", p.title);
        let regions = self
            .est
            .get(I::PAPER_ALPHA)
            .and_then(|e| e.parts.first())
            .map(|q| q.regions.clone())
            .unwrap_or_default();
        let times = if regions.is_empty() {
            spread(&n_times(case), 8)
        } else {
            spread(&regions.iter().map(|r| r.param).collect::<Vec<_>>(), 8)
        };
        for (i, &t) in times.iter().enumerate() {
            let r = regions.iter().find(|r| same(r.param, t));
            let hi = r.map_or(f64::INFINITY, |r| r.hi * self.cfg.small_m_margin * 2.0);
            let cv: Curve = n_curve(case, t)
                .into_iter()
                .filter(|s| s.x >= 1.0 && s.x < hi)
                .collect();
            let f = t.powf(gx);
            p.data(
                format!("t={}", short(t)),
                scaled(&cv, self.mc(), |m| m * f, t.powf(gy)),
                i,
                &|x| r.is_some_and(|r| in_range(x / f, r.lo, r.hi)),
            );
        }
        p.notes.push(self.paper_s_note(I::PAPER_ALPHA));
        if !p.has_data() {
            p.missing(format!("no cluster_number data for {}", case.name));
        }
        p
    }

    /// Fig. 9b as the paper draws it: `delta^beta N` vs `m / delta^(2/x2)` at fixed `t`
    /// with the predicted `beta = 1/x2` at the paper's `x2 = 2.66`.
    fn paper_small_m_delta(&self) -> Panel {
        let (gx, gy) = I::PAPER_BETA.form().unwrap_or((f64::NAN, f64::NAN));
        let mut p = Panel::new(
            &format!(
                "(c) paper: delta^{} N vs m / delta^{} (beta = 1/x2)",
                short(gy),
                short(-gx)
            ),
            &format!("m / delta^{}", short(-gx)),
            &format!("delta^{} N(m,t)", short(gy)),
        );
        p.legend = Legend::LowerLeft;
        let part = self.est.get(I::PAPER_BETA).and_then(|e| e.parts.first());
        let Some(t) = self
            .est
            .part(I::BETA, None, None)
            .and_then(|q| q.get("t"))
            .or_else(|| fixed_time(self.data, self.cfg))
        else {
            p.missing("no time observed by every step case".into());
            return p;
        };
        p.title = format!("{}, t = {t}", p.title);
        let regions = part.map(|q| q.regions.clone()).unwrap_or_default();
        for (i, (case, delta)) in self.cases.iter().enumerate() {
            let r = regions.iter().find(|r| same(r.param, *delta));
            let hi = r.map_or(f64::INFINITY, |r| r.hi * 4.0);
            let cv: Curve = n_curve(case, t)
                .into_iter()
                .filter(|s| s.x >= 1.0 && s.x < hi)
                .collect();
            let f = delta.powf(gx);
            p.data(
                format!("delta={delta}"),
                scaled(&cv, self.mc(), |m| m * f, delta.powf(gy)),
                i,
                &|x| r.is_some_and(|r| in_range(x / f, r.lo, r.hi)),
            );
        }
        p.notes.push(self.paper_s_note(I::PAPER_BETA));
        if !p.has_data() {
            p.missing("no cluster_number data".into());
        }
        p
    }

    /// The tau fit of a case, drawn in the scaled coordinates of its time.
    pub(crate) fn tau_line(
        &self,
        p: &mut Panel,
        case: &CaseData,
        scale: impl Fn(f64) -> (f64, f64),
    ) {
        let Some(part) = self.est.part(I::TAU, Some(&case.name), None) else {
            return;
        };
        let Some(t) = part.get("t") else { return };
        let (fx, fy) = scale(t);
        part_line(
            p,
            part,
            fx.ln(),
            fy.ln(),
            None,
            format!(
                "tau fit at t = {}: slope {}{}",
                short(t),
                short(-part.value),
                if part.status == Status::Ok {
                    ""
                } else {
                    " (unreliable)"
                }
            ),
            None,
        );
    }
}

/// The exact sticky-gas `f(z)` where it is drawn (`0 < z <= 6`; beyond, it is too small
/// to show).
fn drawn_sticky_scaling(z: f64) -> Option<f64> {
    if !(z > 0.0 && z <= 6.0) {
        return None;
    }
    let f = theory::sticky_mass_scaling(z);
    f.is_finite().then_some(f)
}
