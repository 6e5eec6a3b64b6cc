//! Every figure of the project, drawn from plain data: this crate knows shapes, lines and
//! labels, not where they came from.
//!
//! A [`Figure`] is a grid of [`Panel`]s; each panel is a [`Scene`] (arena walls, paths,
//! robots and their sensor rays, in mm) or a [`Chart`] (labelled line series, optional
//! shaded bands and vertical boundary markers such as lap starts). [`save`] writes PNG or SVG
//! by the file's extension, through a temporary file renamed into place, so an interrupted run
//! never leaves half a figure. Text uses the DejaVu Sans font embedded in the binary, so no
//! system font library is needed.
//!
//! ```
//! use coherence_plot::{Chart, Figure, Panel, Series, save};
//! let chart = Chart {
//!     title: "MQE".into(),
//!     x_label: "example".into(),
//!     y_label: "MQE".into(),
//!     series: vec![Series::line("sensor map", (0..10).map(|i| (i as f64, (i as f64).sqrt())).collect())],
//!     ..Chart::default()
//! };
//! let dir = std::env::temp_dir().join("coherence-plot-doc");
//! std::fs::create_dir_all(&dir).unwrap();
//! save(&Figure::single(Panel::Chart(chart)), &dir.join("mqe.png")).unwrap();
//! assert!(dir.join("mqe.png").exists());
//! ```
#![deny(missing_docs)]

mod bounds;
mod chart;
mod draw;
mod figure;
mod scene;

pub use chart::{Bar, Chart, Series, SeriesStyle};
pub use figure::{save, Figure, Panel, PlotError};
pub use scene::{Path, Ray, RobotGlyph, Scene};

/// Colours used for series and paths, in order: readable on white and for common colour
/// blindness (Okabe–Ito).
pub const PALETTE: [(u8, u8, u8); 8] = [
    (0, 114, 178),
    (213, 94, 0),
    (0, 158, 115),
    (204, 121, 167),
    (230, 159, 0),
    (86, 180, 233),
    (0, 0, 0),
    (240, 228, 66),
];
