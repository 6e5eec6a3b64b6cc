//! Line and bar charts: series, bands, boundary markers, axis labels.

use crate::bounds::Bounds;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum SeriesStyle {
    /// Connected line.
    #[default]
    Line,
    /// Line with a dot at each point.
    LineWithPoints,
    /// Dots only.
    Points,
    /// Dashed reference line (e.g. the paper's values).
    Dashed,
}

/// One series of a chart.
#[derive(Debug, Clone, Default)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Points.
    pub points: Vec<(f64, f64)>,
    /// Optional shaded band `(x, low, high)`, e.g. an interquartile range.
    pub band: Vec<(f64, f64, f64)>,
    /// Drawing style.
    pub style: SeriesStyle,
    /// Index into [`crate::PALETTE`]; `None` picks by position.
    pub color: Option<usize>,
}

impl Series {
    /// A plain line series.
    pub fn line(label: &str, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.to_string(),
            points,
            ..Self::default()
        }
    }
    /// The same series with a shaded band.
    pub fn with_band(mut self, band: Vec<(f64, f64, f64)>) -> Self {
        self.band = band;
        self
    }
    /// The same series in another style.
    pub fn styled(mut self, style: SeriesStyle) -> Self {
        self.style = style;
        self
    }
    /// The same series in a fixed colour.
    pub fn colored(mut self, color: usize) -> Self {
        self.color = Some(color);
        self
    }
}

/// A bar of a bar chart, drawn at integer slot `slot` within group `group`.
#[derive(Debug, Clone, Default)]
pub struct Bar {
    /// Group label shown on the x axis (e.g. "Case 1").
    pub group: String,
    /// Height.
    pub value: f64,
    /// Optional error range `(low, high)`.
    pub range: Option<(f64, f64)>,
}

/// A chart with labelled axes.
#[derive(Debug, Clone, Default)]
pub struct Chart {
    /// Panel title.
    pub title: String,
    /// x axis label, with units.
    pub x_label: String,
    /// y axis label, with units.
    pub y_label: String,
    /// Line series.
    pub series: Vec<Series>,
    /// Bars (drawn instead of a numeric x axis when not empty).
    pub bars: Vec<Bar>,
    /// x positions of vertical markers (e.g. lap boundaries).
    pub boundaries: Vec<f64>,
    /// Label for the boundary markers in the legend.
    pub boundary_label: String,
    /// Fixed y range; `None` fits the data.
    pub y_range: Option<(f64, f64)>,
}

impl Chart {
    /// `(xmin, xmax, ymin, ymax)` of the data, with margins, never empty.
    pub(crate) fn bounds(&self) -> (f64, f64, f64, f64) {
        let mut grown = Bounds::EMPTY;
        for s in &self.series {
            for &(x, y) in &s.points {
                grown.grow(x, y);
            }
            for &(x, lo, hi) in &s.band {
                grown.grow(x, lo);
                grown.grow(x, hi);
            }
        }
        let mut b = grown.0;
        for bar in &self.bars {
            let hi = bar.range.map_or(bar.value, |r| r.1.max(bar.value));
            b = (b.0, b.1, b.2.min(0.0).min(bar.value), b.3.max(hi));
        }
        if !self.bars.is_empty() {
            b.0 = -0.5;
            b.1 = self.bars.len() as f64 - 0.5;
        }
        let mut b = Bounds(b).or_unit();
        if let Some((lo, hi)) = self.y_range {
            b.2 = lo;
            b.3 = hi;
        }
        if b.1 - b.0 < 1e-12 {
            b.1 = b.0 + 1.0;
        }
        if b.3 - b.2 < 1e-12 {
            b.3 = b.2 + 1.0;
        }
        let my = 0.05 * (b.3 - b.2);
        let y_lo = if self.y_range.is_some() {
            b.2
        } else {
            b.2 - my
        };
        (b.0, b.1, y_lo, b.3 + my)
    }
}
