//! The paper's nine figures and the energy figure, as PNG and SVG.
//!
//! Building a figure ([`build_figures`]) and drawing it ([`render`]) are separate: a
//! [`Figure`] is plain data (panels, series, points, notes), so tests can check what
//! a figure shows without parsing pictures. Axes are log-log, in reduced units
//! (lengths in initial spacing, times in spacing / velocity width); error bars are the
//! tables' standard errors; lines are power laws with the program's own estimates.
//! A panel without data says why inside the picture.
//!
//! Text uses DejaVu Sans, embedded in the binary (`assets/DejaVuSans.ttf`, Bitstream
//! Vera license in `assets/DejaVuSans-LICENSE.txt`), so no system font or fontconfig
//! is needed.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::data::{CaseData, Curve, Sample, SizeTable, StudyData, same};
use crate::error::AnalysisError;
use crate::estimate::{Estimates, Qty, crossover_size, fixed_time, short, size_series};
use crate::exact;

/// File stems of the figures, in the paper's order, then the energy figure.
pub const FIGURE_NAMES: [&str; 10] = [
    "fig01_sigma",
    "fig02_sigma_collapse",
    "fig03_uc2",
    "fig04_sigma_max",
    "fig05_fragmentation_delta",
    "fig06_fragmentation_size",
    "fig07_cluster_number",
    "fig08_large_m_collapse",
    "fig09_small_m_collapse",
    "fig10_energy",
];

/// One-line captions, in the order of [`FIGURE_NAMES`].
pub const FIGURE_CAPTIONS: [&str; 10] = [
    "Fig. 1: sigma vs t for several delta, m = 19 and 76",
    "Fig. 2: collapse of sigma by (a) t delta^(2/x1), (b) t m^(-x2/x1)",
    "Fig. 3: <u_c^2> vs t",
    "Fig. 4: sigma_max vs t",
    "Fig. 5: W_f vs t for several delta (m = 19); inset: W_f and sigma",
    "Fig. 6: W_f vs t for several m; inset: collapse",
    "Fig. 7: N(m,t) (a) several t, (b) several delta at fixed t",
    "Fig. 8: large-m collapse t^a N vs m / t^b",
    "Fig. 9: small-m collapses (a) in t, (b) in delta",
    "Energy: E t^(2/3) vs t, Haff regime and sticky-gas constant",
];

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
const FAMILY: &str = "sans-serif";

fn register_font() -> Result<(), String> {
    static DONE: OnceLock<Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        for style in [
            FontStyle::Normal,
            FontStyle::Bold,
            FontStyle::Italic,
            FontStyle::Oblique,
        ] {
            plotters::style::register_font(FAMILY, style, FONT)
                .map_err(|_| "the embedded font is not a valid TTF".to_string())?;
        }
        Ok(())
    })
    .clone()
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// Markers with error bars (data).
    Markers,
    /// A line (a fit or a theory curve).
    Line,
    /// A dashed reference line (a theory constant or guide).
    Guide,
}

/// One series of a panel.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// `(x, y, stderr)`; `stderr` is `NaN` where there is none.
    pub points: Vec<(f64, f64, f64)>,
    /// Markers, line or guide.
    pub style: Style,
}

/// One panel (or inset).
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// Title.
    pub title: String,
    /// x-axis label with units.
    pub x_label: String,
    /// y-axis label with units.
    pub y_label: String,
    /// Series.
    pub series: Vec<Series>,
    /// What is missing (shown in the panel).
    pub notes: Vec<String>,
    /// An inset drawn in the upper right.
    pub inset: Option<Box<Panel>>,
}

impl Panel {
    fn new(title: &str, x: &str, y: &str) -> Self {
        Panel {
            title: title.to_string(),
            x_label: x.to_string(),
            y_label: y.to_string(),
            series: Vec::new(),
            notes: Vec::new(),
            inset: None,
        }
    }

    fn data(&mut self, label: String, points: Vec<(f64, f64, f64)>) {
        let pts: Vec<(f64, f64, f64)> = points
            .into_iter()
            .filter(|p| p.0 > 0.0 && p.1 > 0.0 && p.0.is_finite() && p.1.is_finite())
            .collect();
        if !pts.is_empty() {
            self.series.push(Series {
                label,
                points: pts,
                style: Style::Markers,
            });
        }
    }

    fn line(&mut self, label: String, points: Vec<(f64, f64)>, style: Style) {
        let pts: Vec<(f64, f64, f64)> = points
            .into_iter()
            .filter(|p| p.0 > 0.0 && p.1 > 0.0 && p.0.is_finite() && p.1.is_finite())
            .map(|(x, y)| (x, y, f64::NAN))
            .collect();
        if pts.len() >= 2 {
            self.series.push(Series {
                label,
                points: pts,
                style,
            });
        }
    }

