//! The paper's nine figures and the energy figure, as PNG and SVG.
//!
//! Building a figure ([`build_figures`]) and drawing it ([`render`], module [`draw`]) are separate: a
//! [`Figure`] is plain data (panels, series, points, notes), so tests can check what
//! a figure shows without parsing pictures. Axes are log-log, in reduced units
//! (lengths in initial spacing, times in spacing / initial velocity width, velocities
//! in the initial width); error bars are the tables' standard errors. Filled markers
//! are the points an estimate used, open markers the rest of the same data (outside
//! the fit range or collapse region). Lines are the program's own fits, drawn over
//! their fit ranges in the colour of their data; dashed lines are theory or guides
//! (`delta^2` levels, crossover times, the exact sticky-gas curves, Haff's law).
//! A panel without data says why inside the picture.
//!
//! Text uses DejaVu Sans, embedded in the binary (`assets/DejaVuSans.ttf`, Bitstream
//! Vera license in `assets/DejaVuSans-LICENSE.txt`), so no system font or fontconfig
//! is needed.

//!
//! One module per family of scaling relations, as in [`crate::estimate`]: [`sigma`]
//! (Figs. 1-2), [`growth`] (Figs. 3-4 and the energy figure), [`fragmentation`]
//! (Figs. 5-6), [`sizes`] (Figs. 7-9), [`correlations`] (Figs. 11-14); [`panel`] holds the figure data types and their
//! helpers.

pub mod correlations;
pub mod draw;
pub mod fragmentation;
pub mod growth;
pub mod panel;
pub mod sigma;
pub mod sizes;
pub mod spacetime;

use std::path::{Path, PathBuf};

pub use draw::{PANEL, figure_size, panel_width, render};
pub use growth::{Haff, haff};
pub use panel::{Figure, Legend, Panel, Series, Style};

use crate::data::text::short;
use crate::data::{CaseData, Curve, StudyData, same};
use crate::error::AnalysisError;
use crate::estimate::{EstimateId as I, Estimates, Key, Part, Status};
use crate::regime::AnalysisConfig;

/// A figure's file stem and one-line caption.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FigureInfo {
    /// File stem (`fig01_sigma`); figures are listed in the order of their stems.
    pub name: &'static str,
    /// Caption.
    pub caption: &'static str,
}

