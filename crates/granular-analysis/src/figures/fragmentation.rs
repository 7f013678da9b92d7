//! Figs. 5-6: the fragmentation rate `W_f` against `t` for several `delta` (inset:
//! with `sigma`) and several `m` (inset: its collapse); beyond the paper, Fig. 15: the
//! master equation (eq. 3) integrated with the measured rates against the measured
//! `N(m, t)` ([`crate::estimate::fragmentation::master`]).

use super::panel::{Figure, Legend, Panel, Style};
use super::{Builder, FigureInfo, NO_STEP, T_AXIS, figure, in_range, pts, reason, scaled};
use granular_core::restitution::Law;

use crate::data::tables::TimeAxis;
use crate::data::text::short;
use crate::data::{CaseData, Curve, same};
use crate::estimate::fragmentation::master::{closure, integrated, start_times};
use crate::estimate::{EstimateId as I, Region};
use crate::regime::series::{self, Qty, Source, size_series};

/// The figures of this family.
pub const FIGURES: [FigureInfo; 3] = [
    FigureInfo {
        name: "fig05_fragmentation_delta",
        caption: "Fig. 5: W_f vs t for several delta (m = 19); inset: W_f and sigma vs t (delta = 0.004, m = 19) with t1",
    },
    FigureInfo {
        name: "fig06_fragmentation_size",
        caption: "Fig. 6: (a) W_f vs t for several m (delta = 0.008); inset: the paper's collapse W_f m^-0.5 vs t m^-0.88 with its S beside the best free S; (b) the program's own collapse W_f m^-eta vs t m^(-x2/x1), when it has one",
    },
    FigureInfo {
        name: "fig15_master_equation",
        caption: "Master equation (eq. 3): (a) N(m, t) per logarithmic bin of m, measured (markers) and integrated from the start time t0 nearest t1 with the measured rates (lines: particles carried; dashed: clusters as the equation counts them), delta = 0.004; (b) the closure D_M (fraction of particles in clusters of the wrong size, over logarithmic bins of m) against t from every start time, the sticky gas dashed",
    },
];

/// Builds the figures of this family.
pub(crate) fn build(b: &Builder<'_>) -> Vec<Figure> {
    vec![b.fig5(), b.fig6(), b.fig15()]
}

