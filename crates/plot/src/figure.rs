//! Figures: a grid of panels, saved as PNG or SVG atomically.

use std::path::Path as FsPath;
use std::sync::Once;

use plotters::prelude::*;

use crate::chart::Chart;
use crate::draw;
use crate::scene::Scene;

/// One panel of a figure.
#[derive(Debug, Clone)]
pub enum Panel {
    /// An arena top view.
    Scene(Scene),
    /// A chart.
    Chart(Chart),
}

/// A grid of panels under an optional overall title.
#[derive(Debug, Clone)]
pub struct Figure {
    /// Title across the top (empty: none).
    pub title: String,
    /// Panels, filled row by row.
    pub panels: Vec<Panel>,
    /// Panels per row.
    pub columns: usize,
    /// Size of one panel in pixels.
    pub panel_size: (u32, u32),
}

impl Figure {
    /// A figure of one panel.
    pub fn single(panel: Panel) -> Self {
        Self::grid("", vec![panel], 1)
    }
    /// A figure of `panels` in `columns` columns.
    pub fn grid(title: &str, panels: Vec<Panel>, columns: usize) -> Self {
        Self {
            title: title.to_string(),
            panels,
            columns: columns.max(1),
            panel_size: (640, 480),
        }
    }
    fn size(&self) -> (u32, u32) {
        let cols = self.columns.min(self.panels.len().max(1)) as u32;
        let rows = self.panels.len().div_ceil(self.columns).max(1) as u32;
        let title = if self.title.is_empty() { 0 } else { 40 };
        (cols * self.panel_size.0, rows * self.panel_size.1 + title)
    }
}

/// Why a figure could not be written.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The extension is neither `.png` nor `.svg`.
    #[error("{0}: figure files must end in .png or .svg")]
    Format(String),
    /// Drawing failed.
    #[error("{path}: drawing failed: {message}")]
    Draw {
        /// Output file.
        path: String,
        /// The backend's message.
        message: String,
    },
    /// Moving the finished file into place failed.
    #[error(transparent)]
    File(#[from] coherence_files::FileError),
    /// Writing the file failed.
    #[error("{path}: {source}")]
    Io {
        /// Output file.
        path: String,
        /// Why.
        source: std::io::Error,
    },
}

static FONT: Once = Once::new();

fn register_font() {
    FONT.call_once(|| {
        // The bytes are the dejavu crate's own TTF; registering them cannot fail in practice,
        // and if it did, text would fall back to plotters' error rather than a panic here.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
        let _ = plotters::style::register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold());
    });
}

fn draw_all<DB: DrawingBackend>(
    fig: &Figure,
    root: DrawingArea<DB, plotters::coord::Shift>,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let area = if fig.title.is_empty() {
        root
    } else {
        let (top, rest) = root.split_vertically(40);
        top.draw(&Text::new(
            fig.title.clone(),
            (12, 8),
            ("sans-serif", 24).into_font().style(FontStyle::Bold),
        ))
        .map_err(|e| e.to_string())?;
        rest
    };
    let rows = fig.panels.len().div_ceil(fig.columns).max(1);
    let cells = area.split_evenly((rows, fig.columns));
    for (panel, cell) in fig.panels.iter().zip(cells) {
        match panel {
            Panel::Scene(s) => draw::scene(&cell, s)?,
            Panel::Chart(c) => draw::chart(&cell, c)?,
        }
    }
    root_present(&area)
}

fn root_present<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
) -> Result<(), String> {
    area.present().map_err(|e| e.to_string())
}

/// Encodes an RGB buffer as PNG exactly as plotters' file backend did through the `image`
/// crate (0.24: `PngEncoder::new` with its default, *fast* compression and adaptive
/// filtering), so figures keep their bytes without building `image` and its decoders.
fn write_png(path: &FsPath, (width, height): (u32, u32), rgb: &[u8]) -> std::io::Result<()> {
    let mut bytes = Vec::new();
    let mut encoder = png::Encoder::new(&mut bytes, width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_compression(png::Compression::Fast);
    encoder.set_filter(png::FilterType::Sub);
    encoder.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
    let mut writer = encoder.write_header().map_err(std::io::Error::other)?;
    writer
        .write_image_data(rgb)
        .map_err(std::io::Error::other)?;
    writer.finish().map_err(std::io::Error::other)?;
    std::fs::write(path, bytes)
}

/// Writes `fig` to `path` (`.png` or `.svg`), via a temporary file in the same folder.
pub fn save(fig: &Figure, path: &FsPath) -> Result<(), PlotError> {
    register_font();
    let shown = path.display().to_string();
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let tmp = coherence_files::temp_path(path);
    let io = |source| PlotError::Io {
        path: shown.clone(),
        source,
    };
    let draw_err = |message| PlotError::Draw {
        path: shown.clone(),
        message,
    };
    let size = fig.size();
    match ext.as_str() {
        "png" => {
            // Black, as plotters' file backend starts; the figure fills it white first.
            let mut rgb = vec![0u8; size.0 as usize * size.1 as usize * 3];
            draw_all(
                fig,
                BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area(),
            )
            .map_err(draw_err)?;
            write_png(&tmp, size, &rgb).map_err(|e| {
                let _ = std::fs::remove_file(&tmp);
                io(e)
            })?;
        }
        "svg" => {
            let mut text = String::new();
            draw_all(
                fig,
                SVGBackend::with_string(&mut text, size).into_drawing_area(),
            )
            .map_err(draw_err)?;
            std::fs::write(&tmp, text).map_err(io)?;
        }
        _ => return Err(PlotError::Format(shown)),
    }
    Ok(coherence_files::commit(&tmp, path)?)
}