    /// A power law `y = A x^s` through the point `(x0, y0)`, drawn over `[lo, hi]`.
    fn power_law(&mut self, label: String, s: f64, x0: f64, y0: f64, lo: f64, hi: f64) {
        if !(s.is_finite() && x0 > 0.0 && y0 > 0.0 && lo > 0.0 && hi > lo) {
            return;
        }
        let pts = (0..=20)
            .map(|i| {
                let x = (lo.ln() + (hi.ln() - lo.ln()) * f64::from(i) / 20.0).exp();
                (x, y0 * (x / x0).powf(s))
            })
            .collect();
        self.line(label, pts, Style::Line);
    }

    /// Number of data series (markers).
    #[must_use]
    pub fn data_series(&self) -> usize {
        self.series
            .iter()
            .filter(|s| s.style == Style::Markers)
            .count()
    }

    fn has_data(&self) -> bool {
        self.data_series() > 0
    }

    fn missing(&mut self, why: String) {
        self.notes.push(why);
    }
}

/// A figure: name, caption, panels side by side.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// File stem.
    pub name: String,
    /// Caption.
    pub caption: String,
    /// Panels, left to right.
    pub panels: Vec<Panel>,
}

fn pts(c: &Curve, min_count: f64) -> Vec<(f64, f64, f64)> {
    c.iter()
        .filter(|s| s.usable(min_count))
        .map(|s| (s.x, s.mean, s.stderr))
        .collect()
}

fn nearest_case<'a>(cases: &[(&'a CaseData, f64)], delta: f64) -> Option<(&'a CaseData, f64)> {
    cases
        .iter()
        .min_by(|a, b| {
            (a.1.ln() - delta.ln())
                .abs()
                .total_cmp(&(b.1.ln() - delta.ln()).abs())
        })
        .copied()
}

fn scaled(c: &Curve, min_count: f64, fx: impl Fn(f64) -> f64, fy: f64) -> Vec<(f64, f64, f64)> {
    c.iter()
        .filter(|s| s.usable(min_count))
        .map(|s| (fx(s.x), s.mean * fy, s.stderr * fy))
        .collect()
}

fn xrange(p: &Panel) -> Option<(f64, f64)> {
    let xs: Vec<f64> = p
        .series
        .iter()
        .filter(|s| s.style == Style::Markers)
        .flat_map(|s| s.points.iter().map(|q| q.0))
        .collect();
    let lo = xs.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = xs.iter().copied().fold(0.0, f64::max);
    (lo.is_finite() && hi > 0.0).then_some((lo, hi.max(lo * 1.0001)))
}

fn first_point(p: &Panel) -> Option<(f64, f64)> {
    p.series
        .iter()
        .find(|s| s.style == Style::Markers)
        .and_then(|s| s.points.first())
        .map(|q| (q.0, q.1))
}

