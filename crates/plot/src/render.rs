//! Layout (pure computation in pixel space) and drawing (one generic function for
//! the SVG and the bitmap backend).

use std::ffi::OsString;
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::drawing::DrawingArea;
use plotters::element::{Circle, PathElement, Rectangle, Text};
use plotters::prelude::{BitMapBackend, DrawingBackend, IntoDrawingArea, SVGBackend};
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{
    Color, FontDesc, FontFamily, FontStyle, FontTransform, RGBAColor, RGBColor, ShapeStyle,
    TextStyle,
};

use crate::PlotError;
use crate::axis::{Axis, auto_range};
use crate::figure::{Figure, MultiPanel, Panel, Style, palette_color};
use crate::font;

/// Light tints for spans, by distinct label (orange, sky blue, grey, purple).
const SPAN_COLORS: [(u8, u8, u8); 4] = [
    (0xE6, 0x9F, 0x00),
    (0x56, 0xB4, 0xE9),
    (0x80, 0x80, 0x80),
    (0xCC, 0x79, 0xA7),
];
const SPAN_ALPHA: f64 = 0.2;
const REF_COLOR: (u8, u8, u8) = (45, 45, 45);

/// Render `fig` to `out_stem.svg` and `out_stem.png` (the stem gets the extension
/// appended, so `figs/path` gives `figs/path.svg` and `figs/path.png`).
///
/// Parent directories are created. Returns the written paths, SVG first. The SVG is
/// byte-for-byte deterministic for a given figure.
///
/// # Errors
/// [`PlotError::InvalidFigure`] for a bad fixed range (non-finite, empty, or
/// non-positive on a log axis) or a size below 100×100 px; [`PlotError::Io`] /
/// [`PlotError::Draw`] when a file cannot be written.
pub fn render(fig: &Figure, out_stem: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let layout = Layout {
        title: fig.title.clone(),
        size: fig.size_px,
        panels: vec![fig.clone()],
        shared_x: false,
    };
    write_both(&layout, out_stem)
}

/// Render stacked panels sharing one x axis to `out_stem.svg` and `out_stem.png`.
///
/// # Errors
/// As [`render`]; also [`PlotError::InvalidFigure`] when there are no panels.
pub fn render_panels(fig: &MultiPanel, out_stem: &Path) -> Result<Vec<PathBuf>, PlotError> {
    if fig.panels.is_empty() {
        return Err(PlotError::InvalidFigure(
            "a multi-panel figure needs at least one panel".into(),
        ));
    }
    let n = fig.panels.len();
    let mut panels: Vec<Figure> = fig
        .panels
        .iter()
        .enumerate()
        .map(|(i, p): (usize, &Panel)| Figure {
            title: String::new(),
            x_label: if i + 1 == n {
                fig.x_label.clone()
            } else {
                String::new()
            },
            y_label: p.y_label.clone(),
            series: p.series.clone(),
            hlines: p.hlines.clone(),
            vlines: fig.vlines.clone(),
            spans: fig.spans.clone(),
            x_log: fig.x_log,
            y_log: p.y_log,
            equal_aspect: false,
            x_range: fig.x_range,
            y_range: p.y_range,
            x_ticks: Vec::new(),
            size_px: fig.size_px,
        })
        .collect();
    // One x range for all panels.
    let x_range = match fig.x_range {
        Some(r) => check_range(r, fig.x_log, "x")?,
        None => {
            let mut mm = None;
            for p in &panels {
                mm = merge(mm, x_minmax(p));
            }
            auto_range(mm, fig.x_log)
        }
    };
    for p in &mut panels {
        p.x_range = Some(x_range);
    }
    let layout = Layout {
        title: fig.title.clone(),
        size: fig.size_px,
        panels,
        shared_x: true,
    };
    write_both(&layout, out_stem)
}

/// `stem` + "." + `ext`, keeping any dots already in the stem.
pub(crate) fn with_suffix(stem: &Path, ext: &str) -> PathBuf {
    let mut s: OsString = stem.as_os_str().to_owned();
    s.push(".");
    s.push(ext);
    PathBuf::from(s)
}

fn write_both(layout: &Layout, stem: &Path) -> Result<Vec<PathBuf>, PlotError> {
    font::ensure_registered()?;
    let plan = plan_layout(layout)?;
    if let Some(parent) = stem.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(|source| PlotError::Io {
            path: parent.to_path_buf(),
            source,
        })?;
    }
    let svg = with_suffix(stem, "svg");
    let png = with_suffix(stem, "png");
    let draw_err = |path: &Path| {
        let path = path.to_path_buf();
        move |message: String| PlotError::Draw { path, message }
    };
    {
        let root = SVGBackend::new(&svg, layout.size).into_drawing_area();
        draw(&root, &plan, false).map_err(draw_err(&svg))?;
        root.present()
            .map_err(|e| e.to_string())
            .map_err(draw_err(&svg))?;
    }
    {
        let root = BitMapBackend::new(&png, layout.size).into_drawing_area();
        draw(&root, &plan, true).map_err(draw_err(&png))?;
        root.present()
            .map_err(|e| e.to_string())
            .map_err(draw_err(&png))?;
    }
    Ok(vec![svg, png])
}

/// A closed interval `(min, max)` on one axis.
type Range = (f64, f64);

struct Layout {
    title: String,
    size: (u32, u32),
    panels: Vec<Figure>,
    shared_x: bool,
}

// ---------------------------------------------------------------- planning

/// Font sizes in pixels (plotters' "size": the em box is size / 1.24 px high).
#[derive(Clone, Copy)]
struct Fonts {
    title: f64,
    tick: f64,
    desc: f64,
    legend: f64,
    reference: f64,
}

/// Everything needed to draw, in root pixel coordinates.
struct Plan {
    title: Option<(String, (i32, i32))>,
    fonts: Fonts,
    panels: Vec<PanelPlan>,
}

/// Pixel rectangle of a plotting area.
#[derive(Clone, Copy, Debug)]
struct Rect {
    x0: f64,
    y0: f64,
    w: f64,
    h: f64,
}

