//! Drawing a [`Figure`] with plotters, as PNG and SVG (atomically: temporary names,
//! then rename).

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::panel::{Figure, Legend, Panel, Style};
use crate::error::AnalysisError;

static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");
const FAMILY: &str = "sans-serif";

pub(crate) fn register_font() -> Result<(), String> {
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

/// The axis ranges: from the data markers (with their error bars), extended to the
/// fitted lines, but never by guides (a theory curve or a level does not stretch the
/// axes beyond a factor 3 of the data).
fn bounds(p: &Panel) -> Option<((f64, f64), (f64, f64))> {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, 0.0f64, f64::INFINITY, 0.0f64);
    for s in p.series.iter().filter(|s| s.style != Style::Guide) {
        for &(x, y, e) in &s.points {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
            if e.is_finite() && e > 0.0 {
                y1 = y1.max(y + e);
                if y - e > 0.0 {
                    y0 = y0.min((y - e).max(y / 3.0));
                }
            }
        }
    }
    if !(x0.is_finite() && y0.is_finite() && x1 > 0.0 && y1 > 0.0) {
        // guides only
        for s in &p.series {
            for &(x, y, _) in &s.points {
                x0 = x0.min(x);
                x1 = x1.max(x);
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
        }
    } else {
        for s in p.series.iter().filter(|s| s.style == Style::Guide) {
            for &(x, y, _) in &s.points {
                if x >= x0 && x <= x1 {
                    y0 = y0.min(y.max(y0 / 3.0));
                    y1 = y1.max(y.min(y1 * 3.0));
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

/// Tick positions for a log axis: decades when at least three fit (every other one
/// beyond ten), else 1-2-5 steps, else 1..9 steps.
fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let (a, b) = (lo.log10().ceil() as i32, hi.log10().floor() as i32);
    let decades: Vec<f64> = (a..=b).map(|k| 10f64.powi(k)).collect();
    if decades.len() >= 3 {
        let step = if decades.len() > 10 { 2 } else { 1 };
        return decades.into_iter().step_by(step).collect();
    }
    for mult in [
        &[1.0, 2.0, 5.0][..],
        &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0][..],
    ] {
        let v: Vec<f64> = (a - 1..=b + 1)
            .flat_map(|k| mult.iter().map(move |m| m * 10f64.powi(k)))
            .filter(|&x| x >= lo && x <= hi)
            .collect();
        if v.len() >= 3 {
            return v;
        }
    }
    // less than a decade: evenly spaced round values
    let raw = (hi - lo) / 4.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

fn legend_pos(l: Legend) -> SeriesLabelPosition {
    match l {
        Legend::UpperRight => SeriesLabelPosition::UpperRight,
        Legend::LowerLeft => SeriesLabelPosition::LowerLeft,
        Legend::UpperLeft => SeriesLabelPosition::UpperLeft,
        Legend::LowerRight => SeriesLabelPosition::LowerRight,
    }
}

/// Font sizes of a panel: title, axis labels, legend and notes.
fn font_sizes(small: bool) -> (u32, u32, u32) {
    if small { (13, 11, 10) } else { (18, 15, 12) }
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &Panel,
    small: bool,
) -> Result<(), String> {
    let (fs_title, fs_label, fs_legend) = font_sizes(small);
    let Some(((x0, x1), (y0, y1))) = bounds(p) else {
        return draw_without_data(area, p, small);
    };
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, (FAMILY, fs_title))
        .margin(if small { 4 } else { 10 })
        .x_label_area_size(if small { 30 } else { 45 })
        .y_label_area_size(if small { 50 } else { 75 })
        .build_cartesian_2d(
            (x0..x1).log_scale().with_key_points(log_ticks(x0, x1)),
            (y0..y1).log_scale().with_key_points(log_ticks(y0, y1)),
        )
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
        .bold_line_style(BLACK.mix(0.08))
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(err)?;
    for (i, s) in p.series.iter().enumerate() {
        let color = match (s.color, s.style) {
            (Some(c), _) => COLORS[c % COLORS.len()],
            (None, Style::Guide | Style::Line) => BLACK,
            (None, _) => COLORS[i % COLORS.len()],
        };
        draw_series(&mut chart, s, color, (y0, y1))?;
    }
    chart
        .configure_series_labels()
        .position(legend_pos(p.legend))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FAMILY, fs_legend))
        .draw()
        .map_err(err)?;
    let width = if small { 60 } else { 100 };
    let lines: Vec<String> = p.notes.iter().flat_map(|n| wrap(n, width)).collect();
    for (i, n) in lines.iter().enumerate() {
        area.draw(&Text::new(
            n.clone(),
            (if small { 55 } else { 90 }, 34 + 15 * i as i32),
            (FAMILY, fs_legend).into_font().color(&RGBColor(150, 0, 0)),
        ))
        .map_err(err)?;
    }
    Ok(())
}

/// A panel without data: its title, "no data" once, then its notes (why, and what
/// else it would have said).
fn draw_without_data<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &Panel,
    small: bool,
) -> Result<(), String> {
    let (fs_title, fs_label, _) = font_sizes(small);
    let (w, h) = area.dim_in_pixel();
    area.draw(&Text::new(
        p.title.clone(),
        (10, 10),
        (FAMILY, fs_title).into_font(),
    ))
    .map_err(err)?;
    let width = if small { 55 } else { 90 };
    let lines: Vec<String> = if p.notes.is_empty() {
        Vec::new()
    } else {
        std::iter::once("no data:".to_string())
            .chain(p.notes.iter().flat_map(|n| wrap(n, width)))
            .collect()
    };
    for (i, n) in lines.iter().enumerate() {
        area.draw(&Text::new(
            n.clone(),
            (10, (h / 3) as i32 + 18 * i as i32),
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
    Ok(())
}

/// One series in its style: markers with error bars (clipped to the panel's `y`
/// range), a solid line or a dashed guide, with its legend entry when labelled.
fn draw_series<'a, DB, CT>(
    chart: &mut ChartContext<'a, DB, CT>,
    s: &super::panel::Series,
    color: RGBColor,
    (y0, y1): (f64, f64),
) -> Result<(), String>
where
    DB: DrawingBackend + 'a,
    CT: CoordTranslate<From = (f64, f64)>,
{
    match s.style {
        Style::Markers | Style::Open => {
            let bars: Vec<(f64, f64, f64, f64)> = s
                .points
                .iter()
                .filter(|q| q.2.is_finite() && q.2 > 0.0)
                .map(|&(x, y, e)| (x, (y - e).clamp(y0, y1), y, (y + e).clamp(y0, y1)))
                .collect();
            chart
                .draw_series(bars.into_iter().map(|(x, lo, y, hi)| {
                    ErrorBar::new_vertical(x, lo, y, hi, color.stroke_width(1), 4)
                }))
                .map_err(err)?;
            let filled = s.style == Style::Markers;
            let shape = move |c: (f64, f64)| {
                if filled {
                    Circle::new(c, 3, color.filled())
                } else {
                    Circle::new(c, 3, color.stroke_width(1))
                }
            };
            let drawn = chart
                .draw_series(s.points.iter().map(|&(x, y, _)| shape((x, y))))
                .map_err(err)?;
            if !s.label.is_empty() {
                drawn.label(&s.label).legend(move |(x, y)| {
                    if filled {
                        Circle::new((x + 8, y), 3, color.filled())
                    } else {
                        Circle::new((x + 8, y), 3, color.stroke_width(1))
                    }
                });
            }
        }
        Style::Line => {
            let drawn = chart
                .draw_series(LineSeries::new(
                    s.points.iter().map(|&(x, y, _)| (x, y)),
                    color.stroke_width(2),
                ))
                .map_err(err)?;
            if !s.label.is_empty() {
                drawn.label(&s.label).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(2))
                });
            }
        }
        Style::Guide => {
            let drawn = chart
                .draw_series(DashedLineSeries::new(
                    s.points.iter().map(|&(x, y, _)| (x, y)),
                    6,
                    4,
                    color.stroke_width(1),
                ))
                .map_err(err)?;
            if !s.label.is_empty() {
                drawn.label(&s.label).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(1))
                });
            }
        }
    }
    Ok(())
}