/// Builds all figures from the data and the estimates.
#[must_use]
pub fn build_figures(data: &StudyData, est: &Estimates) -> Vec<Figure> {
    let cfg = &est.config;
    let mc = cfg.min_count;
    let cases = data.step_cases();
    let ref_case = nearest_case(&cases, cfg.reference_delta);
    let frag_case = nearest_case(&cases, cfg.fragmentation_delta);
    let no_step = "no step-law case in this run".to_string();
    let sizes = &cfg.reference_sizes;
    let sizes_txt = sizes
        .iter()
        .map(|m| format!("{m}"))
        .collect::<Vec<_>>()
        .join(", ");
    let x1 = est.value("x1");
    let c = est.value("x2_over_x1");
    let mut figs = Vec::new();

    // ---- Fig. 1
    let mut p = Panel::new(
        &format!("sigma vs t, m = {sizes_txt}"),
        "t  [spacing / velocity width]",
        "sigma  [velocity width^2]",
    );
    for (case, delta) in &cases {
        for &m in sizes {
            if let Some((cv, label)) = size_series(case, Qty::Sigma, m, mc, 1) {
                p.data(format!("delta={delta}, {label}"), pts(&cv, mc));
            }
        }
    }
    if let Some(e) = est.get("x1_slope") {
        if let Some(part) = e.parts.first() {
            if let (Some(r), Some(a)) = (
                &part.range,
                part.other.iter().find(|o| o.0 == "amplitude_ln"),
            ) {
                let y0 = (a.1 + (-part.value) * r.lo.ln()).exp();
                p.power_law(
                    format!(
                        "fit t^-{} ({})",
                        short(part.value),
                        part.case.clone().unwrap_or_default()
                    ),
                    -part.value,
                    r.lo,
                    y0,
                    r.lo,
                    r.hi,
                );
            }
        }
    }
    if !p.has_data() {
        p.missing(if cases.is_empty() {
            no_step.clone()
        } else {
            format!("no sigma data at m = {sizes_txt} (never seen with >= {mc} clusters)")
        });
    }
    figs.push(Figure {
        name: FIGURE_NAMES[0].into(),
        caption: FIGURE_CAPTIONS[0].into(),
        panels: vec![p],
    });

    // ---- Fig. 2
    let mut pa = Panel::new(
        "(a) sigma delta^-2 vs t delta^(2/x1)",
        "t delta^(2/x1)  [reduced units]",
        "sigma / delta^2",
    );
    let m0 = sizes.first().copied().unwrap_or(19.0);
    match x1 {
        Some(x1v) => {
            for (case, delta) in &cases {
                if let Some((cv, label)) = size_series(case, Qty::Sigma, m0, mc, 1) {
                    let a = 2.0 / x1v;
                    pa.data(
                        format!("delta={delta}, {label}"),
                        scaled(&cv, mc, |t| t * delta.powf(a), delta.powi(-2)),
                    );
                }
            }
            pa.title = format!(
                "(a) sigma delta^-2 vs t delta^{}, m = {m0}",
                short(2.0 / x1v)
            );
            if let (Some((x0, y0)), Some((lo, hi))) = (first_point(&pa), xrange(&pa)) {
                pa.power_law(
                    format!("slope -x1 = -{}", short(x1v)),
                    -x1v,
                    x0,
                    y0,
                    lo,
                    (lo * hi).sqrt(),
                );
            }
            if !pa.has_data() {
                pa.missing(format!("no sigma data at m = {m0}"));
            }
        }
        None => pa.missing(format!(
            "x1 not estimated: {}",
            est.get("x1")
                .and_then(|e| e.reason.clone())
                .unwrap_or_default()
        )),
    }
    let mut pb = Panel::new(
        "(b) sigma delta^-2 vs t m^(-x2/x1)",
        "t m^(-x2/x1)  [reduced units]",
        "sigma / delta^2",
    );
    match (c, ref_case) {
        (Some(cv), Some((case, delta))) => {
            pb.title = format!("(b) sigma delta^-2 vs t m^-{}, delta = {delta}", short(cv));
            let fam: Vec<f64> = est
                .get("x2_over_x1")
                .and_then(|e| {
                    e.parts
                        .iter()
                        .find(|p| p.case.as_deref() == Some(&case.name))
                })
                .map(|p| p.family.clone())
                .unwrap_or_default();
            if let Some(sig) = &case.sigma {
                for m in fam {
                    pb.data(
                        format!("m={m}"),
                        scaled(&sig.at_size(m), mc, |t| t * m.powf(-cv), delta.powi(-2)),
                    );
                }
            }
            if let (Some(x1v), Some((x0, y0)), Some((lo, hi))) = (x1, first_point(&pb), xrange(&pb))
            {
                pb.power_law(
                    format!("slope -x1 = -{}", short(x1v)),
                    -x1v,
                    x0,
                    y0,
                    lo,
                    (lo * hi).sqrt(),
                );
            }
            if !pb.has_data() {
                pb.missing(format!("no sizes with sigma data for {}", case.name));
            }
        }
        (None, _) => pb.missing(format!(
            "x2/x1 not estimated: {}",
            est.get("x2_over_x1")
                .and_then(|e| e.reason.clone())
                .unwrap_or_default()
        )),
        (_, None) => pb.missing(no_step.clone()),
    }
    figs.push(Figure {
        name: FIGURE_NAMES[1].into(),
        caption: FIGURE_CAPTIONS[1].into(),
        panels: vec![pa, pb],
    });

    // ---- Fig. 3
    let mut p = Panel::new(
        &format!("<u_c^2> vs t, m = {sizes_txt}"),
        "t  [spacing / velocity width]",
        "<u_c^2>  [velocity width^2]",
    );
    for (case, delta) in &cases {
        for &m in sizes {
            if let Some((cv, label)) = size_series(case, Qty::Uc2, m, mc, 1) {
                p.data(format!("delta={delta}, {label}"), pts(&cv, mc));
            }
        }
    }
    fit_line(&mut p, est, "uc2_slope", "fit t^");
    if !p.has_data() {
        p.missing(format!("no <u_c^2> data at m = {sizes_txt}"));
    }
    figs.push(Figure {
        name: FIGURE_NAMES[2].into(),
        caption: FIGURE_CAPTIONS[2].into(),
        panels: vec![p],
    });

    // ---- Fig. 4
    let mut p = Panel::new(
        "sigma_max vs t",
        "t  [spacing / velocity width]",
        "sigma_max  [velocity width^2]",
    );
    for (case, delta) in &cases {
        if let Some(s) = &case.largest_sigma {
            p.data(format!("delta={delta}"), pts(&s.samples, mc));
        }
    }
    fit_line(&mut p, est, "sigma_max_slope", "fit t^");
    if !p.has_data() {
        p.missing("no largest_sigma.csv data".into());
    }
    figs.push(Figure {
        name: FIGURE_NAMES[3].into(),
        caption: FIGURE_CAPTIONS[3].into(),
        panels: vec![p],
    });

    // ---- Fig. 5
    let mut p = Panel::new(
        &format!("W_f vs t, m = {m0}"),
        "t  [spacing / velocity width]",
        "W_f  [1 / time]",
    );
    for (case, delta) in &cases {
        if let Some((cv, label)) = size_series(case, Qty::Frag, m0, mc, 1) {
            p.data(format!("delta={delta}, {label}"), pts(&cv, mc));
        }
    }
    if !p.has_data() {
        p.missing(format!("no fragmentation data at m = {m0}"));
    }
    let mut inset = Panel::new("W_f and sigma", "t", "W_f, sigma");
    if let Some((case, delta)) = ref_case {
        inset.title = format!("delta = {delta}, m = {m0}");
        if let Some((cv, _)) = size_series(case, Qty::Frag, m0, mc, 1) {
            inset.data("W_f".into(), pts(&cv, mc));
        }
        if let Some((cv, _)) = size_series(case, Qty::Sigma, m0, mc, 1) {
            inset.data("sigma".into(), pts(&cv, mc));
        }
        if let Some(e) = est.get(&format!("t1[{}]", case.name)).and_then(|e| e.value) {
            inset.line(
                format!("t1 = {}", short(e)),
                vec![(e, delta * delta * 1e-3), (e, 1.0)],
                Style::Guide,
            );
        }
    }
    if !inset.has_data() {
        inset.missing("no data".into());
    }
    p.inset = Some(Box::new(inset));
    figs.push(Figure {
        name: FIGURE_NAMES[4].into(),
        caption: FIGURE_CAPTIONS[4].into(),
        panels: vec![p],
    });

    // ---- Fig. 6
    let mut p = Panel::new(
        "W_f vs t, several m",
        "t  [spacing / velocity width]",
        "W_f  [1 / time]",
    );
    let mut inset = Panel::new("W_f m^-eta vs t m^-c", "t m^(-x2/x1)", "W_f m^(-eta)");
    match frag_case {
        Some((case, delta)) => {
            p.title = format!("W_f vs t, delta = {delta}");
            let fam: Vec<f64> = est
                .get("eta")
                .and_then(|e| {
                    e.parts
                        .iter()
                        .find(|p| p.case.as_deref() == Some(&case.name))
                })
                .map(|p| p.family.clone())
                .unwrap_or_else(|| sizes.clone());
            let derived;
            let table: Option<&SizeTable> = match (&case.fragmentation, &case.transitions) {
                (Some(f), _) => Some(f),
                (None, Some(t)) => {
                    derived = t.fragmentation();
                    Some(&derived)
                }
                _ => None,
            };
            if let Some(t) = table {
                for &m in &fam {
                    p.data(format!("m={m}"), pts(&t.at_size(m), mc));
                }
                match (est.value("eta"), c) {
                    (Some(eta), Some(cv)) => {
                        inset.title = format!("eta = {}, c = {}", short(eta), short(cv));
                        for &m in &fam {
                            inset.data(
                                format!("m={m}"),
                                scaled(&t.at_size(m), mc, |tt| tt * m.powf(-cv), m.powf(-eta)),
                            );
                        }
                    }
                    _ => inset.missing("eta not estimated".into()),
                }
            }
            if !p.has_data() {
                p.missing(format!("no fragmentation data for {}", case.name));
            }
        }
        None => p.missing(no_step.clone()),
    }
    if !inset.has_data() && inset.notes.is_empty() {
        inset.missing("no data".into());
    }
    p.inset = Some(Box::new(inset));
    figs.push(Figure {
        name: FIGURE_NAMES[5].into(),
        caption: FIGURE_CAPTIONS[5].into(),
        panels: vec![p],
    });

    // ---- Fig. 7
    let mut pa = Panel::new(
        "(a) N(m,t), several t",
        "m  [particles]",
        "N(m,t)  [per box, per unit m]",
    );
    if let Some((case, delta)) = ref_case {
        pa.title = format!("(a) N(m,t), delta = {delta}");
        let times = case_times(case);
        for t in spread(&times, 6) {
            let cv = n_curve(case, t);
            pa.data(format!("t={t}"), pts(&cv, mc));
        }
        if !pa.has_data() {
            pa.missing(format!("no cluster_number data for {}", case.name));
        }
    } else {
        pa.missing(no_step.clone());
    }
    let t_fix = fixed_time(data, cfg.fixed_time);
    let mut pb = Panel::new(
        "(b) N(m,t), several delta",
        "m  [particles]",
        "N(m,t)  [per box, per unit m]",
    );
    match t_fix {
        Some(t) => {
            pb.title = format!("(b) N(m, t = {t}), several delta");
            if !same(t, cfg.fixed_time) {
                pb.notes.push(format!(
                    "t = {} not observed: largest common time used",
                    cfg.fixed_time
                ));
            }
            for (case, delta) in &cases {
                pb.data(format!("delta={delta}"), pts(&n_curve(case, t), mc));
            }
        }
        None => pb.missing("no time observed by every step case".into()),
    }
    figs.push(Figure {
        name: FIGURE_NAMES[6].into(),
        caption: FIGURE_CAPTIONS[6].into(),
        panels: vec![pa, pb],
    });

    // ---- Fig. 8
    let (a8, b8, own) = match (
        est.value("large_m_amplitude"),
        est.value("large_m_exponent"),
    ) {
        (Some(a), Some(b)) => (a, b, true),
        _ => (4.0 / 3.0, 2.0 / 3.0, false),
    };
    let mut p = Panel::new(
        &format!("t^{} N vs m / t^{}", short(a8), short(b8)),
        &format!("m / t^{}", short(b8)),
        &format!("t^{} N(m,t)", short(a8)),
    );
    if !own {
        p.notes
            .push("own large-m collapse not available: sticky-gas exponents 4/3, 2/3 used".into());
    }
    if let Some((case, delta)) = ref_case {
        p.title = format!("{}, delta = {delta}", p.title);
        for t in spread(&case_times(case), 8) {
            let cut = crossover_size(case, t, mc).unwrap_or(0.0);
            let cv: Curve = n_curve(case, t).into_iter().filter(|s| s.x > cut).collect();
            p.data(
                format!("t={t}"),
                scaled(&cv, mc, |m| m * t.powf(-b8), t.powf(a8)),
            );
        }
        if !p.has_data() {
            p.missing(format!("no sizes above m*(t) for {}", case.name));
        }
    } else {
        p.missing(no_step.clone());
    }
    let curve: Vec<(f64, f64)> = (0..60)
        .map(|i| 0.01 * 400f64.powf(f64::from(i) / 59.0))
        .filter_map(|z| exact::sticky_mass_scaling(z).map(|f| (z, f)))
        .collect();
    p.line("sticky gas f(z) (exact, stub)".into(), curve, Style::Guide);
    figs.push(Figure {
        name: FIGURE_NAMES[7].into(),
        caption: FIGURE_CAPTIONS[7].into(),
        panels: vec![p],
    });

    // ---- Fig. 9
    let tau = est.value("tau");
    let mut pa = Panel::new("(a) small-m collapse in t", "m / t^b", "t^alpha N(m,t)");
    match (est.value("alpha"), est.value("small_m_exponent"), ref_case) {
        (Some(al), Some(b), Some((case, delta))) => {
            pa.title = format!(
                "(a) t^{} N vs m / t^{}, delta = {delta}",
                short(al),
                short(b)
            );
            pa.x_label = format!("m / t^{}", short(b));
            pa.y_label = format!("t^{} N(m,t)", short(al));
            for t in spread(&case_times(case), 8) {
                let Some(cut) = crossover_size(case, t, mc) else {
                    continue;
                };
                let cv: Curve = case
                    .cluster_number
                    .as_ref()
                    .map(|n| n.at_time(t))
                    .unwrap_or_default()
                    .into_iter()
                    .filter(|s| s.x < cut)
                    .collect();
                pa.data(
                    format!("t={t}"),
                    scaled(&cv, mc, |m| m * t.powf(-b), t.powf(al)),
                );
            }
            if let (Some(tv), Some((x0, y0)), Some((lo, hi))) = (tau, first_point(&pa), xrange(&pa))
            {
                pa.power_law(format!("slope -tau = -{}", short(tv)), -tv, x0, y0, lo, hi);
            }
            if !pa.has_data() {
                pa.missing("no sizes below m*(t)".into());
            }
        }
        _ => pa.missing(format!(
            "alpha not estimated: {}",
            est.get("alpha")
                .and_then(|e| e.reason.clone())
                .unwrap_or_default()
        )),
    }
    let mut pb = Panel::new(
        "(b) small-m collapse in delta",
        "m / delta^b'",
        "delta^beta N",
    );
    match (est.value("beta"), est.value("delta_size_exponent"), t_fix) {
        (Some(be), Some(bp), Some(t)) => {
            pb.title = format!(
                "(b) delta^{} N vs m / delta^{}, t = {t}",
                short(be),
                short(bp)
            );
            pb.x_label = format!("m / delta^{}", short(bp));
            pb.y_label = format!("delta^{} N(m,t)", short(be));
            for (case, delta) in &cases {
                let Some(cut) = crossover_size(case, t, mc) else {
                    continue;
                };
                let cv: Curve = case
                    .cluster_number
                    .as_ref()
                    .map(|n| n.at_time(t))
                    .unwrap_or_default()
                    .into_iter()
                    .filter(|s| s.x < cut)
                    .collect();
                pb.data(
                    format!("delta={delta}"),
                    scaled(&cv, mc, |m| m * delta.powf(-bp), delta.powf(be)),
                );
            }
            if let (Some(tv), Some((x0, y0)), Some((lo, hi))) = (tau, first_point(&pb), xrange(&pb))
            {
                pb.power_law(format!("slope -tau = -{}", short(tv)), -tv, x0, y0, lo, hi);
            }
            if !pb.has_data() {
                pb.missing("no sizes below m*".into());
            }
        }
        _ => pb.missing(format!(
            "beta not estimated: {}",
            est.get("beta")
                .and_then(|e| e.reason.clone())
                .unwrap_or_default()
        )),
    }
    figs.push(Figure {
        name: FIGURE_NAMES[8].into(),
        caption: FIGURE_CAPTIONS[8].into(),
        panels: vec![pa, pb],
    });

    // ---- Energy
    let mut p = Panel::new(
        "E t^(2/3) vs t",
        "t  [spacing / velocity width]",
        "E t^(2/3)  [velocity width^2 time^(2/3)]",
    );
    for case in &data.cases {
        if let Some(e) = &case.energy {
            let label = match case.delta() {
                Some(d) => format!("delta={d}"),
                None => case.name.clone(),
            };
            p.data(
                label,
                scaled(&e.samples, mc, |t| t, 1.0)
                    .into_iter()
                    .map(|(t, y, s)| {
                        let f = t.powf(2.0 / 3.0);
                        (t, y * f, s * f)
                    })
                    .collect(),
            );
        }
    }
    if let Some((lo, hi)) = xrange(&p) {
        let k = exact::sticky_energy_constant();
        p.line(
            format!("sticky gas E t^(2/3) = {k:.4}"),
            vec![(lo, k), (hi, k)],
            Style::Guide,
        );
        if let Some((x0, y0)) = first_point(&p) {
            let pts = (0..=10)
                .map(|i| {
                    let x = x0 * (hi / x0).powf(f64::from(i) / 10.0 * 0.5);
                    (x, y0 * (x / x0).powf(-4.0 / 3.0))
                })
                .collect();
            p.line("Haff guide E ~ t^-2".into(), pts, Style::Guide);
        }
    }
    fit_line_scaled(&mut p, est, "energy_slope");
    if !p.has_data() {
        p.missing("no energy.csv data".into());
    }
    figs.push(Figure {
        name: FIGURE_NAMES[9].into(),
        caption: FIGURE_CAPTIONS[9].into(),
        panels: vec![p],
    });
    figs
}