impl Rect {
    fn x1(&self) -> f64 {
        self.x0 + self.w - 1.0
    }
    fn y1(&self) -> f64 {
        self.y0 + self.h - 1.0
    }
    fn px(&self, xa: &Axis, ya: &Axis, x: f64, y: f64) -> (f64, f64) {
        let fx = xa.frac(x).clamp(-1e6, 1e6);
        let fy = ya.frac(y).clamp(-1e6, 1e6);
        (
            self.x0 + fx * (self.w - 1.0),
            self.y0 + (self.h - 1.0) - fy * (self.h - 1.0),
        )
    }
    fn contains(&self, p: (f64, f64)) -> bool {
        p.0 >= self.x0 - 1e-9
            && p.0 <= self.x1() + 1e-9
            && p.1 >= self.y0 - 1e-9
            && p.1 <= self.y1() + 1e-9
    }
}

struct PlannedSeries {
    style: Style,
    color: (u8, u8, u8),
    /// Clipped polylines in pixels (for line styles).
    runs: Vec<Vec<(f64, f64)>>,
    /// Marker centres in pixels (for marker styles, and single isolated points of lines).
    markers: Vec<(f64, f64)>,
}

struct RefLabel {
    text: String,
    pos: (f64, f64),
    anchor: (HPos, VPos),
    /// Box in pixels (x0, y0, x1, y1) for the background and overlap tests.
    bbox: (f64, f64, f64, f64),
}

enum LegendSample {
    Series(Style, (u8, u8, u8)),
    Span((u8, u8, u8)),
}

struct Legend {
    x0: f64,
    y0: f64,
    w: f64,
    h: f64,
    row_h: f64,
    entries: Vec<(String, LegendSample)>,
}

struct PanelPlan {
    rect: Rect,
    xa: Axis,
    ya: Axis,
    show_x_ticks: bool,
    x_label: Option<(String, (f64, f64))>,
    y_label: Option<(String, (f64, f64))>,
    spans: Vec<(f64, f64, (u8, u8, u8))>,
    hlines: Vec<f64>,
    vlines: Vec<f64>,
    ref_labels: Vec<RefLabel>,
    series: Vec<PlannedSeries>,
    legend: Option<Legend>,
    no_data: bool,
}

fn text_size(text: &str, size: f64) -> (f64, f64) {
    let font = FontDesc::new(FontFamily::Name(font::FAMILY), size, FontStyle::Normal);
    match font.box_size(text) {
        Ok((w, h)) => (f64::from(w), f64::from(h)),
        // Font registration is checked before planning; fall back to an estimate.
        Err(_) => (0.6 * size * text.chars().count() as f64, size / 1.24),
    }
}

/// `text`, shortened with "…" if it is wider than `max_w` pixels.
fn fit(text: &str, size: f64, max_w: f64) -> String {
    if text_size(text, size).0 <= max_w {
        return text.to_string();
    }
    let chars: Vec<char> = text.chars().collect();
    let (mut lo, mut hi) = (0, chars.len());
    while lo < hi {
        let mid = (lo + hi).div_ceil(2);
        let cand: String = chars[..mid].iter().chain(['…'].iter()).collect();
        if text_size(&cand, size).0 <= max_w {
            lo = mid;
        } else {
            hi = mid - 1;
        }
    }
    chars[..lo].iter().chain(['…'].iter()).collect()
}

fn merge(a: Option<(f64, f64)>, b: Option<(f64, f64)>) -> Option<(f64, f64)> {
    match (a, b) {
        (Some(a), Some(b)) => Some((a.0.min(b.0), a.1.max(b.1))),
        (a, None) => a,
        (None, b) => b,
    }
}

fn include(mm: &mut Option<(f64, f64)>, v: f64) {
    *mm = merge(*mm, Some((v, v)));
}

fn ok_value(v: f64, log: bool) -> bool {
    v.is_finite() && (!log || v > 0.0)
}

/// Data extent along x: series points, vertical lines, spans, custom ticks.
fn x_minmax(fig: &Figure) -> Option<(f64, f64)> {
    let mut mm = None;
    for s in &fig.series {
        for &(x, y) in &s.points {
            if ok_value(x, fig.x_log) && ok_value(y, fig.y_log) {
                include(&mut mm, x);
            }
        }
    }
    for l in &fig.vlines {
        if ok_value(l.value, fig.x_log) {
            include(&mut mm, l.value);
        }
    }
    for sp in &fig.spans {
        for v in [sp.x0, sp.x1] {
            if ok_value(v, fig.x_log) {
                include(&mut mm, v);
            }
        }
    }
    for (v, _) in &fig.x_ticks {
        if ok_value(*v, fig.x_log) {
            include(&mut mm, *v);
        }
    }
    mm
}

/// Data extent along y, restricted to points inside `x_range` when that is fixed.
fn y_minmax(fig: &Figure, x_range: Option<(f64, f64)>) -> Option<(f64, f64)> {
    let mut mm = None;
    for s in &fig.series {
        for &(x, y) in &s.points {
            let in_x = x_range.is_none_or(|(a, b)| x >= a && x <= b);
            if in_x && ok_value(x, fig.x_log) && ok_value(y, fig.y_log) {
                include(&mut mm, y);
            }
        }
    }
    for l in &fig.hlines {
        if ok_value(l.value, fig.y_log) {
            include(&mut mm, l.value);
        }
    }
    mm
}

fn check_range(r: (f64, f64), log: bool, axis: &str) -> Result<(f64, f64), PlotError> {
    let (a, b) = r;
    if !(a.is_finite() && b.is_finite() && a < b) {
        return Err(PlotError::InvalidFigure(format!(
            "{axis} range ({a}, {b}) must be finite with min < max"
        )));
    }
    if log && a <= 0.0 {
        return Err(PlotError::InvalidFigure(format!(
            "{axis} range ({a}, {b}) must be positive on a log axis"
        )));
    }
    Ok(r)
}

/// Widen one of the ranges so that both axes have the same units per pixel.
fn equalize(x: (f64, f64), y: (f64, f64), w: f64, h: f64) -> ((f64, f64), (f64, f64)) {
    let sx = (x.1 - x.0) / w.max(1.0);
    let sy = (y.1 - y.0) / h.max(1.0);
    if sx > sy {
        let c = 0.5 * (y.0 + y.1);
        let half = 0.5 * sx * h;
        (x, (c - half, c + half))
    } else {
        let c = 0.5 * (x.0 + x.1);
        let half = 0.5 * sy * w;
        ((c - half, c + half), y)
    }
}

