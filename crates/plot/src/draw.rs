//! Drawing panels with plotters onto any backend.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::chart::{Chart, SeriesStyle};
use crate::scene::Scene;
use crate::PALETTE;

fn color(i: usize) -> RGBColor {
    let (r, g, b) = PALETTE[i % PALETTE.len()];
    RGBColor(r, g, b)
}

fn font(size: u32) -> TextStyle<'static> {
    ("sans-serif", size).into_font().into()
}

type Area<'a, DB> = DrawingArea<DB, Shift>;

/// The series' legend in a translucent box, at `at` (None: plotters' default place).
fn draw_legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    at: Option<SeriesLabelPosition>,
) -> Result<(), String> {
    let mut style = chart.configure_series_labels();
    if let Some(at) = at {
        style.position(at);
    }
    style
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(font(13))
        .draw()
        .map_err(|e| e.to_string())
}

/// Draws an arena top view, keeping one mm the same length on both axes.
pub(crate) fn scene<DB: DrawingBackend>(area: &Area<'_, DB>, s: &Scene) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let (mut x0, mut x1, mut y0, mut y1) = s.bounds();
    let (w, h) = area.dim_in_pixel();
    let (pw, ph) = ((w as f64 - 70.0).max(10.0), (h as f64 - 90.0).max(10.0));
    let scale = ((x1 - x0) / pw).max((y1 - y0) / ph);
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    x0 = cx - scale * pw / 2.0;
    x1 = cx + scale * pw / 2.0;
    y0 = cy - scale * ph / 2.0;
    y1 = cy + scale * ph / 2.0;
    let caption = if s.note.is_empty() {
        s.title.clone()
    } else {
        format!("{} — {}", s.title, s.note)
    };
    let mut chart = ChartBuilder::on(area)
        .caption(caption, font(18))
        .margin(8)
        .x_label_area_size(30)
        .y_label_area_size(45)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x (mm)")
        .y_desc("y (mm)")
        .label_style(font(12))
        .x_label_formatter(&|v| tick_label(*v))
        .y_label_formatter(&|v| tick_label(*v))
        .draw()
        .map_err(err)?;
    for wall in &s.walls {
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![wall[0], wall[1]],
                BLACK.stroke_width(3),
            )))
            .map_err(err)?;
    }
    let mut legend = false;
    for p in &s.paths {
        let c = color(p.color);
        let series = chart
            .draw_series(std::iter::once(PathElement::new(
                p.points.clone(),
                c.stroke_width(2),
            )))
            .map_err(err)?;
        if !p.label.is_empty() {
            legend = true;
            series.label(p.label.clone()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
            });
        }
        chart
            .draw_series(
                p.marks
                    .iter()
                    .map(|&m| Cross::new(m, 4, color(1).stroke_width(2))),
            )
            .map_err(err)?;
    }
    for r in &s.robots {
        for &(a, b, v) in &r.rays {
            let shade = RGBColor(255, (200.0 * (1.0 - v.clamp(0.0, 1.0))) as u8, 0);
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![a, b],
                    shade.stroke_width(2),
                )))
                .map_err(err)?;
        }
        for (label, &(_, b, _)) in r.ray_labels.iter().zip(&r.rays) {
            chart
                .draw_series(std::iter::once(Text::new(label.clone(), b, font(12))))
                .map_err(err)?;
        }
        let body: Vec<(f64, f64)> = (0..=36)
            .map(|i| {
                let a = i as f64 / 36.0 * std::f64::consts::TAU;
                (r.x + r.radius * a.cos(), r.y + r.radius * a.sin())
            })
            .collect();
        chart
            .draw_series(std::iter::once(Polygon::new(
                body.clone(),
                RGBColor(180, 200, 230).filled(),
            )))
            .map_err(err)?;
        chart
            .draw_series(std::iter::once(PathElement::new(
                body,
                color(0).stroke_width(2),
            )))
            .map_err(err)?;
        let nose = (
            r.x + r.radius * r.heading.cos(),
            r.y + r.radius * r.heading.sin(),
        );
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(r.x, r.y), nose],
                color(0).stroke_width(2),
            )))
            .map_err(err)?;
    }
    if legend {
        draw_legend(&mut chart, None)?;
    }
    Ok(())
}