/// The fitted power law of the first part of a slope estimate, over its fit range.
fn fit_line(p: &mut Panel, est: &Estimates, id: &str, prefix: &str) {
    let Some(e) = est.get(id) else { return };
    let Some(part) = e.parts.first() else { return };
    let (Some(r), Some(a)) = (
        &part.range,
        part.other.iter().find(|o| o.0 == "amplitude_ln"),
    ) else {
        return;
    };
    let s = part.value;
    let y0 = (a.1 + s * r.lo.ln()).exp();
    p.power_law(
        format!(
            "{prefix}{} ({})",
            short(s),
            part.case.clone().unwrap_or_default()
        ),
        s,
        r.lo,
        y0,
        r.lo,
        r.hi,
    );
}

/// Like [`fit_line`] for the energy figure, where `y = E t^{2/3}`.
fn fit_line_scaled(p: &mut Panel, est: &Estimates, id: &str) {
    let Some(e) = est.get(id) else { return };
    let Some(part) = e.parts.first() else { return };
    let (Some(r), Some(a)) = (
        &part.range,
        part.other.iter().find(|o| o.0 == "amplitude_ln"),
    ) else {
        return;
    };
    let s = part.value;
    let y0 = (a.1 + s * r.lo.ln()).exp() * r.lo.powf(2.0 / 3.0);
    p.power_law(
        format!(
            "fit E ~ t^{} ({})",
            short(s),
            part.case.clone().unwrap_or_default()
        ),
        s + 2.0 / 3.0,
        r.lo,
        y0,
        r.lo,
        r.hi,
    );
}