fn max_label_width(axis: &Axis, size: f64) -> f64 {
    axis.labels
        .iter()
        .map(|s| text_size(s, size).0)
        .fold(0.0, f64::max)
}

fn plan_layout(layout: &Layout) -> Result<Plan, PlotError> {
    let (w, h) = layout.size;
    if w < 100 || h < 100 || w > 20_000 || h > 20_000 {
        return Err(PlotError::InvalidFigure(format!(
            "figure size {w}×{h} px is outside 100..=20000 px"
        )));
    }
    let (wf, hf) = (f64::from(w), f64::from(h));
    let s = ((wf * hf) / (1000.0 * 700.0)).sqrt().clamp(0.6, 2.5);
    let fonts = Fonts {
        title: 26.0 * s,
        tick: 17.0 * s,
        desc: 19.0 * s,
        legend: 17.0 * s,
        reference: 16.0 * s,
    };

    let (title, title_h) = if layout.title.is_empty() {
        (None, 6.0 * s)
    } else {
        let (_, th) = text_size(&layout.title, fonts.title);
        let pad = 10.0 * s;
        (
            Some((
                fit(&layout.title, fonts.title, wf - 20.0 * s),
                ((wf / 2.0).round() as i32, pad.round() as i32),
            )),
            th + 2.0 * pad,
        )
    };

    // Validate fixed ranges and compute data ranges.
    let n = layout.panels.len();
    let mut ranges = Vec::with_capacity(n);
    for fig in &layout.panels {
        let xr = match fig.x_range {
            Some(r) => check_range(r, fig.x_log, "x")?,
            None => auto_range(x_minmax(fig), fig.x_log),
        };
        let yr = match fig.y_range {
            Some(r) => check_range(r, fig.y_log, "y")?,
            None => auto_range(y_minmax(fig, fig.x_range), fig.y_log),
        };
        ranges.push((xr, yr));
    }

    // Vertical layout.
    let (_, tick_h) = text_size("0123456789", fonts.tick);
    let (_, desc_h) = text_size("Ag", fonts.desc);
    let top = 10.0 * s;
    let right = 34.0 * s;
    let tick_len = 6.0 * s;
    let bottom_full = |fig: &Figure| {
        let mut b = tick_len + 4.0 * s + tick_h + 10.0 * s;
        if !fig.x_label.is_empty() {
            b += desc_h + 8.0 * s;
        }
        b
    };
    let bottom_shared = 14.0 * s;
    let bottoms: Vec<f64> = layout
        .panels
        .iter()
        .enumerate()
        .map(|(i, f)| {
            if layout.shared_x && i + 1 < n {
                bottom_shared
            } else {
                bottom_full(f)
            }
        })
        .collect();
    let avail = hf - title_h - n as f64 * top - bottoms.iter().sum::<f64>();
    let ph = (avail / n as f64).floor().max(20.0);
    let y_target = ((ph / 60.0).round() as usize).clamp(3, 10);

    // Horizontal layout: a common left margin so that stacked panels line up.
    let left_for = |axes: &[Axis], figs: &[Figure]| {
        let mut left: f64 = 0.0;
        for (a, f) in axes.iter().zip(figs) {
            let mut l = max_label_width(a, fonts.tick) + tick_len + 8.0 * s + 10.0 * s;
            if !f.y_label.is_empty() {
                l += desc_h + 10.0 * s;
            }
            left = left.max(l);
        }
        left.ceil()
    };
    let mk_y_axes = |ranges: &[(Range, Range)]| -> Vec<Axis> {
        ranges
            .iter()
            .zip(&layout.panels)
            .map(|((_, yr), f)| Axis::new(yr.0, yr.1, f.y_log, y_target, &[]))
            .collect()
    };
    let mut left = left_for(&mk_y_axes(&ranges), &layout.panels);
    let mut final_ranges = ranges.clone();
    for _ in 0..2 {
        let pw = (wf - left - right).floor().max(20.0);
        final_ranges = ranges
            .iter()
            .zip(&layout.panels)
            .map(|(&(xr, yr), f)| {
                if f.equal_aspect && !f.x_log && !f.y_log {
                    equalize(xr, yr, pw, ph)
                } else {
                    (xr, yr)
                }
            })
            .collect();
        let new_left = left_for(&mk_y_axes(&final_ranges), &layout.panels);
        if new_left <= left {
            break;
        }
        left = new_left;
    }
    let pw = (wf - left - right).floor().max(20.0);
    let x_target = ((pw / 120.0).round() as usize).clamp(3, 10);

    let mut panels = Vec::with_capacity(n);
    let mut y_cursor = title_h;
    for (i, fig) in layout.panels.iter().enumerate() {
        let (xr, yr) = final_ranges[i];
        let x_target = if fig.x_ticks.is_empty() {
            x_target
        } else {
            let widest = fig
                .x_ticks
                .iter()
                .map(|(_, l)| text_size(l, fonts.tick).0)
                .fold(0.0, f64::max);
            ((pw / (widest + 16.0 * s)).floor() as usize).max(1)
        };
        let xa = Axis::new(xr.0, xr.1, fig.x_log, x_target, &fig.x_ticks);
        let ya = Axis::new(yr.0, yr.1, fig.y_log, y_target, &[]);
        let rect = Rect {
            x0: left,
            y0: (y_cursor + top).round(),
            w: pw,
            h: ph,
        };
        y_cursor += top + ph + bottoms[i];
        let show_x_ticks = !(layout.shared_x && i + 1 < n);
        panels.push(plan_panel(
            fig,
            rect,
            xa,
            ya,
            show_x_ticks,
            fonts,
            s,
            tick_h,
        ));
    }
    Ok(Plan {
        title,
        fonts,
        panels,
    })
}

