//! The declarative figure description: plain data, no drawing.

/// Default output size in pixels (width, height) of a rendered figure.
pub const DEFAULT_SIZE_PX: (u32, u32) = (1000, 700);

/// The fixed colour-blind-safe palette (Okabe & Ito, 2008), as RGB triples.
///
/// Ordered so that the first colours contrast best on white; yellow, which is
/// hard to see on white, comes last. Series pick colours by index, wrapping.
pub const PALETTE: [(u8, u8, u8); 8] = [
    (0x00, 0x72, 0xB2), // blue
    (0xD5, 0x5E, 0x00), // vermillion
    (0x00, 0x9E, 0x73), // bluish green
    (0xCC, 0x79, 0xA7), // reddish purple
    (0xE6, 0x9F, 0x00), // orange
    (0x56, 0xB4, 0xE9), // sky blue
    (0x00, 0x00, 0x00), // black
    (0xF0, 0xE4, 0x42), // yellow
];

/// The palette colour for index `i` (wrapping around [`PALETTE`]).
pub fn palette_color(i: usize) -> (u8, u8, u8) {
    PALETTE[i % PALETTE.len()]
}

/// How a [`Series`] is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Style {
    /// A solid line through the points (width 2 px).
    #[default]
    Line,
    /// A dashed line through the points.
    Dashed,
    /// A filled circle at each point, no line.
    Markers,
    /// A solid line with a filled circle at each point (useful for sweeps).
    LineMarkers,
}

/// One data series: a label for the legend, points, a style and a colour.
///
/// Non-finite coordinates (NaN, ±∞), and non-positive ones on a log axis, are
/// skipped; a line is broken where such a point was.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Legend text; an empty label keeps the series out of the legend.
    pub label: String,
    /// The data points `(x, y)`, drawn in order.
    pub points: Vec<(f64, f64)>,
    /// How the points are drawn.
    pub style: Style,
    /// Palette index ([`palette_color`]); `None` uses the series' position in the figure.
    pub color: Option<usize>,
}

impl Series {
    /// A series with the given style and the default colour.
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>, style: Style) -> Self {
        Self {
            label: label.into(),
            points,
            style,
            color: None,
        }
    }

    /// A solid line.
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self::new(label, points, Style::Line)
    }

    /// A dashed line.
    pub fn dashed(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self::new(label, points, Style::Dashed)
    }

    /// Markers only.
    pub fn markers(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self::new(label, points, Style::Markers)
    }

    /// The same series with palette colour `index`.
    pub fn with_color(mut self, index: usize) -> Self {
        self.color = Some(index);
        self
    }
}

/// A labelled horizontal or vertical reference line (e.g. "weight m g").
///
/// The axis range is widened to include it unless the range is fixed.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RefLine {
    /// Position on the y axis (for [`Figure::hlines`]) or x axis (for [`Figure::vlines`]).
    pub value: f64,
    /// Text written next to the line; may be empty.
    pub label: String,
}

impl RefLine {
    /// A reference line at `value` with `label`.
    pub fn new(value: f64, label: impl Into<String>) -> Self {
        Self {
            value,
            label: label.into(),
        }
    }
}

/// A shaded x-interval `[x0, x1]` with a legend label (e.g. "rising", "saturated").
///
/// Spans with the same label share one colour and one legend entry.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Span {
    /// Start of the interval.
    pub x0: f64,
    /// End of the interval.
    pub x1: f64,
    /// Legend text.
    pub label: String,
}

impl Span {
    /// A span from `x0` to `x1` labelled `label`.
    pub fn new(x0: f64, x1: f64, label: impl Into<String>) -> Self {
        Self {
            x0,
            x1,
            label: label.into(),
        }
    }
}

/// A single-panel figure. Build it with `Figure { title: .., ..Default::default() }`.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Title above the plot.
    pub title: String,
    /// x-axis label, with units, e.g. `"t (s)"`.
    pub x_label: String,
    /// y-axis label, with units.
    pub y_label: String,
    /// The data series, drawn in order (later ones on top).
    pub series: Vec<Series>,
    /// Horizontal reference lines at y values.
    pub hlines: Vec<RefLine>,
    /// Vertical reference lines at x values.
    pub vlines: Vec<RefLine>,
    /// Shaded x-intervals.
    pub spans: Vec<Span>,
    /// Logarithmic x axis (non-positive x values are skipped).
    pub x_log: bool,
    /// Logarithmic y axis (non-positive y values are skipped).
    pub y_log: bool,
    /// Same scale on both axes (metres per pixel), e.g. for flight paths; one
    /// range is widened to achieve it. Ignored when either axis is logarithmic.
    pub equal_aspect: bool,
    /// Fixed x range `(min, max)`; `None` fits the data with a margin.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range `(min, max)`; `None` fits the data with a margin.
    pub y_range: Option<(f64, f64)>,
    /// Custom x tick positions and labels (e.g. categories at 0, 1, 2, ...);
    /// empty means automatic ticks.
    pub x_ticks: Vec<(f64, String)>,
    /// Output size in pixels (width, height); the SVG has the same size.
    pub size_px: (u32, u32),
}

impl Default for Figure {
    fn default() -> Self {
        Self {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            series: Vec::new(),
            hlines: Vec::new(),
            vlines: Vec::new(),
            spans: Vec::new(),
            x_log: false,
            y_log: false,
            equal_aspect: false,
            x_range: None,
            y_range: None,
            x_ticks: Vec::new(),
            size_px: DEFAULT_SIZE_PX,
        }
    }
}

/// One panel of a [`MultiPanel`] figure: its own y axis, series and horizontal lines.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    /// y-axis label, with units.
    pub y_label: String,
    /// The data series of this panel.
    pub series: Vec<Series>,
    /// Horizontal reference lines of this panel.
    pub hlines: Vec<RefLine>,
    /// Logarithmic y axis.
    pub y_log: bool,
    /// Fixed y range; `None` fits the data.
    pub y_range: Option<(f64, f64)>,
}

/// Panels stacked vertically that share one x axis (e.g. θ and φ against time).
///
/// Vertical lines and spans are drawn in every panel; the x tick labels and the
/// x-axis label appear under the bottom panel only.
#[derive(Debug, Clone, PartialEq)]
pub struct MultiPanel {
    /// Title above the top panel.
    pub title: String,
    /// Shared x-axis label, with units.
    pub x_label: String,
    /// The panels, top to bottom.
    pub panels: Vec<Panel>,
    /// Vertical reference lines drawn in every panel.
    pub vlines: Vec<RefLine>,
    /// Shaded x-intervals drawn in every panel.
    pub spans: Vec<Span>,
    /// Logarithmic shared x axis.
    pub x_log: bool,
    /// Fixed shared x range; `None` fits the data of all panels.
    pub x_range: Option<(f64, f64)>,
    /// Output size in pixels (width, height).
    pub size_px: (u32, u32),
}

impl Default for MultiPanel {
    fn default() -> Self {
        Self {
            title: String::new(),
            x_label: String::new(),
            panels: Vec::new(),
            vlines: Vec::new(),
            spans: Vec::new(),
            x_log: false,
            x_range: None,
            size_px: DEFAULT_SIZE_PX,
        }
    }
}