fn case_times(case: &CaseData) -> Vec<f64> {
    case.cluster_number_binned
        .as_ref()
        .map(|b| b.times())
        .or_else(|| case.cluster_number.as_ref().map(SizeTable::times))
        .unwrap_or_default()
}

/// `N(m,t)` at time `t`: binned (per unit m) when available, else exact.
fn n_curve(case: &CaseData, t: f64) -> Curve {
    match (&case.cluster_number_binned, &case.cluster_number) {
        (Some(b), _) if !b.at_time(t).is_empty() => b.at_time(t),
        (_, Some(n)) => n.at_time(t),
        _ => Vec::<Sample>::new(),
    }
}

/// Up to `k` values spread evenly (in index) over `v`, always including the last.
fn spread(v: &[f64], k: usize) -> Vec<f64> {
    if v.len() <= k || k < 2 {
        return v.to_vec();
    }
    let n = v.len();
    let mut out: Vec<f64> = (0..k).map(|i| v[i * (n - 1) / (k - 1)]).collect();
    out.dedup_by(|a, b| same(*a, *b));
    out
}

// ---------------------------------------------------------------- drawing

const COLORS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
    RGBColor(188, 189, 34),
    RGBColor(127, 127, 127),
];

fn err<E: std::fmt::Debug>(e: E) -> String {
    format!("{e:?}")
}

