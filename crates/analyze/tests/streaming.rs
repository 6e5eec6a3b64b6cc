//! A streamed data set is scored exactly as the same data held in memory.

use coherence_analyze::input::Chunk;
use coherence_analyze::{analyze, analyze_stream, AnalyzeConfig, AnalyzeError, Table};
use rand::rngs::SmallRng;
use rand::{RngExt, SeedableRng};

use crate::data::{state, Rows};

/// Twelve episodes by three operators of different care, and one episode in states no one
/// else visits.
fn table() -> Table {
    let mut rng = SmallRng::seed_from_u64(11);
    let mut rows = Rows::new(true);
    for e in 0..12 {
        let noise = 0.02 + 0.1 * (e % 3) as f64;
        for _ in 0..150 {
            let (s, a) = state(&mut rng);
            let a = a.map(|v| v + noise * (rng.random::<f64>() - 0.5));
            rows.push(&s, &a, &format!("ep{e}"), &format!("op{}", e % 3));
        }
    }
    for _ in 0..60 {
        let s = [0.05; 8].map(|v| v + 0.01 * rng.random::<f64>());
        rows.push(&s, &[0.9, 0.1], "far", "op0");
    }
    rows.table
}

/// Hands `t` on in chunks of `size` rows, as a file reader would.
fn chunks(t: &Table, size: usize, sink: &mut dyn FnMut(Chunk<'_>) -> Result<(), AnalyzeError>) {
    let mut start = 0;
    while start < t.len() {
        let end = (start + size).min(t.len());
        let c = Chunk::of(t).rows(start, end);
        if let Err(e) = sink(c) {
            panic!("the sink refused a chunk: {e}");
        }
        start = end;
    }
}

#[test]
fn streaming_scores_like_memory_without_the_series() {
    let t = table();
    let config = AnalyzeConfig {
        mqe_every: 25,
        stability_seeds: 3,
        ..AnalyzeConfig::default()
    };
    let held = analyze(&t, &config, &mut |_| {}).unwrap();
    let mut passes = 0;
    let mut last_pass = 0;
    let (streamed, meta) = analyze_stream(
        &mut |sink| {
            passes += 1;
            chunks(&t, 97, sink);
            Ok(t.meta())
        },
        &config,
        &mut |p| last_pass = last_pass.max(p.pass),
    )
    .unwrap();
    assert_eq!((passes, last_pass), (4, 4));
    assert_eq!(meta.episode_names, t.episode_names);
    // The same rows in the same order train the same maps, bit for bit.
    assert_eq!(streamed.sensor_map, held.sensor_map);
    assert_eq!(streamed.action_map, held.action_map);
    let strip = |a: &coherence_analyze::Analysis| {
        let mut e = a.episodes.clone();
        e.iter_mut().for_each(|s| {
            s.prediction_sensor = None;
            s.prediction_action = None;
        });
        let mut o = a.operators.clone();
        o.iter_mut().for_each(|s| {
            s.prediction_sensor = None;
            s.prediction_action = None;
        });
        (e, o)
    };
    assert_eq!(strip(&streamed), strip(&held));
    assert_eq!(streamed.regions, held.regions);
    assert_eq!(streamed.overall_incoherence, held.overall_incoherence);
    assert_eq!(streamed.stability, held.stability);
    assert_eq!(streamed.dimensions, held.dimensions);
    assert!(
        held.episodes.iter().any(|s| !s.supported),
        "the far episode"
    );
    // Only the MQE's summation order differs.
    for (s, h) in [
        (streamed.mqe_sensor, held.mqe_sensor),
        (streamed.mqe_action, held.mqe_action),
    ] {
        assert!((s - h).abs() <= 1e-9 * h.abs(), "{s} vs {h}");
    }
    assert_eq!(streamed.mqe.len(), 1);
    assert_eq!(streamed.mqe[0].p, t.len());
    assert!(held.episodes.iter().all(|s| s.prediction_sensor.is_some()));
    assert!(streamed
        .episodes
        .iter()
        .all(|s| s.prediction_sensor.is_none()));
}

#[test]
fn a_data_set_that_changes_between_reads_stops_the_run() {
    let t = table();
    let short = Table {
        episode: t.episode[..500].to_vec(),
        sensors: t.sensors[..500 * 8].to_vec(),
        actions: t.actions[..500 * 2].to_vec(),
        operator: t.operator.as_ref().map(|o| o[..500].to_vec()),
        source_row: t.source_row[..500].to_vec(),
        ..t.clone()
    };
    let mut reads = 0;
    let done = analyze_stream(
        &mut |sink| {
            reads += 1;
            // A writer truncates the file after the first read.
            chunks(if reads == 1 { &t } else { &short }, 97, sink);
            Ok(t.meta())
        },
        &AnalyzeConfig::default(),
        &mut |_| {},
    );
    match done {
        Err(e) => assert!(e.to_string().contains("changed while it was read"), "{e}"),
        Ok(_) => panic!("a changed data set was scored"),
    }
}

#[test]
fn values_too_far_apart_to_scale_are_refused_in_both_modes_naming_the_column() {
    let mut t = table();
    // Finite, but their range overflows: scaled, they would be NaN.
    t.sensors[0] = 1e308;
    t.sensors[8] = -1e308;
    let config = AnalyzeConfig {
        stability_seeds: 0,
        ..AnalyzeConfig::default()
    };
    let held = analyze(&t, &config, &mut |_| {}).map(|_| ());
    let streamed = analyze_stream(
        &mut |sink| {
            chunks(&t, 97, sink);
            Ok(t.meta())
        },
        &config,
        &mut |_| {},
    )
    .map(|_| ());
    for result in [held, streamed] {
        let e = result.err().map(|e| e.to_string()).unwrap_or_default();
        assert!(
            e.contains("column 's1'") && e.contains("too far apart"),
            "{e}"
        );
    }
}