impl Builder<'_> {
    /// `W_f` at one size: the exact size as the paper plots it, unless it has fewer
    /// than three times with at least `min_events` fragmentations and the logarithmic
    /// bin containing it has more (fragmentations are rare: the bin's several sizes
    /// are then the only estimate of the rate near `m`). A rate is drawn at the middle
    /// of the span its row averages (`TimeAxis::Span`), or at its base time (`Base`)
    /// beside a quantity observed at that time.
    pub(crate) fn wf_points(
        &self,
        case: &CaseData,
        m: f64,
        axis: TimeAxis,
    ) -> Option<(Curve, Source)> {
        let dt = self.data.dt.unwrap_or(1.0);
        let ev = self.cfg.min_events;
        let good = |c: &Curve| c.iter().filter(|s| s.mean * dt * s.count >= ev).count();
        let exact = series::series_on(case, Qty::Frag, Source::Exact(m), axis);
        let binned = case.fragmentation_binned.as_ref().and_then(|b| {
            let r = b.rows.iter().find(|r| r.m_lo <= m && m <= r.m_hi)?;
            Some((b.containing_on(m, axis), Source::Bin(r.m_lo, r.m_hi)))
        });
        match binned {
            Some(b) if good(&exact) < 3 && good(&b.0) > good(&exact) => Some(b),
            _ if !exact.is_empty() => Some((exact, Source::Exact(m))),
            b => b,
        }
    }

    pub(crate) fn fig5(&self) -> Figure {
        let m0 = self.cfg.m_ref();
        let mc = self.mc();
        let dt = self.data.dt.unwrap_or(1.0);
        let ev = self.cfg.min_events;
        let mut p = Panel::new(&format!("W_f vs t, m = {m0}"), T_AXIS, "W_f  [1 / time]");
        for (i, (case, delta)) in self.cases.iter().enumerate() {
            if let Some((cv, src)) = self.wf_points(case, m0, TimeAxis::Span) {
                let enough: Vec<f64> = cv
                    .iter()
                    .filter(|s| s.mean * dt * s.count >= ev)
                    .map(|s| s.x)
                    .collect();
                let used = |x: f64| enough.iter().any(|e| same(*e, x));
                p.data(
                    format!("delta={delta}, {}", src.label()),
                    pts(&cv, mc),
                    i,
                    &used,
                );
            }
        }
        for (i, (case, delta)) in self.cases.iter().enumerate() {
            if let Some(t1) = self.crossover(I::T1, case) {
                p.vertical(format!("t1 (delta={delta}) = {}", short(t1)), t1, Some(i));
            }
        }
        p.notes
            .push(format!("open markers: fewer than {ev} fragmentations seen"));
        if !p.has_data() {
            p.missing(format!("no fragmentation data at m = {m0}"));
        }
        p.legend = Legend::LowerLeft;
        let mut inset = Panel::new("W_f and sigma", "t", "W_f, sigma");
        if let Some((case, delta)) = self.ref_case {
            inset.title = format!("W_f and sigma, delta = {delta}, m = {m0}");
            // beside sigma at the same observation time: each rate at its base time
            if let Some((cv, _)) = self.wf_points(case, m0, TimeAxis::Base) {
                inset.all("W_f".into(), pts(&cv, mc), 0);
            }
            if let Some((cv, _)) = size_series(case, Qty::Sigma, m0, mc, 1) {
                inset.all("sigma".into(), pts(&cv, mc), 1);
            }
            inset.level(
                format!("delta^2 = {}", short(delta * delta)),
                delta * delta,
                Some(1),
            );
            if let Some(t1) = self.crossover(I::T1, case) {
                inset.vertical(format!("t1 = {}", short(t1)), t1, None);
            }
        }
        if !inset.has_data() {
            inset.missing("no data".into());
        }
        inset.legend = Legend::LowerLeft;
        p.inset = Some(Box::new(inset));
        figure(&FIGURES[0], vec![p])
    }

    pub(crate) fn fig6(&self) -> Figure {
        let mc = self.mc();
        let (gx, gy) = I::PAPER_ETA.form().unwrap_or((f64::NAN, f64::NAN));
        let mut p = Panel::new("W_f vs t, several m", T_AXIS, "W_f  [1 / time]");
        // the inset is the paper's: eta = 0.5, t m^-0.88; the program's own collapse
        // (when it has one) is a second panel
        let mut inset = Panel::new(
            &format!("paper: W_f m^-{} vs t m^-{}", short(-gy), short(-gx)),
            &format!("t m^-{}", short(-gx)),
            &format!("W_f m^-{}", short(-gy)),
        );
        let mut own = Panel::new("(b) own collapse", "t m^(-x2/x1)", "W_f m^(-eta)");
        let Some((case, delta)) = self.frag_case else {
            p.missing(NO_STEP.into());
            inset.missing(NO_STEP.into());
            p.inset = Some(Box::new(inset));
            return figure(&FIGURES[1], vec![p]);
        };
        p.title = format!("(a) W_f vs t, delta = {delta}");
        let part = self.est.part(I::ETA, Some(&case.name), None);
        let regions = part.map_or_else(default_sizes, |p| p.regions.clone());
        let eta_c = part.and_then(|p| Some((p.value, p.get("c")?)));
        for (i, r) in regions.iter().enumerate() {
            let Some((cv, src)) = self.wf_points(case, r.param, TimeAxis::Span) else {
                continue;
            };
            let m = r.param;
            p.data(src.label(), pts(&cv, mc), i, &|x| in_range(x, r.lo, r.hi));
            let f = m.powf(gx);
            inset.data(
                src.label(),
                scaled(&cv, mc, |t| t * f, m.powf(gy)),
                i,
                &|x| in_range(x / f, r.lo, r.hi),
            );
            if let Some((eta, c)) = eta_c {
                let f = m.powf(-c);
                own.data(
                    src.label(),
                    scaled(&cv, mc, |t| t * f, m.powf(-eta)),
                    i,
                    &|x| in_range(x / f, r.lo, r.hi),
                );
            }
        }
        inset.notes.push(self.paper_s_note(I::PAPER_ETA));
        inset.legend = Legend::LowerLeft;
        p.legend = Legend::LowerLeft;
        if !p.has_data() {
            p.missing(format!(
                "no size family for {}: {}",
                case.name,
                reason(self.est, I::ETA)
            ));
        }
        if !inset.has_data() {
            inset.missing("no data".into());
        }
        p.inset = Some(Box::new(inset));
        let Some((eta, c)) = eta_c else {
            return figure(&FIGURES[1], vec![p]);
        };
        own.title = format!(
            "(b) own collapse: eta = {}, x2/x1 = {}",
            short(eta),
            short(c)
        );
        own.x_label = format!("t m^-{}", short(c));
        own.y_label = format!("W_f m^-{}", short(eta));
        own.legend = Legend::LowerLeft;
        figure(&FIGURES[1], vec![p, own])
    }
}