/// Tick text: `0.01`, `100`, `1e-05`.
fn tick(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if !(1e-3..1e5).contains(&a) {
        let e = a.log10().round();
        if (a / 10f64.powf(e) - 1.0).abs() < 1e-6 {
            format!("1e{e}")
        } else {
            format!("{v:.1e}")
        }
    } else {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

fn bounds(p: &Panel) -> Option<((f64, f64), (f64, f64))> {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, 0.0f64, f64::INFINITY, 0.0f64);
    for s in &p.series {
        for &(x, y, e) in &s.points {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
            if e.is_finite() && e > 0.0 {
                y1 = y1.max(y + e);
                if y - e > 0.0 {
                    y0 = y0.min(y - e);
                }
            }
        }
    }
    if !(x0.is_finite() && y0.is_finite() && x1 > 0.0 && y1 > 0.0) {
        return None;
    }
    let pad = |lo: f64, hi: f64| {
        let (l, h) = (lo.ln(), hi.ln());
        let d = ((h - l) * 0.06).max(0.1);
        ((l - d).exp(), (h + d).exp())
    };
    Some((pad(x0, x1), pad(y0, y1)))
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &Panel,
    small: bool,
    legend_pos: SeriesLabelPosition,
) -> Result<(), String> {
    let (fs_title, fs_label, fs_legend) = if small { (13, 11, 10) } else { (20, 15, 13) };
    let (w, h) = area.dim_in_pixel();
    let Some(((x0, x1), (y0, y1))) = bounds(p) else {
        area.draw(&Text::new(
            p.title.clone(),
            (10, 10),
            (FAMILY, fs_title).into_font(),
        ))
        .map_err(err)?;
        for (i, n) in p.notes.iter().enumerate() {
            area.draw(&Text::new(
                format!("no data: {n}"),
                (10, (h / 2) as i32 + 20 * i as i32),
                (FAMILY, fs_label).into_font().color(&RED),
            ))
            .map_err(err)?;
        }
        if p.notes.is_empty() {
            area.draw(&Text::new(
                "no data".to_string(),
                ((w / 3) as i32, (h / 2) as i32),
                (FAMILY, fs_label).into_font().color(&RED),
            ))
            .map_err(err)?;
        }
        return Ok(());
    };
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, (FAMILY, fs_title))
        .margin(if small { 4 } else { 10 })
        .x_label_area_size(if small { 30 } else { 45 })
        .y_label_area_size(if small { 45 } else { 70 })
        .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(&p.x_label)
        .y_desc(&p.y_label)
        .label_style((FAMILY, fs_label))
        .axis_desc_style((FAMILY, fs_label))
        .x_labels(if small { 4 } else { 8 })
        .y_labels(if small { 4 } else { 8 })
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(err)?;
    for (i, s) in p.series.iter().enumerate() {
        let color = COLORS[i % COLORS.len()];
        match s.style {
            Style::Markers => {
                let bars: Vec<(f64, f64, f64, f64)> = s
                    .points
                    .iter()
                    .filter(|q| q.2.is_finite() && q.2 > 0.0)
                    .map(|&(x, y, e)| (x, (y - e).max(y0), y, (y + e).min(y1)))
                    .collect();
                chart
                    .draw_series(bars.into_iter().map(|(x, lo, y, hi)| {
                        ErrorBar::new_vertical(x, lo, y, hi, color.stroke_width(1), 4)
                    }))
                    .map_err(err)?;
                chart
                    .draw_series(
                        s.points
                            .iter()
                            .map(|&(x, y, _)| Circle::new((x, y), 3, color.filled())),
                    )
                    .map_err(err)?
                    .label(&s.label)
                    .legend(move |(x, y)| Circle::new((x + 8, y), 3, color.filled()));
            }
            Style::Line | Style::Guide => {
                let lc = if s.style == Style::Guide {
                    BLACK
                } else {
                    color
                };
                let width = if s.style == Style::Guide { 1 } else { 2 };
                chart
                    .draw_series(LineSeries::new(
                        s.points.iter().map(|&(x, y, _)| (x, y)),
                        lc.stroke_width(width),
                    ))
                    .map_err(err)?
                    .label(&s.label)
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 16, y)], lc.stroke_width(width))
                    });
            }
        }
    }
    chart
        .configure_series_labels()
        .position(legend_pos)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FAMILY, fs_legend))
        .draw()
        .map_err(err)?;
    for (i, n) in p.notes.iter().enumerate() {
        area.draw(&Text::new(
            n.clone(),
            (if small { 50 } else { 80 }, h as i32 - 62 - 16 * i as i32),
            (FAMILY, fs_legend).into_font().color(&RED),
        ))
        .map_err(err)?;
    }
    Ok(())
}