#[allow(clippy::too_many_arguments)]
fn plan_panel(
    fig: &Figure,
    rect: Rect,
    xa: Axis,
    ya: Axis,
    show_x_ticks: bool,
    fonts: Fonts,
    s: f64,
    tick_h: f64,
) -> PanelPlan {
    let tick_len = 6.0 * s;
    let x_label = (!fig.x_label.is_empty()).then(|| {
        let y = rect.y1() + tick_len + 4.0 * s + tick_h + 8.0 * s;
        (
            fit(&fig.x_label, fonts.desc, rect.w),
            (rect.x0 + rect.w / 2.0, y),
        )
    });
    let y_label = (!fig.y_label.is_empty()).then(|| {
        let (_, dh) = text_size("Ag", fonts.desc);
        (
            fit(&fig.y_label, fonts.desc, rect.h),
            (8.0 * s + dh / 2.0, rect.y0 + rect.h / 2.0),
        )
    });

    // Spans: one tint per distinct label, in order of first appearance.
    let mut span_labels: Vec<&str> = Vec::new();
    let mut spans = Vec::new();
    for sp in &fig.spans {
        let idx = match span_labels.iter().position(|l| *l == sp.label) {
            Some(i) => i,
            None => {
                span_labels.push(&sp.label);
                span_labels.len() - 1
            }
        };
        if !(xa.accepts(sp.x0) && xa.accepts(sp.x1)) {
            continue;
        }
        let (a, b) = (sp.x0.min(sp.x1), sp.x0.max(sp.x1));
        let (a, b) = (a.max(xa.lo), b.min(xa.hi));
        if a > b {
            continue;
        }
        let pa = rect.px(&xa, &ya, a, ya.lo).0;
        let pb = rect.px(&xa, &ya, b, ya.lo).0;
        spans.push((pa, pb.max(pa + 1.0), SPAN_COLORS[idx % SPAN_COLORS.len()]));
    }

    // Series, clipped and thinned in pixel space.
    let mut series = Vec::new();
    let mut any_data = false;
    for (i, srs) in fig.series.iter().enumerate() {
        let color = palette_color(srs.color.unwrap_or(i));
        let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
        let mut cur: Vec<(f64, f64)> = Vec::new();
        for &(x, y) in &srs.points {
            if xa.accepts(x) && ya.accepts(y) {
                cur.push(rect.px(&xa, &ya, x, y));
            } else if !cur.is_empty() {
                runs.push(std::mem::take(&mut cur));
            }
        }
        if !cur.is_empty() {
            runs.push(cur);
        }
        any_data |= !runs.is_empty();
        let mut planned = PlannedSeries {
            style: srs.style,
            color,
            runs: Vec::new(),
            markers: Vec::new(),
        };
        let wants_markers = matches!(srs.style, Style::Markers | Style::LineMarkers);
        let wants_line = !matches!(srs.style, Style::Markers);
        for run in &runs {
            if wants_markers || run.len() == 1 {
                planned
                    .markers
                    .extend(run.iter().copied().filter(|p| rect.contains(*p)));
            }
            if wants_line && run.len() >= 2 {
                for piece in clip_polyline(run, &rect) {
                    planned.runs.push(thin(&piece));
                }
            }
        }
        series.push(planned);
    }

    // Reference lines and their labels (each label placed where it hides the least data).
    let (_, ref_h) = text_size("Ag", fonts.reference);
    let pad = 3.0 * s;
    let gap = 6.0 * s;
    let mut hlines = Vec::new();
    let mut vlines = Vec::new();
    let mut ref_labels: Vec<RefLabel> = Vec::new();
    for (k, l) in fig.hlines.iter().enumerate() {
        if !(ya.accepts(l.value) && l.value >= ya.lo && l.value <= ya.hi) {
            continue;
        }
        let py = rect.px(&xa, &ya, xa.lo, l.value).1;
        hlines.push(py);
        if l.label.is_empty() {
            continue;
        }
        let text = fit(&l.label, fonts.reference, 0.8 * rect.w);
        let (tw, _) = text_size(&text, fonts.reference);
        let right = (rect.x1() - 2.0 * gap, HPos::Right);
        let left = (rect.x0 + 2.0 * gap, HPos::Left);
        let centre = (rect.x0 + rect.w / 2.0, HPos::Center);
        let above = (py - pad - 2.0, VPos::Bottom);
        let below = (py + pad + 2.0, VPos::Top);
        let xs = if k % 2 == 0 {
            [right, left, centre]
        } else {
            [left, right, centre]
        };
        let cands = xs
            .iter()
            .flat_map(|&(x, h)| [above, below].map(|(y, v)| ((x, y), (h, v))))
            .map(|(p, a)| label_box(&text, p, a, tw, ref_h, pad))
            .collect();
        let best = best_label(cands, &rect, &series, &ref_labels);
        ref_labels.push(best);
    }
    for (k, l) in fig.vlines.iter().enumerate() {
        if !(xa.accepts(l.value) && l.value >= xa.lo && l.value <= xa.hi) {
            continue;
        }
        let px = rect.px(&xa, &ya, l.value, ya.lo).0;
        vlines.push(px);
        if l.label.is_empty() {
            continue;
        }
        let text = fit(&l.label, fonts.reference, 0.8 * rect.w);
        let (tw, _) = text_size(&text, fonts.reference);
        let row = k as f64 * (ref_h + 2.0 * pad + 2.0);
        let top = (rect.y0 + gap + row, VPos::Top);
        let bottom = (rect.y1() - gap - row, VPos::Bottom);
        let sides = [(px + gap, HPos::Left), (px - gap, HPos::Right)];
        let cands = [top, bottom]
            .iter()
            .flat_map(|&(y, v)| sides.map(|(x, h)| ((x, y), (h, v))))
            .map(|(p, a)| label_box(&text, p, a, tw, ref_h, pad))
            .collect();
        let best = best_label(cands, &rect, &series, &ref_labels);
        ref_labels.push(best);
    }

    // Legend entries: labelled series, then span labels.
    let mut entries: Vec<(String, LegendSample)> = Vec::new();
    for (srs, p) in fig.series.iter().zip(&series) {
        if !srs.label.is_empty() {
            entries.push((
                fit(&srs.label, fonts.legend, 0.6 * rect.w),
                LegendSample::Series(p.style, p.color),
            ));
        }
    }
    for (idx, l) in span_labels.iter().enumerate() {
        if !l.is_empty() {
            entries.push((
                fit(l, fonts.legend, 0.6 * rect.w),
                LegendSample::Span(SPAN_COLORS[idx % SPAN_COLORS.len()]),
            ));
        }
    }
    let legend = (!entries.is_empty()).then(|| {
        place_legend(
            entries,
            &rect,
            fonts,
            s,
            &series,
            &hlines,
            &vlines,
            &ref_labels,
        )
    });

    PanelPlan {
        rect,
        xa,
        ya,
        show_x_ticks,
        x_label,
        y_label,
        spans,
        hlines,
        vlines,
        ref_labels,
        series,
        legend,
        no_data: !any_data,
    }
}