/// The figures of one family of scaling relations: what they are and how to build
/// them.
struct FamilyFigures {
    info: &'static [FigureInfo],
    build: fn(&Builder<'_>) -> Vec<Figure>,
}

/// One line per family module (a new family adds its module and one line here).
const FAMILIES: [FamilyFigures; 5] = [
    FamilyFigures {
        info: &sigma::FIGURES,
        build: sigma::build,
    },
    FamilyFigures {
        info: &growth::FIGURES,
        build: growth::build,
    },
    FamilyFigures {
        info: &fragmentation::FIGURES,
        build: fragmentation::build,
    },
    FamilyFigures {
        info: &sizes::FIGURES,
        build: sizes::build,
    },
    FamilyFigures {
        info: &correlations::FIGURES,
        build: correlations::build,
    },
];

/// Every figure, in the order of their file stems (the paper's order, then the
/// figures beyond the paper).
#[must_use]
pub fn catalog() -> Vec<FigureInfo> {
    let mut v: Vec<FigureInfo> = FAMILIES
        .iter()
        .flat_map(|f| f.info.iter().copied())
        .collect();
    v.sort_by_key(|f| f.name);
    v
}

pub(crate) fn pts(c: &Curve, min_count: f64) -> Vec<(f64, f64, f64)> {
    c.iter()
        .filter(|s| s.usable(min_count))
        .map(|s| (s.x, s.mean, s.stderr))
        .collect()
}

pub(crate) fn scaled(
    c: &Curve,
    min_count: f64,
    fx: impl Fn(f64) -> f64,
    fy: f64,
) -> Vec<(f64, f64, f64)> {
    c.iter()
        .filter(|s| s.usable(min_count))
        .map(|s| (fx(s.x), s.mean * fy, s.stderr * fy))
        .collect()
}

pub(crate) fn nearest_case<'a>(
    cases: &[(&'a CaseData, f64)],
    delta: f64,
) -> Option<(&'a CaseData, f64)> {
    cases
        .iter()
        .min_by(|a, b| {
            (a.1.ln() - delta.ln())
                .abs()
                .total_cmp(&(b.1.ln() - delta.ln()).abs())
        })
        .copied()
}

/// Up to `k` values spread evenly (in index) over `v`, always including the last.
pub(crate) fn spread(v: &[f64], k: usize) -> Vec<f64> {
    if v.len() <= k || k < 2 {
        return v.to_vec();
    }
    let n = v.len();
    let mut out: Vec<f64> = (0..k).map(|i| v[i * (n - 1) / (k - 1)]).collect();
    out.dedup_by(|a, b| same(*a, *b));
    out
}

/// The fitted line of a power-law part over its range, in scaled coordinates
/// `X = x e^{sx}`, `Y = y e^{sy}`; with `slope` given, a line of that slope through
/// the middle of the fit instead.
pub(crate) fn part_line(
    p: &mut Panel,
    part: &Part,
    sx: f64,
    sy: f64,
    slope: Option<f64>,
    label: String,
    color: Option<usize>,
) {
    let (Some(r), Some(a), Some(s)) = (&part.range, part.get("amplitude_ln"), part.get("slope"))
    else {
        return;
    };
    let (lo, hi) = (r.lo, r.hi);
    let lc = 0.5 * (lo.ln() + hi.ln());
    let yc = a + s * lc;
    let k = slope.unwrap_or(s);
    let x0 = (lc + sx).exp();
    let y0 = (yc + sy).exp();
    p.power_law(
        label,
        k,
        x0,
        y0,
        (lo.ln() + sx).exp(),
        (hi.ln() + sx).exp(),
        Style::Line,
        color,
    );
}

/// The paper's slope as a dashed guide through the middle of `part`'s fit range (the
/// figures' "solid straight line has slope ..."), labelled as the paper's.
pub(crate) fn paper_guide(p: &mut Panel, part: &Part, slope: f64) {
    let (Some(r), Some(a), Some(s)) = (&part.range, part.get("amplitude_ln"), part.get("slope"))
    else {
        return;
    };
    let xc = 0.5 * (r.lo.ln() + r.hi.ln());
    let yc = a + s * xc;
    // one decade either side of the fit's middle, or the fit range if longer, kept
    // inside the box of the data (a guide must not stretch the axes)
    let half = (0.5 * (r.hi.ln() - r.lo.ln())).max(std::f64::consts::LN_10);
    let (mut lo, mut hi) = (xc - half, xc + half);
    if let (Some((x0, x1)), Some((y0, y1))) = (p.xrange(), p.yrange()) {
        lo = lo.max(x0.ln());
        hi = hi.min(x1.ln());
        if slope != 0.0 {
            // x where the line meets the data's y bounds
            let (xa, xb) = (xc + (y0.ln() - yc) / slope, xc + (y1.ln() - yc) / slope);
            lo = lo.max(xa.min(xb));
            hi = hi.min(xa.max(xb));
        }
    }
    p.power_law(
        format!("paper: slope {}", short(slope)),
        slope,
        xc.exp(),
        yc.exp(),
        lo.exp(),
        hi.exp(),
        Style::Guide,
        None,
    );
}

pub(crate) fn fit_label(part: &Part, what: &str) -> String {
    let flag = if part.status == Status::Ok {
        ""
    } else {
        " (unreliable)"
    };
    format!(
        "{what} {}{flag}",
        short(part.get("slope").unwrap_or(part.value))
    )
}

pub(crate) fn reason(est: &Estimates, id: I) -> String {
    est.get(id)
        .and_then(|e| e.reason.clone())
        .unwrap_or_else(|| "not estimated".into())
}

pub(crate) fn in_range(x: f64, lo: f64, hi: f64) -> bool {
    x >= lo * (1.0 - 1e-9) && x <= hi * (1.0 + 1e-9)
}

/// Builds all figures from the data and the estimates.
#[must_use]
pub fn build_figures(data: &StudyData, est: &Estimates) -> Vec<Figure> {
    let cfg = &est.config;
    let cases = data.step_cases();
    let b = Builder {
        data,
        est,
        cfg,
        cases: &cases,
        ref_case: nearest_case(&cases, cfg.reference_delta),
        frag_case: nearest_case(&cases, cfg.fragmentation_delta),
    };
    let mut figs: Vec<Figure> = FAMILIES.iter().flat_map(|f| (f.build)(&b)).collect();
    figs.sort_by(|x, y| x.name.cmp(&y.name));
    figs
}

pub(crate) struct Builder<'a> {
    pub(crate) data: &'a StudyData,
    pub(crate) est: &'a Estimates,
    pub(crate) cfg: &'a AnalysisConfig,
    pub(crate) cases: &'a [(&'a CaseData, f64)],
    pub(crate) ref_case: Option<(&'a CaseData, f64)>,
    pub(crate) frag_case: Option<(&'a CaseData, f64)>,
}

pub(crate) const NO_STEP: &str = "no step-law case in this run";
pub(crate) const T_AXIS: &str = "t  [initial spacing / initial velocity width]";

/// The figure `info` with its panels.
pub(crate) fn figure(info: &FigureInfo, panels: Vec<Panel>) -> Figure {
    Figure {
        name: info.name.into(),
        caption: info.caption.into(),
        panels,
    }
}

impl Builder<'_> {
    pub(crate) fn mc(&self) -> f64 {
        self.cfg.min_count
    }

    /// A crossover time of a case (`t_c`, `t1`, `t_f`, `t_P`) as the estimates found
    /// it: the figures draw the times the analysis reports, never times of their own.
    pub(crate) fn crossover(&self, id: I, case: &CaseData) -> Option<f64> {
        self.est.value(Key::of_case(id, &case.name))
    }
}

pub(crate) fn first_used(p: &Panel) -> Option<(f64, f64)> {
    p.series
        .iter()
        .filter(|s| s.style == Style::Markers)
        .flat_map(|s| s.points.iter())
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|q| (q.0, q.1))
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