fn draw_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    f: &Figure,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(err)?;
    let mut rest = root.clone();
    for p in &f.panels {
        let w = panel_width(p) as i32;
        let (area, next) = rest.split_horizontally(w);
        rest = next;
        match &p.inset {
            None => draw_panel(&area, p, false, SeriesLabelPosition::UpperRight)?,
            Some(inset) => {
                // the inset sits beside the main panel, so it hides no data
                let (main, side) = area.split_horizontally(PANEL.0 as i32);
                draw_panel(&main, p, false, SeriesLabelPosition::UpperRight)?;
                let (_, h) = side.dim_in_pixel();
                let sub = side.margin(h as i32 / 6, h as i32 / 6, 0, 10);
                let mut titled = (**inset).clone();
                titled.title = format!("inset: {}", inset.title);
                draw_panel(&sub, &titled, true, SeriesLabelPosition::UpperRight)?;
            }
        }
    }
    root.present().map_err(err)
}

/// Pixel size of one panel.
pub const PANEL: (u32, u32) = (800, 600);

/// Width of a panel in pixels: [`PANEL`], plus half of it for an inset.
#[must_use]
pub fn panel_width(p: &Panel) -> u32 {
    if p.inset.is_some() {
        PANEL.0 + PANEL.0 / 2
    } else {
        PANEL.0
    }
}