/// Draws a line or bar chart.
pub(crate) fn chart<DB: DrawingBackend>(area: &Area<'_, DB>, c: &Chart) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let (x0, x1, y0, y1) = c.bounds();
    let mut chart = ChartBuilder::on(area)
        .caption(c.title.clone(), font(18))
        .margin(10)
        // Room on the right for the last x label, which is centred on the axis end.
        .margin_right(30)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    let groups: Vec<String> = c.bars.iter().map(|b| b.group.clone()).collect();
    let bar_labels = move |x: &f64| {
        let i = x.round();
        if (x - i).abs() < 1e-6 && i >= 0.0 {
            groups.get(i as usize).cloned().unwrap_or_default()
        } else {
            String::new()
        }
    };
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(c.x_label.clone())
        .y_desc(c.y_label.clone())
        .label_style(font(12))
        .axis_desc_style(font(14))
        .light_line_style(RGBColor(235, 235, 235));
    mesh.y_label_formatter(&|v| tick_label(*v));
    // Laps, cases and other counts: whole-number ticks only, rather than "2.5 laps".
    let whole_x = c
        .series
        .iter()
        .flat_map(|s| &s.points)
        .all(|p| p.0.fract() == 0.0);
    if c.bars.is_empty() {
        mesh.x_label_formatter(&|v| tick_label(*v));
        if whole_x && x1 - x0 <= 20.0 {
            mesh.x_labels((x1 - x0).ceil() as usize + 1);
        }
    } else {
        mesh.x_labels(c.bars.len() * 2 + 1)
            .x_label_formatter(&bar_labels)
            .disable_x_mesh();
    }
    mesh.draw().map_err(err)?;
    for (i, b) in c.bars.iter().enumerate() {
        let x = i as f64;
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(x - 0.3, 0.0), (x + 0.3, b.value)],
                color(i).filled(),
            )))
            .map_err(err)?;
        if let Some((lo, hi)) = b.range {
            chart
                .draw_series(std::iter::once(ErrorBar::new_vertical(
                    x,
                    lo,
                    b.value,
                    hi,
                    BLACK.stroke_width(2),
                    12,
                )))
                .map_err(err)?;
        }
    }
    let grey = RGBColor(150, 150, 150);
    for (i, &bx) in c.boundaries.iter().enumerate() {
        let s = chart
            .draw_series(DashedLineSeries::new(
                vec![(bx, y0), (bx, y1)],
                4,
                4,
                grey.stroke_width(1),
            ))
            .map_err(err)?;
        if i == 0 && !c.boundary_label.is_empty() {
            s.label(c.boundary_label.clone()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], grey.stroke_width(1))
            });
        }
    }
    for (i, s) in c.series.iter().enumerate() {
        let col = color(s.color.unwrap_or(i));
        if !s.band.is_empty() {
            let mut poly: Vec<(f64, f64)> = s.band.iter().map(|&(x, _, hi)| (x, hi)).collect();
            poly.extend(s.band.iter().rev().map(|&(x, lo, _)| (x, lo)));
            chart
                .draw_series(std::iter::once(Polygon::new(poly, col.mix(0.2).filled())))
                .map_err(err)?;
        }
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .copied()
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .collect();
        let drawn = match s.style {
            SeriesStyle::Line | SeriesStyle::LineWithPoints => chart
                .draw_series(LineSeries::new(pts.clone(), col.stroke_width(2)))
                .map_err(err)?,
            SeriesStyle::Dashed => chart
                .draw_series(DashedLineSeries::new(
                    pts.clone(),
                    8,
                    5,
                    col.stroke_width(2),
                ))
                .map_err(err)?,
            SeriesStyle::Points => chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 3, col.filled())))
                .map_err(err)?,
        };
        if !s.label.is_empty() {
            drawn.label(s.label.clone()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2))
            });
        }
        if s.style == SeriesStyle::LineWithPoints {
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 3, col.filled())))
                .map_err(err)?;
        }
    }
    if c.series.iter().any(|s| !s.label.is_empty()) || !c.boundary_label.is_empty() {
        draw_legend(&mut chart, Some(SeriesLabelPosition::UpperLeft))?;
    }
    Ok(())
}

/// A short axis label: whole numbers without decimals, large ones as k or M (a million rows
/// reads "1M", not "1000000.0"), others with three decimals, or two significant digits when smaller.
fn tick_label(v: f64) -> String {
    let trim = |t: String| {
        if t.contains('.') {
            t.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            t
        }
    };
    let a = v.abs();
    if a >= 1e6 {
        format!("{}M", trim(format!("{:.2}", v / 1e6)))
    } else if a >= 1e4 {
        format!("{}k", trim(format!("{:.1}", v / 1e3)))
    } else if (v - v.round()).abs() < 1e-9 * a.max(1.0) {
        format!("{:.0}", v.round() + 0.0)
    } else {
        // Three decimals, or enough for two significant digits of a small value.
        let decimals = (2.0 - a.log10().floor()).clamp(3.0, 12.0) as usize;
        trim(format!("{v:.decimals$}"))
    }
}

#[cfg(test)]
mod tests {
    use super::tick_label;

    #[test]
    fn tick_labels_are_short() {
        assert_eq!(tick_label(1_000_000.0), "1M");
        assert_eq!(tick_label(1_250_000.0), "1.25M");
        assert_eq!(tick_label(200_000.0), "200k");
        assert_eq!(tick_label(12_500.0), "12.5k");
        assert_eq!(tick_label(800.0), "800");
        assert_eq!(tick_label(-0.0), "0");
        assert_eq!(tick_label(0.225), "0.225");
        assert_eq!(tick_label(0.5), "0.5");
        assert_eq!(tick_label(-2.5), "-2.5");
        assert_eq!(tick_label(0.0002), "0.0002");
        assert_eq!(tick_label(0.00125), "0.00125");
    }
}
