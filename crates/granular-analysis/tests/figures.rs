//! Figures are valid PNG and SVG files with the expected number of series, and a panel
//! whose data are missing says so instead of failing.
#![allow(clippy::unwrap_used)] // tests: a panic is the failure report

mod common;

use std::path::Path;

use common::{Truth, write_study};
use granular_analysis::data::Dataset;
use granular_analysis::estimate_all;
use granular_analysis::figures::{Style, build_figures, catalog};
use granular_observe::table_id::TableId;

fn check_png(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{}", path.display());
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let reader = decoder.read_info().unwrap();
    let info = reader.info();
    (info.width, info.height)
}

fn check_svg(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.trim_start().starts_with("<svg"), "{}", path.display());
    assert!(text.trim_end().ends_with("</svg>"), "{}", path.display());
    text
}

#[test]
fn all_figures_are_valid_png_and_svg_with_their_series() {
    let dir = tempfile::tempdir().unwrap();
    let truth = Truth {
        m_max: 200,
        ..Truth::default()
    };
    write_study(dir.path(), &truth, 2, 1.0);
    let files = granular_analysis::draw_figures(dir.path()).unwrap();
    assert_eq!(files.len(), 2 * catalog().len());
    let data = Dataset::open(dir.path()).unwrap().data;
    let est = estimate_all(&data);
    let figs = build_figures(&data, &est);
    for f in &figs {
        let png = dir.path().join("figures").join(format!("{}.png", f.name));
        let svg = dir.path().join("figures").join(format!("{}.svg", f.name));
        let (w, h) = check_png(&png);
        assert_eq!((w, h), granular_analysis::figures::figure_size(f));
        if f.panels.len() == 4 && f.panels.iter().all(|p| p.inset.is_none()) {
            // (a)-(d) in a two-by-two grid
            assert_eq!((w, h), (1600, 1200), "{}", f.name);
        } else {
            let want: u32 = f
                .panels
                .iter()
                .map(granular_analysis::figures::panel_width)
                .sum();
            assert_eq!((w, h), (want, 600), "{}", f.name);
        }
        let text = check_svg(&svg);
        // every series has its legend entry in the SVG
        for p in &f.panels {
            for s in p
                .series
                .iter()
                .chain(p.inset.iter().flat_map(|i| i.series.iter()))
            {
                assert!(
                    text.contains(&s.label),
                    "{}: legend '{}' missing",
                    f.name,
                    s.label
                );
            }
        }
    }
    let by = |n: &str| figs.iter().find(|f| f.name == n).unwrap();
    // Fig. 1: one panel per reference size (m = 19, 76), 4 deltas each, with the
    // program's own fitted lines
    let f1 = by("fig01_sigma");
    assert_eq!(f1.panels.len(), 2);
    assert_eq!(f1.panels[0].data_series(), 4);
    assert_eq!(f1.panels[1].data_series(), 4);
    assert!(f1.panels[0].fit_lines() >= 1);
    // the paper's slopes as guides beside the program's own fits
    let guide = |p: &granular_analysis::figures::Panel, what: &str| {
        p.series
            .iter()
            .any(|s| s.style == Style::Guide && s.label == format!("paper: slope {what}"))
    };
    assert!(guide(&f1.panels[0], "-3"), "{:?}", f1.panels[0].series);
    assert!(guide(&by("fig04_sigma_max").panels[0], "-1.22"));
    // Fig. 2: the paper's collapses (a) t delta^0.66, (c) t m^-0.88 with its S, beside
    // the program's own (b), (d); 4 deltas at m = 19, the sizes of the x2/x1 collapse
    let f2 = by("fig02_sigma_collapse");
    assert_eq!(f2.panels.len(), 4);
    assert!(
        f2.panels[0].title.contains("t delta^0.66"),
        "{}",
        f2.panels[0].title
    );
    assert!(
        f2.panels[2].title.contains("t m^-0.88"),
        "{}",
        f2.panels[2].title
    );
    assert!(
        f2.panels[0]
            .notes
            .iter()
            .any(|n| n.contains("at the paper's exponents"))
    );
    for p in [&f2.panels[0], &f2.panels[1]] {
        assert_eq!(p.data_series(), 4, "{}", p.title);
    }
    for p in [&f2.panels[2], &f2.panels[3]] {
        assert!(p.data_series() >= 3, "{}", p.title);
    }
    // Fig. 4: one series per delta; Fig. 7b: one per delta
    assert_eq!(by("fig04_sigma_max").panels[0].data_series(), 4);
    assert_eq!(by("fig07_cluster_number").panels[1].data_series(), 4);
    // Fig. 5 has its inset with W_f and sigma
    let f5 = by("fig05_fragmentation_delta");
    assert_eq!(f5.panels[0].inset.as_ref().unwrap().data_series(), 2);
    // Fig. 6 has its collapse inset; Fig. 8 its sticky-gas panel with the exact f(z)
    assert!(
        by("fig06_fragmentation_size").panels[0]
            .inset
            .as_ref()
            .unwrap()
            .data_series()
            >= 2
    );
    let f8 = by("fig08_large_m_collapse");
    assert_eq!(f8.panels.len(), 2);
    assert!(
        f8.panels[1]
            .series
            .iter()
            .any(|s| s.label.contains("sticky gas f(z)"))
    );
    // Fig. 9: the paper's scalings (predicted alpha and beta at its x1, x2) beside
    // the program's own collapses, with the paper's collapse measure in the panel
    let f9 = by("fig09_small_m_collapse");
    assert_eq!(f9.panels.len(), 4);
    assert!(
        f9.panels[0].title.contains("t^1.5639"),
        "{}",
        f9.panels[0].title
    );
    assert!(
        f9.panels[2].title.contains("delta^0.3759"),
        "{}",
        f9.panels[2].title
    );
    assert!(f9.panels[2].data_series() >= 3);
    assert!(
        f9.panels[0]
            .notes
            .iter()
            .any(|n| n.contains("at the paper's exponents"))
    );
    // the energy figure: every case, the sticky constant, Haff's law
    let fe = by("fig10_energy");
    assert_eq!(fe.panels[0].data_series(), 4);
    assert!(
        fe.panels[0]
            .series
            .iter()
            .any(|s| s.label.contains("0.2214"))
    );
    assert!(
        fe.panels[0]
            .series
            .iter()
            .any(|s| s.label.starts_with("Haff"))
    );
    // the largest cluster: every case by name, its fit, the exact sticky guide per N
    let fl = by("fig16_largest_cluster");
    assert_eq!(fl.panels[0].data_series(), 4);
    assert!(fl.panels[0].fit_lines() >= 1);
    let labels: Vec<&str> = fl.panels[0]
        .series
        .iter()
        .map(|s| s.label.as_str())
        .collect();
    assert!(
        labels
            .iter()
            .any(|l| l.starts_with("exact sticky gas E[M_max]")),
        "{labels:?}"
    );
    assert!(
        labels.iter().any(|l| l.starts_with("fit M_max ~ t^")),
        "{labels:?}"
    );
    // fitted lines are drawn with the program's own exponents
    assert!(
        by("fig04_sigma_max").panels[0]
            .series
            .iter()
            .any(|s| s.label.starts_with("fit, slope"))
    );
}