impl Builder<'_> {
    pub(crate) fn fig15(&self) -> Figure {
        let dt = self.data.dt.unwrap_or(1.0);
        let mut a = Panel::new(
            "(a) N(m, t): measured and integrated",
            "m",
            "N(m, t)  [per box]",
        );
        let mut d = Panel::new(
            "(b) closure D_M against t",
            T_AXIS,
            "D_M = Σ_bins |(mN)_int - mN| / Σ mN",
        );
        let Some((case, delta)) = self.ref_case else {
            a.missing(NO_STEP.into());
            d.missing(NO_STEP.into());
            return figure(&FIGURES[2], vec![a, d]);
        };
        let starts = start_times(case);
        let t1 = self.crossover(I::T1, case);
        // the start time nearest t1 (in log t), else the middle one
        let t0 = match t1 {
            Some(t1) => starts
                .iter()
                .copied()
                .min_by(|x, y| (x / t1).ln().abs().total_cmp(&(y / t1).ln().abs())),
            None => starts.get(starts.len() / 2).copied(),
        };
        if let Some(t0) = t0 {
            a.title = format!("(a) N(m, t), delta = {delta}, from t0 = {}", short(t0));
            self.master_sizes(&mut a, case, dt, t0);
        }
        d.title = format!("(b) closure D_M over bins of m, delta = {delta} (sticky gas dashed)");
        let sticky = self
            .data
            .cases
            .iter()
            .find(|c| matches!(c.law, Law::Sticky));
        for (i, &t0) in starts.iter().enumerate() {
            let d_m = |c: &CaseData| {
                closure(c, dt, t0).map(|cl| {
                    cl.points
                        .iter()
                        .map(|p| (p.t, p.mass_binned.value, f64::NAN))
                        .collect::<Vec<_>>()
                })
            };
            if let Some(v) = d_m(case) {
                d.all(format!("t0 = {}", short(t0)), v, i);
            }
            if let Some(v) = sticky.and_then(d_m) {
                d.line(
                    String::new(),
                    v.iter().map(|p| (p.0, p.1)).collect(),
                    Style::Guide,
                    Some(i),
                );
            }
        }
        if let Some(t1) = t1 {
            d.vertical(format!("t1 = {}", short(t1)), t1, None);
        }
        d.notes.push("jackknife errors: report.md".into());
        d.legend = Legend::LowerRight;
        for p in [&mut a, &mut d] {
            if !p.has_data() {
                p.missing("no transition tables".into());
            }
        }
        figure(&FIGURES[2], vec![a, d])
    }

    /// Panel (a): the measured `N(m, t)` per logarithmic bin at `t0, 4 t0, 16 t0`, and
    /// the integrations summed over the same bins.
    fn master_sizes(&self, a: &mut Panel, case: &CaseData, dt: f64, t0: f64) {
        let mc = self.mc();
        let Some(binned) = &case.cluster_number_binned else {
            return;
        };
        for (i, f) in [1.0, 4.0, 16.0].into_iter().enumerate() {
            let t = f * t0;
            let rows: Vec<_> = binned.rows.iter().filter(|r| same(r.t, t)).collect();
            if rows.is_empty() {
                continue;
            }
            a.all(format!("t = {}", short(t)), pts(&binned.at_time(t), mc), i);
            let Some((num, per_m)) = (i > 0).then(|| integrated(case, dt, t0, t)).flatten() else {
                continue;
            };
            let line = |v: &[f64]| -> Vec<(f64, f64)> {
                (rows.iter())
                    .filter_map(|r| {
                        let (lo, hi) = (r.m_lo.max(1.0) as usize, r.m_hi as usize);
                        let sum: f64 = v.get(lo..=hi.min(v.len().saturating_sub(1)))?.iter().sum();
                        Some((r.m_mean, sum / (hi + 1 - lo) as f64))
                    })
                    .collect()
            };
            a.line(String::new(), line(&per_m), Style::Line, Some(i));
            a.line(String::new(), line(&num), Style::Guide, Some(i));
        }
        a.notes.push("per logarithmic bin, per unit m".into());
        a.legend = Legend::LowerLeft;
    }
}

/// Without a collapse: `W_f` at sizes a factor ~2 apart anyway, no region marked.
fn default_sizes() -> Vec<Region> {
    [5.0, 10.0, 19.0, 40.0, 76.0]
        .iter()
        .map(|&m| Region {
            param: m,
            lo: f64::INFINITY,
            hi: f64::INFINITY,
            points: 0,
            xs: Vec::new(),
        })
        .collect()
}