fn label_box(
    text: &str,
    pos: (f64, f64),
    anchor: (HPos, VPos),
    tw: f64,
    th: f64,
    pad: f64,
) -> RefLabel {
    let x0 = match anchor.0 {
        HPos::Left => pos.0,
        HPos::Right => pos.0 - tw,
        HPos::Center => pos.0 - tw / 2.0,
    };
    let y0 = match anchor.1 {
        VPos::Top => pos.1,
        VPos::Bottom => pos.1 - th,
        VPos::Center => pos.1 - th / 2.0,
    };
    RefLabel {
        text: text.to_string(),
        pos,
        anchor,
        bbox: (x0 - pad, y0 - pad, x0 + tw + pad, y0 + th + pad),
    }
}

/// Length of data lines inside `bx` plus a weight per marker inside.
fn data_inside(series: &[PlannedSeries], bx: (f64, f64, f64, f64)) -> f64 {
    let mut score = 0.0;
    for srs in series {
        for run in &srs.runs {
            for seg in run.windows(2) {
                score += clipped_length(seg[0], seg[1], bx);
            }
        }
        score += 12.0
            * srs
                .markers
                .iter()
                .filter(|p| {
                    p.0 >= bx.0 - 5.0 && p.0 <= bx.2 + 5.0 && p.1 >= bx.1 - 5.0 && p.1 <= bx.3 + 5.0
                })
                .count() as f64;
    }
    score
}

fn boxes_overlap(a: (f64, f64, f64, f64), b: (f64, f64, f64, f64)) -> bool {
    a.0 < b.2 && a.2 > b.0 && a.1 < b.3 && a.3 > b.1
}

/// The candidate label hiding the least data, not leaving the plot and not
/// overlapping labels already placed; ties keep the earlier candidate.
fn best_label(
    cands: Vec<RefLabel>,
    rect: &Rect,
    series: &[PlannedSeries],
    placed: &[RefLabel],
) -> RefLabel {
    let mut best: Option<(f64, RefLabel)> = None;
    for c in cands {
        let b = c.bbox;
        let mut score = data_inside(series, b);
        if b.0 < rect.x0 || b.2 > rect.x1() || b.1 < rect.y0 || b.3 > rect.y1() {
            score += 1e6;
        }
        score += 1e4 * placed.iter().filter(|p| boxes_overlap(p.bbox, b)).count() as f64;
        if best.as_ref().is_none_or(|(s, _)| score < *s - 1e-9) {
            best = Some((score, c));
        }
    }
    best.map(|(_, c)| c).expect("at least one label candidate")
}

/// Choose the legend corner that covers the least data (length of lines inside the
/// box plus a weight per marker); ties keep the earlier candidate.
#[allow(clippy::too_many_arguments)]
fn place_legend(
    entries: Vec<(String, LegendSample)>,
    rect: &Rect,
    fonts: Fonts,
    s: f64,
    series: &[PlannedSeries],
    hlines: &[f64],
    vlines: &[f64],
    labels: &[RefLabel],
) -> Legend {
    let (_, th) = text_size("Ag", fonts.legend);
    let row_h = th + 8.0 * s;
    let pad = 8.0 * s;
    let sample_w = 34.0 * s;
    let text_w = entries
        .iter()
        .map(|(l, _)| text_size(l, fonts.legend).0)
        .fold(0.0, f64::max);
    let w = (pad + sample_w + 8.0 * s + text_w + pad).ceil();
    let h = (2.0 * pad + row_h * entries.len() as f64 - 4.0 * s).ceil();
    let m = 10.0 * s;
    let (l, r) = (rect.x0 + m, rect.x1() - m - w);
    let (t, b) = (rect.y0 + m, rect.y1() - m - h);
    let (cx, cy) = ((l + r) / 2.0, (t + b) / 2.0);
    let (qx1, qx3) = (l + (r - l) / 4.0, l + 3.0 * (r - l) / 4.0);
    let (qy1, qy3) = (t + (b - t) / 4.0, t + 3.0 * (b - t) / 4.0);
    // Corners first, then edge midpoints, then the interior; each later group must
    // hide clearly less data to win.
    let mut candidates: Vec<((f64, f64), f64)> = [(r, t), (l, t), (r, b), (l, b)]
        .iter()
        .map(|&p| (p, 0.0))
        .collect();
    for p in [
        (cx, t),
        (cx, b),
        (r, cy),
        (l, cy),
        (qx1, t),
        (qx3, t),
        (qx1, b),
        (qx3, b),
    ] {
        candidates.push((p, 40.0 * s));
    }
    for &y in &[qy1, cy, qy3] {
        for &x in &[qx3, cx, qx1] {
            candidates.push(((x, y), 80.0 * s));
        }
    }
    let mut best = candidates[0].0;
    let mut best_score = f64::INFINITY;
    for &((x0, y0), penalty) in &candidates {
        let bx = (x0, y0, x0 + w, y0 + h);
        let mut score = penalty + data_inside(series, bx);
        for &y in hlines {
            score += 0.5 * clipped_length((rect.x0, y), (rect.x1(), y), bx);
        }
        for &x in vlines {
            score += 0.5 * clipped_length((x, rect.y0), (x, rect.y1()), bx);
        }
        score += 200.0
            * labels
                .iter()
                .filter(|lb| boxes_overlap(lb.bbox, bx))
                .count() as f64;
        if score < best_score - 1e-9 {
            best_score = score;
            best = (x0, y0);
        }
    }
    Legend {
        x0: best.0.round(),
        y0: best.1.round(),
        w,
        h,
        row_h,
        entries,
    }
}