/// The fitted lines of Fig. 1 lie inside their fit ranges (regression: lines were
/// drawn from the first data point of a panel, over ranges that were not the fit's).
#[test]
fn fitted_lines_are_drawn_over_their_fit_ranges() {
    let dir = tempfile::tempdir().unwrap();
    write_study(dir.path(), &Truth::default(), 2, 1.0);
    let data = Dataset::open(dir.path()).unwrap().data;
    let est = estimate_all(&data);
    let figs = build_figures(&data, &est);
    let f1 = &figs[0];
    let ranges: Vec<(f64, f64)> = est
        .get(granular_analysis::estimate::EstimateId::X1_SLOPE)
        .unwrap()
        .parts
        .iter()
        .filter(|p| p.size == Some(19.0))
        .filter_map(|p| p.range.as_ref().map(|r| (r.lo, r.hi)))
        .collect();
    assert!(!ranges.is_empty());
    let lines: Vec<_> = f1.panels[0]
        .series
        .iter()
        .filter(|s| s.style == Style::Line)
        .collect();
    assert_eq!(lines.len(), ranges.len());
    for l in lines {
        let (a, b) = (l.points[0].0, l.points[l.points.len() - 1].0);
        assert!(
            ranges
                .iter()
                .any(|(lo, hi)| (a / lo - 1.0).abs() < 1e-6 && (b / hi - 1.0).abs() < 1e-6),
            "line over [{a}, {b}] is not a fit range {ranges:?}"
        );
    }
}

#[test]
fn missing_data_makes_a_panel_that_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let truth = Truth {
        deltas: vec![0.004],
        k_max: 4,
        m_max: 12,
        samples: 1.0e4,
        ..Truth::default()
    };
    write_study(dir.path(), &truth, 4, 1.0);
    // remove the sigma tables: Figs. 1, 2 and 4-inset lose their data
    for f in [TableId::Sigma, TableId::SigmaBinned, TableId::LargestSigma].map(TableId::file_name) {
        std::fs::remove_file(dir.path().join("tables/delta_0.004").join(f)).unwrap();
    }
    let files = granular_analysis::draw_figures(dir.path()).unwrap();
    assert_eq!(files.len(), 2 * catalog().len());
    let data = Dataset::open(dir.path()).unwrap().data;
    let figs = build_figures(&data, &estimate_all(&data));
    let f1 = &figs[0];
    assert_eq!(f1.panels[0].data_series(), 0);
    assert!(
        f1.panels[0].notes.iter().any(|n| n.contains("m = 19")),
        "{:?}",
        f1.panels[0].notes
    );
    let svg = std::fs::read_to_string(dir.path().join("figures/fig01_sigma.svg")).unwrap();
    assert!(svg.contains("no data"));
    for f in &files {
        if f.extension().is_some_and(|e| e == "png") {
            check_png(f);
        } else {
            check_svg(f);
        }
    }
}
