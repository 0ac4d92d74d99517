//! Rendering figures to files: both formats, sizes, text, determinism, robustness.

use std::fs::File;
use std::path::Path;

use vinsect_plot::{
    Figure, MultiPanel, Panel, PlotError, RefLine, Series, Span, Style, render, render_panels,
};

/// Decode a PNG, returning (width, height).
fn png_size(path: &Path) -> (u32, u32) {
    let decoder = png::Decoder::new(File::open(path).expect("open png"));
    let mut reader = decoder.read_info().expect("png header");
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).expect("png frame");
    (info.width, info.height)
}

fn sample_figure() -> Figure {
    let t: Vec<f64> = (0..200).map(|i| f64::from(i) * 0.01).collect();
    Figure {
        title: "Stroke angle against time".into(),
        x_label: "t (s)".into(),
        y_label: "φ (°)".into(),
        series: vec![
            Series::line(
                "φ",
                t.iter()
                    .map(|&t| (t, 97.0 + 5.0 * (6.0 * t).sin()))
                    .collect(),
            ),
            Series::dashed("φ target", t.iter().map(|&t| (t, 97.0)).collect()),
            Series::markers("look-ahead", vec![(0.5, 99.0), (1.0, 98.0)]),
        ],
        hlines: vec![
            RefLine::new(97.1, "trim φ̄ = 97.1°"),
            RefLine::new(90.0, "physical limit φ = 90°"),
        ],
        vlines: vec![RefLine::new(1.5, "gust")],
        spans: vec![
            Span::new(0.2, 0.4, "rising"),
            Span::new(0.6, 0.9, "descending"),
        ],
        ..Default::default()
    }
}

#[test]
fn render_writes_svg_and_png_with_text() {
    let dir = tempfile::tempdir().unwrap();
    let files = render(&sample_figure(), &dir.path().join("sub/phi")).unwrap();
    assert_eq!(files.len(), 2);
    assert_eq!(files[0], dir.path().join("sub/phi.svg"));
    assert_eq!(files[1], dir.path().join("sub/phi.png"));
    for f in &files {
        assert!(f.is_file(), "{} missing", f.display());
    }
    assert_eq!(png_size(&files[1]), (1000, 700));
    let svg = std::fs::read_to_string(&files[0]).unwrap();
    assert!(svg.contains("width=\"1000\"") && svg.contains("height=\"700\""));
    for text in [
        "Stroke angle against time",
        "t (s)",
        "φ (°)",
        "trim φ̄ = 97.1°",
        "gust",
        "rising",
        "look-ahead",
    ] {
        assert!(svg.contains(text), "SVG lacks {text:?}");
    }
    assert!(svg.contains("font-family=\"sans-serif\""));
}

#[test]
fn custom_size_and_dots_in_the_stem() {
    let dir = tempfile::tempdir().unwrap();
    let fig = Figure {
        size_px: (640, 480),
        ..sample_figure()
    };
    let files = render(&fig, &dir.path().join("run.v2")).unwrap();
    assert!(files[0].ends_with("run.v2.svg"));
    assert_eq!(png_size(&files[1]), (640, 480));
}

#[test]
fn svg_output_is_deterministic() {
    let dir = tempfile::tempdir().unwrap();
    let a = render(&sample_figure(), &dir.path().join("a")).unwrap();
    let b = render(&sample_figure(), &dir.path().join("b")).unwrap();
    let (sa, sb) = (std::fs::read(&a[0]).unwrap(), std::fs::read(&b[0]).unwrap());
    assert!(!sa.is_empty());
    assert!(sa == sb, "two renders of the same figure differ");
}