/// Draws one figure as `<dir>/<name>.png` and `<dir>/<name>.svg`.
pub fn render(f: &Figure, dir: &Path) -> Result<Vec<PathBuf>, AnalysisError> {
    let fail = |message: String| AnalysisError::Figure {
        name: f.name.clone(),
        message,
    };
    register_font().map_err(fail)?;
    std::fs::create_dir_all(dir).map_err(|e| AnalysisError::io(dir, e))?;
    let size = (
        f.panels.iter().map(panel_width).sum::<u32>().max(PANEL.0),
        PANEL.1,
    );
    let png = dir.join(format!("{}.png", f.name));
    let svg = dir.join(format!("{}.svg", f.name));
    // draw to temporary names, then rename: no half-written figure
    let tmp_png = dir.join(format!(".{}.tmp.png", f.name));
    let tmp_svg = dir.join(format!(".{}.tmp.svg", f.name));
    {
        let root = BitMapBackend::new(&tmp_png, size).into_drawing_area();
        draw_figure(&root, f).map_err(fail)?;
    }
    {
        let root = SVGBackend::new(&tmp_svg, size).into_drawing_area();
        draw_figure(&root, f).map_err(fail)?;
    }
    std::fs::rename(&tmp_png, &png).map_err(|e| AnalysisError::io(&png, e))?;
    std::fs::rename(&tmp_svg, &svg).map_err(|e| AnalysisError::io(&svg, e))?;
    Ok(vec![png, svg])
}

/// Builds and draws every figure into `dir`; returns the files written.
pub fn draw_all(
    data: &StudyData,
    est: &Estimates,
    dir: &Path,
) -> Result<Vec<PathBuf>, AnalysisError> {
    let mut out = Vec::new();
    for f in build_figures(data, est) {
        out.extend(render(&f, dir)?);
    }
    Ok(out)
}