/// Liang–Barsky: the part of segment p→q inside box (x0, y0, x1, y1), if any.
fn clip_segment(
    p: (f64, f64),
    q: (f64, f64),
    bx: (f64, f64, f64, f64),
) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (q.0 - p.0, q.1 - p.1);
    let mut t0: f64 = 0.0;
    let mut t1: f64 = 1.0;
    for (pk, qk) in [
        (-dx, p.0 - bx.0),
        (dx, bx.2 - p.0),
        (-dy, p.1 - bx.1),
        (dy, bx.3 - p.1),
    ] {
        if pk == 0.0 {
            if qk < 0.0 {
                return None;
            }
        } else {
            let r = qk / pk;
            if pk < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    Some((
        (p.0 + t0 * dx, p.1 + t0 * dy),
        (p.0 + t1 * dx, p.1 + t1 * dy),
    ))
}

fn clipped_length(p: (f64, f64), q: (f64, f64), bx: (f64, f64, f64, f64)) -> f64 {
    clip_segment(p, q, bx).map_or(0.0, |(a, b)| (b.0 - a.0).hypot(b.1 - a.1))
}

/// Clip a polyline to the plotting rectangle; returns the visible pieces.
fn clip_polyline(run: &[(f64, f64)], rect: &Rect) -> Vec<Vec<(f64, f64)>> {
    let bx = (rect.x0, rect.y0, rect.x1(), rect.y1());
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    for seg in run.windows(2) {
        match clip_segment(seg[0], seg[1], bx) {
            Some((a, b)) => {
                let joined = cur
                    .last()
                    .is_some_and(|l| (l.0 - a.0).abs() < 1e-9 && (l.1 - a.1).abs() < 1e-9);
                if !joined {
                    if cur.len() >= 2 {
                        out.push(std::mem::take(&mut cur));
                    }
                    cur.clear();
                    cur.push(a);
                }
                cur.push(b);
            }
            None => {
                if cur.len() >= 2 {
                    out.push(std::mem::take(&mut cur));
                }
                cur.clear();
            }
        }
    }
    if cur.len() >= 2 {
        out.push(cur);
    }
    out
}

/// Drop points closer than 0.5 px to the previously kept one (keeps the last point).
fn thin(run: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(run.len().min(4096));
    for (i, &p) in run.iter().enumerate() {
        let last = i + 1 == run.len();
        match out.last() {
            Some(&q) if !last && (p.0 - q.0).hypot(p.1 - q.1) < 0.5 => {}
            _ => out.push(p),
        }
    }
    out
}

/// Split a polyline into dashes of `on` px separated by `off` px.
fn dashes(run: &[(f64, f64)], on: f64, off: f64) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    let mut drawing = true;
    let mut left = on;
    for seg in run.windows(2) {
        let (mut p, q) = (seg[0], seg[1]);
        let mut len = (q.0 - p.0).hypot(q.1 - p.1);
        while len > 0.0 {
            let step = left.min(len);
            let t = step / len;
            let np = (p.0 + t * (q.0 - p.0), p.1 + t * (q.1 - p.1));
            if drawing {
                if cur.is_empty() {
                    cur.push(p);
                }
                cur.push(np);
            }
            len -= step;
            left -= step;
            p = np;
            if left <= 1e-9 {
                if drawing && cur.len() >= 2 {
                    out.push(std::mem::take(&mut cur));
                }
                cur.clear();
                drawing = !drawing;
                left = if drawing { on } else { off };
            }
        }
    }
    if drawing && cur.len() >= 2 {
        out.push(cur);
    }
    out
}

// ---------------------------------------------------------------- drawing

fn rgb(c: (u8, u8, u8)) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

fn ipt(p: (f64, f64)) -> (i32, i32) {
    (p.0.round() as i32, p.1.round() as i32)
}

fn text_style(size: f64, color: RGBAColor, anchor: (HPos, VPos)) -> TextStyle<'static> {
    FontDesc::new(FontFamily::Name(font::FAMILY), size, FontStyle::Normal)
        .color(&color)
        .pos(Pos::new(anchor.0, anchor.1))
}

fn is_combining_mark(c: char) -> bool {
    ('\u{0300}'..='\u{036F}').contains(&c)
}

/// Ink bounding box `(x0, y0, x1, y1)` of `text` drawn by plotters' bitmap text
/// renderer, relative to a left/top anchor. Used to place combining marks.
fn ink_box(text: &str, size: f64) -> Option<(i32, i32, i32, i32)> {
    let (tw, th) = text_size(text, size);
    let pad = (size * 1.5).ceil() as u32;
    let (w, h) = (tw as u32 + 2 * pad, th as u32 + 2 * pad);
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        let style = text_style(size, RGBColor(0, 0, 0).to_rgba(), (HPos::Left, VPos::Top));
        root.draw(&Text::new(
            text.to_string(),
            (pad as i32, pad as i32),
            style,
        ))
        .ok()?;
        root.present().ok()?;
    }
    let mut bx: Option<(i32, i32, i32, i32)> = None;
    for y in 0..h {
        for x in 0..w {
            if buf[((y * w + x) * 3) as usize] < 160 {
                let (x, y) = (x as i32 - pad as i32, y as i32 - pad as i32);
                bx = Some(match bx {
                    None => (x, y, x, y),
                    Some(b) => (b.0.min(x), b.1.min(y), b.2.max(x), b.3.max(y)),
                });
            }
        }
    }
    bx
}

/// Draws primitives; `bitmap` switches on the fixes for plotters' bitmap backend
/// (even 2-px lines, combining marks centred over their base letter). The SVG
/// backend gets plain elements and leaves text shaping to the viewer.
struct Painter<'a, DB: DrawingBackend> {
    root: &'a DrawingArea<DB, Shift>,
    bitmap: bool,
}