#[test]
fn awkward_data_does_not_panic() {
    let dir = tempfile::tempdir().unwrap();
    let nan = f64::NAN;
    let cases: Vec<(&str, Figure)> = vec![
        ("no_series", Figure::default()),
        (
            "empty_series",
            Figure {
                series: vec![Series::line("empty", vec![])],
                ..Default::default()
            },
        ),
        (
            "all_nan",
            Figure {
                series: vec![Series::line("nan", vec![(nan, nan), (1.0, nan)])],
                ..Default::default()
            },
        ),
        (
            "nan_gaps_and_infinities",
            Figure {
                series: vec![Series::line(
                    "gappy",
                    vec![
                        (0.0, 1.0),
                        (1.0, nan),
                        (2.0, 3.0),
                        (3.0, f64::INFINITY),
                        (4.0, 2.0),
                    ],
                )],
                ..Default::default()
            },
        ),
        (
            "single_point",
            Figure {
                series: vec![Series::line("one", vec![(1.0, 2.0)])],
                equal_aspect: true,
                ..Default::default()
            },
        ),
        (
            "constant",
            Figure {
                series: vec![Series::line(
                    "flat",
                    (0..10).map(|i| (1.0, f64::from(i) * 0.0 + 5.0)).collect(),
                )],
                ..Default::default()
            },
        ),
        (
            "zeros",
            Figure {
                series: vec![Series::new(
                    "zero",
                    vec![(0.0, 0.0), (0.0, 0.0)],
                    Style::LineMarkers,
                )],
                ..Default::default()
            },
        ),
        (
            "huge_and_tiny",
            Figure {
                series: vec![Series::line(
                    "wide",
                    vec![(-1e300, 1e-300), (1e300, -1e-300)],
                )],
                ..Default::default()
            },
        ),
        (
            "log_with_nonpositive",
            Figure {
                series: vec![Series::line(
                    "log",
                    vec![
                        (0.0, 1.0),
                        (-1.0, 2.0),
                        (10.0, 0.0),
                        (100.0, 1e-3),
                        (1000.0, 1e-6),
                    ],
                )],
                x_log: true,
                y_log: true,
                ..Default::default()
            },
        ),
        (
            "log_narrow",
            Figure {
                series: vec![Series::line("narrow", vec![(3.0, 3.0), (4.0, 3.5)])],
                x_log: true,
                y_log: true,
                ..Default::default()
            },
        ),
        (
            "fixed_ranges_clip",
            Figure {
                series: vec![
                    Series::line("clipped", vec![(-10.0, -10.0), (10.0, 10.0)]),
                    Series::markers("outside", vec![(50.0, 50.0)]),
                ],
                hlines: vec![RefLine::new(100.0, "off the plot")],
                x_range: Some((-1.0, 1.0)),
                y_range: Some((-1.0, 1.0)),
                ..Default::default()
            },
        ),
        (
            "nan_reference_lines_and_spans",
            Figure {
                series: vec![Series::line("ok", vec![(0.0, 0.0), (1.0, 1.0)])],
                hlines: vec![RefLine::new(nan, "nan")],
                vlines: vec![RefLine::new(f64::INFINITY, "inf")],
                spans: vec![Span::new(nan, 1.0, "bad"), Span::new(0.8, 0.2, "reversed")],
                ..Default::default()
            },
        ),
        (
            "long_labels_and_markup",
            Figure {
                title: "a <b> & \"c\" — very long title ".repeat(6),
                y_label: "y".repeat(200),
                series: vec![Series::line("x".repeat(300), vec![(0.0, 0.0), (1.0, 1.0)])],
                ..Default::default()
            },
        ),
    ];
    for (name, fig) in cases {
        let files = render(&fig, &dir.path().join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(png_size(&files[1]), (1000, 700), "{name}");
    }
    let svg = std::fs::read_to_string(dir.path().join("long_labels_and_markup.svg")).unwrap();
    assert!(svg.contains("a &lt;b&gt; &amp;"), "markup must be escaped");
}

#[test]
fn invalid_figures_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let bad = [
        Figure {
            x_range: Some((1.0, 1.0)),
            ..Default::default()
        },
        Figure {
            y_range: Some((f64::NAN, 1.0)),
            ..Default::default()
        },
        Figure {
            x_log: true,
            x_range: Some((0.0, 10.0)),
            ..Default::default()
        },
        Figure {
            size_px: (10, 10),
            ..Default::default()
        },
    ];
    for fig in bad {
        let err = render(&fig, &dir.path().join("bad")).unwrap_err();
        assert!(matches!(err, PlotError::InvalidFigure(_)), "{err}");
    }
    assert!(!dir.path().join("bad.svg").exists());
    let err = render_panels(&MultiPanel::default(), &dir.path().join("none")).unwrap_err();
    assert!(matches!(err, PlotError::InvalidFigure(_)));
}

#[test]
fn unwritable_output_names_the_path() {
    let dir = tempfile::tempdir().unwrap();
    // A file where a directory is needed.
    let blocker = dir.path().join("file");
    std::fs::write(&blocker, "x").unwrap();
    let err = render(&sample_figure(), &blocker.join("fig")).unwrap_err();
    assert!(err.to_string().contains("file"), "{err}");
}

#[test]
fn stacked_panels_share_x() {
    let dir = tempfile::tempdir().unwrap();
    let t: Vec<f64> = (0..100).map(|i| f64::from(i) * 0.02).collect();
    let fig = MultiPanel {
        title: "θ and φ".into(),
        x_label: "t (s)".into(),
        panels: vec![
            Panel {
                y_label: "θ (°)".into(),
                series: vec![Series::line("θ", t.iter().map(|&t| (t, t.sin())).collect())],
                hlines: vec![RefLine::new(0.0, "trim θ̄ = 0°")],
                ..Default::default()
            },
            Panel {
                y_label: "φ (°)".into(),
                series: vec![Series::line(
                    "φ",
                    t.iter().map(|&t| (t + 1.0, 90.0 + t)).collect(),
                )],
                ..Default::default()
            },
        ],
        spans: vec![Span::new(0.5, 0.7, "saturated")],
        ..Default::default()
    };
    let files = render_panels(&fig, &dir.path().join("panels")).unwrap();
    assert_eq!(png_size(&files[1]), (1000, 700));
    let svg = std::fs::read_to_string(&files[0]).unwrap();
    for text in ["θ and φ", "θ (°)", "φ (°)", "t (s)", "saturated"] {
        assert!(svg.contains(text), "SVG lacks {text:?}");
    }
    // The x-axis label is drawn once, under the bottom panel.
    assert_eq!(svg.matches("\nt (s)\n").count(), 1);
}

#[test]
fn dense_series_are_thinned_in_the_svg() {
    let dir = tempfile::tempdir().unwrap();
    let pts: Vec<(f64, f64)> = (0..200_000)
        .map(|i| (f64::from(i), f64::from(i % 7)))
        .collect();
    let fig = Figure {
        series: vec![Series::line("dense", pts)],
        ..Default::default()
    };
    let files = render(&fig, &dir.path().join("dense")).unwrap();
    let size = std::fs::metadata(&files[0]).unwrap().len();
    assert!(size < 2_000_000, "SVG is {size} bytes");
}
