//! The analyzer's figures, drawn by `coherence-plot`: the MQE of both maps over the stream
//! and the incoherence of each episode.

use coherence_plot::{Bar, Chart, Figure, Panel, Series};

use crate::score::{Analysis, MqeRow};

/// The figures: `mqe` (both maps' MQE over the stream, with episode boundaries; not drawn
/// without a series, as when streamed) and `episodes` (incoherence per episode).
pub fn figures(a: &Analysis) -> Vec<(&'static str, Figure)> {
    let boundaries: Vec<f64> = a
        .mqe
        .windows(2)
        .filter(|w| w[0].episode != w[1].episode)
        .map(|w| w[0].p as f64)
        .collect();
    let mqe = |title: &str, pick: fn(&MqeRow) -> f64, color| {
        Panel::Chart(Chart {
            title: title.into(),
            x_label: "rows learned".into(),
            y_label: "MQE (eq. 2, normalized units)".into(),
            series: vec![Series::line(
                "MQE",
                a.mqe.iter().map(|r| (r.p as f64, pick(r))).collect(),
            )
            .colored(color)],
            boundaries: if boundaries.len() <= 200 {
                boundaries.clone()
            } else {
                Vec::new()
            },
            boundary_label: if boundaries.len() <= 200 {
                "episode boundary".into()
            } else {
                String::new()
            },
            ..Chart::default()
        })
    };
    let mut f1 = Figure::grid(
        "MQE over the stream",
        vec![
            mqe("sensor map", |r| r.mqe_sensor, 0),
            mqe("action map", |r| r.mqe_action, 1),
        ],
        1,
    );
    f1.panel_size = (900, 360);
    let scores = if a.episodes.len() <= 60 {
        Chart {
            title: "incoherence per episode (higher = less coherent)".into(),
            x_label: "episode".into(),
            y_label: "incoherence".into(),
            bars: a
                .episodes
                .iter()
                .map(|s| Bar {
                    group: s.name.clone(),
                    value: s.incoherence,
                    range: None,
                })
                .collect(),
            ..Chart::default()
        }
    } else {
        Chart {
            title: "incoherence per episode (higher = less coherent)".into(),
            x_label: "episode (order of appearance)".into(),
            y_label: "incoherence".into(),
            series: vec![Series::line(
                "episodes",
                a.episodes
                    .iter()
                    .enumerate()
                    .map(|(i, s)| (i as f64, s.incoherence))
                    .collect(),
            )
            .styled(coherence_plot::SeriesStyle::Points)],
            ..Chart::default()
        }
    };
    let mut f2 = Figure::single(Panel::Chart(scores));
    f2.panel_size = (900, 420);
    if a.mqe.len() < 2 {
        return vec![("episodes", f2)];
    }
    vec![("mqe", f1), ("episodes", f2)]
}