impl<DB: DrawingBackend> Painter<'_, DB> {
    fn polyline(&self, pts: &[(f64, f64)], color: RGBAColor, width: u32) -> DrawResult<DB> {
        let ip: Vec<(i32, i32)> = pts.iter().copied().map(ipt).collect();
        if !self.bitmap || width <= 1 {
            return self
                .root
                .draw(&PathElement::new(ip, color.stroke_width(width)));
        }
        // Bitmap: a 1-px line plus copies shifted across the line's main direction
        // (plotters' polygon lines of width 2 come out uneven without anti-aliasing).
        let thin = color.stroke_width(1);
        self.root.draw(&PathElement::new(ip.clone(), thin))?;
        let lo = -((width as i32 - 1) / 2);
        let hi = width as i32 / 2;
        for off in lo..=hi {
            if off == 0 {
                continue;
            }
            let mut cur: Vec<(i32, i32)> = Vec::new();
            let mut cur_h: Option<bool> = None;
            for seg in ip.windows(2) {
                let (a, b) = (seg[0], seg[1]);
                let horizontal = (b.0 - a.0).abs() >= (b.1 - a.1).abs();
                let d = if horizontal { (0, off) } else { (off, 0) };
                if cur_h != Some(horizontal) {
                    if cur.len() >= 2 {
                        self.root
                            .draw(&PathElement::new(std::mem::take(&mut cur), thin))?;
                    }
                    cur.clear();
                    cur.push((a.0 + d.0, a.1 + d.1));
                    cur_h = Some(horizontal);
                }
                cur.push((b.0 + d.0, b.1 + d.1));
            }
            if cur.len() >= 2 {
                self.root.draw(&PathElement::new(cur, thin))?;
            }
        }
        Ok(())
    }

    fn dashed(&self, pts: &[(f64, f64)], color: RGBAColor, width: u32, s: f64) -> DrawResult<DB> {
        for d in dashes(pts, 10.0 * s, 6.0 * s) {
            self.polyline(&d, color, width)?;
        }
        Ok(())
    }

    fn rect(&self, a: (f64, f64), b: (f64, f64), style: ShapeStyle) -> DrawResult<DB> {
        self.root.draw(&Rectangle::new([ipt(a), ipt(b)], style))
    }

    fn text(
        &self,
        text: &str,
        pos: (f64, f64),
        size: f64,
        color: RGBAColor,
        anchor: (HPos, VPos),
    ) -> DrawResult<DB> {
        let pos = ipt(pos);
        if !(self.bitmap && text.chars().any(is_combining_mark)) {
            return self.root.draw(&Text::new(
                text.to_string(),
                pos,
                text_style(size, color, anchor),
            ));
        }
        // Bitmap: plotters ignores glyph bearings, so a combining mark would land after
        // its letter. Draw the text without marks, then each mark over its base letter.
        let stripped: String = text.chars().filter(|c| !is_combining_mark(*c)).collect();
        self.root.draw(&Text::new(
            stripped.clone(),
            pos,
            text_style(size, color, anchor),
        ))?;
        let (w, _) = text_size(&stripped, size);
        let w = w as i32;
        let left = pos.0
            - match anchor.0 {
                HPos::Left => 0,
                HPos::Center => w / 2,
                HPos::Right => w,
            };
        let mut prefix = String::new();
        let mut base: Option<char> = None;
        for c in text.chars() {
            if !is_combining_mark(c) {
                if let Some(b) = base {
                    prefix.push(b);
                }
                base = Some(c);
                continue;
            }
            let Some(b) = base else { continue };
            let (Some(bb), Some(mb)) =
                (ink_box(&b.to_string(), size), ink_box(&c.to_string(), size))
            else {
                continue;
            };
            let pen = if prefix.is_empty() {
                0
            } else {
                text_size(&prefix, size).0 as i32
            };
            let x = left + pen + (bb.0 + bb.2) / 2 - (mb.0 + mb.2) / 2;
            // Keep at least `gap` clear pixel rows between the mark and a tall letter.
            let gap = (size * 0.08).round().max(1.0) as i32;
            let raise = (mb.3 - bb.1 + 1 + gap).max(0);
            self.root.draw(&Text::new(
                c.to_string(),
                (x, pos.1 - raise),
                text_style(size, color, (HPos::Left, anchor.1)),
            ))?;
        }
        Ok(())
    }
}

/// Draw a planned figure on any plotters backend (SVG and bitmap share this).
fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    plan: &Plan,
    bitmap: bool,
) -> Result<(), String> {
    let painter = Painter { root, bitmap };
    draw_inner(&painter, plan).map_err(|e| e.to_string())
}

type DrawResult<DB> =
    Result<(), plotters::drawing::DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

fn draw_inner<DB: DrawingBackend>(pt: &Painter<'_, DB>, plan: &Plan) -> DrawResult<DB> {
    pt.root.fill(&RGBColor(255, 255, 255))?;
    if let Some((t, pos)) = &plan.title {
        pt.text(
            t,
            (f64::from(pos.0), f64::from(pos.1)),
            plan.fonts.title,
            RGBColor(0, 0, 0).to_rgba(),
            (HPos::Center, VPos::Top),
        )?;
    }
    for p in &plan.panels {
        draw_panel(pt, p, plan.fonts)?;
    }
    Ok(())
}