/// Splits text into lines of at most `width` characters at spaces.
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut out = Vec::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        if !line.is_empty() && line.chars().count() + 1 + word.chars().count() > width {
            out.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    if !line.is_empty() {
        out.push(line);
    }
    out
}

fn draw_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    f: &Figure,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(err)?;
    if let Some(cols) = grid_columns(f) {
        let rows = f.panels.len().div_ceil(cols);
        for (p, area) in f.panels.iter().zip(root.split_evenly((rows, cols))) {
            draw_panel(&area, p, false)?;
        }
        return root.present().map_err(err);
    }
    let mut rest = root.clone();
    for p in &f.panels {
        let w = panel_width(p) as i32;
        let (area, next) = rest.split_horizontally(w);
        rest = next;
        match &p.inset {
            None => draw_panel(&area, p, false)?,
            Some(inset) => {
                // the inset sits beside the main panel, so it hides no data
                let (main, side) = area.split_horizontally(PANEL.0 as i32);
                draw_panel(&main, p, false)?;
                let (_, h) = side.dim_in_pixel();
                let sub = side.margin(h as i32 / 8, h as i32 / 8, 0, 10);
                let mut titled = (**inset).clone();
                titled.title = format!("inset: {}", inset.title);
                draw_panel(&sub, &titled, true)?;
            }
        }
    }
    root.present().map_err(err)
}

/// Columns of a grid layout: figures of more than three panels without insets are
/// drawn two panels wide (the paper's (a)-(d) pairs one above the other), the others
/// in one row.
fn grid_columns(f: &Figure) -> Option<usize> {
    (f.panels.len() > 3 && f.panels.iter().all(|p| p.inset.is_none())).then_some(2)
}

/// Pixel size of a figure: its panels side by side, or in the grid of `grid_columns`.
#[must_use]
pub fn figure_size(f: &Figure) -> (u32, u32) {
    match grid_columns(f) {
        Some(cols) => {
            let rows = f.panels.len().div_ceil(cols) as u32;
            (PANEL.0 * cols as u32, PANEL.1 * rows)
        }
        None => (
            f.panels.iter().map(panel_width).sum::<u32>().max(PANEL.0),
            PANEL.1,
        ),
    }
}

/// Pixel size of one panel.
pub const PANEL: (u32, u32) = (800, 600);

/// Width of a panel in pixels: [`PANEL`], plus 60% of it for an inset.
#[must_use]
pub fn panel_width(p: &Panel) -> u32 {
    if p.inset.is_some() {
        PANEL.0 + PANEL.0 * 3 / 5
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
    let size = figure_size(f);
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