fn draw_panel<DB: DrawingBackend>(
    pt: &Painter<'_, DB>,
    p: &PanelPlan,
    fonts: Fonts,
) -> DrawResult<DB> {
    let r = p.rect;
    let (x0, y0, x1, y1) = (r.x0, r.y0, r.x1(), r.y1());
    let s = fonts.tick / 17.0;
    let black = RGBColor(0, 0, 0).to_rgba();
    let grey_text = RGBColor(40, 40, 40).to_rgba();

    // Spans under everything else.
    for &(a, b, c) in &p.spans {
        pt.rect((a, y0), (b, y1), rgb(c).mix(SPAN_ALPHA).filled())?;
    }

    // Grid: minor then major.
    let minor = RGBColor(0, 0, 0).mix(0.06);
    let major = RGBColor(0, 0, 0).mix(0.16);
    for (vals, color, is_x) in [
        (&p.xa.minor, minor, true),
        (&p.ya.minor, minor, false),
        (&p.xa.major, major, true),
        (&p.ya.major, major, false),
    ] {
        for &v in vals {
            let seg = if is_x {
                let px = r.px(&p.xa, &p.ya, v, p.ya.lo).0;
                [(px, y0), (px, y1)]
            } else {
                let py = r.px(&p.xa, &p.ya, p.xa.lo, v).1;
                [(x0, py), (x1, py)]
            };
            pt.polyline(&seg, color, 1)?;
        }
    }

    // Ticks and tick labels.
    let tick_len = 6.0 * s;
    for (v, label) in p.xa.major.iter().zip(&p.xa.labels) {
        let px = r.px(&p.xa, &p.ya, *v, p.ya.lo).0;
        pt.polyline(&[(px, y1), (px, y1 + tick_len)], black, 1)?;
        if p.show_x_ticks {
            pt.text(
                label,
                (px, y1 + tick_len + 4.0 * s),
                fonts.tick,
                grey_text,
                (HPos::Center, VPos::Top),
            )?;
        }
    }
    for (v, label) in p.ya.major.iter().zip(&p.ya.labels) {
        let py = r.px(&p.xa, &p.ya, p.xa.lo, *v).1;
        pt.polyline(&[(x0 - tick_len, py), (x0, py)], black, 1)?;
        pt.text(
            label,
            (x0 - tick_len - 5.0 * s, py),
            fonts.tick,
            grey_text,
            (HPos::Right, VPos::Center),
        )?;
    }
    if let Some((t, pos)) = &p.x_label {
        pt.text(t, *pos, fonts.desc, black, (HPos::Center, VPos::Top))?;
    }
    if let Some((t, pos)) = &p.y_label {
        pt.root.draw(&Text::new(
            t.clone(),
            ipt(*pos),
            text_style(fonts.desc, black, (HPos::Center, VPos::Center))
                .transform(FontTransform::Rotate270),
        ))?;
    }

    // Reference lines.
    let ref_color = rgb(REF_COLOR).to_rgba();
    let ref_w = 1;
    for &py in &p.hlines {
        pt.dashed(&[(x0, py), (x1, py)], ref_color, ref_w, 0.8 * s)?;
    }
    for &px in &p.vlines {
        pt.dashed(&[(px, y0), (px, y1)], ref_color, ref_w, 0.8 * s)?;
    }

    // Data.
    let lw = (2.0 * s).round().max(2.0) as u32;
    let marker_r = (5.0 * s).round().max(3.0) as i32;
    for srs in &p.series {
        let color = rgb(srs.color).to_rgba();
        for run in &srs.runs {
            if srs.style == Style::Dashed {
                pt.dashed(run, color, lw, s)?;
            } else {
                pt.polyline(run, color, lw)?;
            }
        }
        for &m in &srs.markers {
            pt.root
                .draw(&Circle::new(ipt(m), marker_r, rgb(srs.color).filled()))?;
        }
    }

    // Reference labels on a translucent white background.
    for lb in &p.ref_labels {
        let b = lb.bbox;
        pt.rect(
            (b.0, b.1),
            (b.2, b.3),
            RGBColor(255, 255, 255).mix(0.8).filled(),
        )?;
        pt.text(&lb.text, lb.pos, fonts.reference, ref_color, lb.anchor)?;
    }

    if p.no_data {
        pt.text(
            "no data",
            (x0 + r.w / 2.0, y0 + r.h / 2.0),
            fonts.desc * 1.2,
            RGBColor(120, 120, 120).to_rgba(),
            (HPos::Center, VPos::Center),
        )?;
    }

    if let Some(lg) = &p.legend {
        draw_legend(pt, lg, fonts, s, lw, marker_r)?;
    }

    // Frame last, over everything.
    pt.rect((x0, y0), (x1, y1), black.stroke_width(1))?;
    Ok(())
}

fn draw_legend<DB: DrawingBackend>(
    pt: &Painter<'_, DB>,
    lg: &Legend,
    fonts: Fonts,
    s: f64,
    lw: u32,
    marker_r: i32,
) -> DrawResult<DB> {
    let (x0, y0) = (lg.x0, lg.y0);
    let (x1, y1) = (x0 + lg.w, y0 + lg.h);
    pt.rect(
        (x0, y0),
        (x1, y1),
        RGBColor(255, 255, 255).mix(0.9).filled(),
    )?;
    pt.rect(
        (x0, y0),
        (x1, y1),
        RGBColor(0, 0, 0).mix(0.35).stroke_width(1),
    )?;
    let pad = 8.0 * s;
    let sample_w = 34.0 * s;
    for (i, (label, sample)) in lg.entries.iter().enumerate() {
        let cy = (y0 + pad + lg.row_h * i as f64 + (lg.row_h - 8.0 * s) / 2.0).round();
        let (sx0, sx1) = (x0 + pad, x0 + pad + sample_w);
        match sample {
            LegendSample::Series(style, c) => {
                let color = rgb(*c).to_rgba();
                match style {
                    Style::Line | Style::LineMarkers => {
                        pt.polyline(&[(sx0, cy), (sx1, cy)], color, lw)?;
                    }
                    Style::Dashed => pt.dashed(&[(sx0, cy), (sx1, cy)], color, lw, s)?,
                    Style::Markers => {}
                }
                if matches!(style, Style::Markers | Style::LineMarkers) {
                    pt.root.draw(&Circle::new(
                        ipt(((sx0 + sx1) / 2.0, cy)),
                        marker_r,
                        rgb(*c).filled(),
                    ))?;
                }
            }
            LegendSample::Span(c) => {
                let hh = 0.35 * lg.row_h;
                pt.rect(
                    (sx0, cy - hh),
                    (sx1, cy + hh),
                    rgb(*c).mix(SPAN_ALPHA * 2.0).filled(),
                )?;
            }
        }
        pt.text(
            label,
            (sx1 + 8.0 * s, cy),
            fonts.legend,
            RGBColor(0, 0, 0).to_rgba(),
            (HPos::Left, VPos::Center),
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping_keeps_inside_and_cuts_at_the_border() {
        let r = Rect {
            x0: 0.0,
            y0: 0.0,
            w: 11.0,
            h: 11.0,
        };
        let pieces = clip_polyline(&[(-5.0, 5.0), (5.0, 5.0), (20.0, 5.0)], &r);
        assert_eq!(pieces, vec![vec![(0.0, 5.0), (5.0, 5.0), (10.0, 5.0)]]);
        assert!(clip_polyline(&[(-5.0, -5.0), (-1.0, -1.0)], &r).is_empty());
    }

    #[test]
    fn dashes_alternate() {
        let d = dashes(&[(0.0, 0.0), (32.0, 0.0)], 10.0, 6.0);
        assert_eq!(d.len(), 2);
        assert_eq!(d[0], vec![(0.0, 0.0), (10.0, 0.0)]);
        assert_eq!(d[1], vec![(16.0, 0.0), (26.0, 0.0)]);
    }

    #[test]
    fn equal_aspect_widens_one_range() {
        let (x, y) = equalize((0.0, 1.0), (0.0, 1.0), 200.0, 100.0);
        assert_eq!(y, (0.0, 1.0));
        assert!((x.1 - x.0 - 2.0).abs() < 1e-12);
    }
}
