//! A synthetic demonstration data set of any size, for `coherence bench analyze`: sensor-like
//! states, actions that follow them, and operators who differ in how noisily they act, so
//! that the analyzer has a known ranking to find.

use super::Frames;

/// Sensor-like frames with actions that follow them, in episodes of 500 frames; seven
/// operators take turns, each with its own amount of action noise.
pub fn frames(rows: usize) -> Frames {
    let sensors = coherence_som::bench::sensor_like_stream(8, rows, 3);
    let episodes = rows.div_ceil(500);
    let operators = 7;
    let action: Vec<f32> = sensors
        .chunks_exact(8)
        .enumerate()
        .flat_map(|(r, s)| {
            // Deterministic noise: a hash of the row, scaled by the operator's level.
            let op = (r / 500) % operators;
            let h = |k: u64| {
                let x = (r as u64 * 2 + k).wrapping_mul(0x9E37_79B9_7F4A_7C15);
                (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            };
            let noise = 0.05 * op as f64;
            [
                (0.5 + 0.4 * (s[0] - s[5]) + noise * h(0)) as f32,
                (0.5 + 0.4 * (s[2] - s[3]) + noise * h(1)) as f32,
            ]
        })
        .collect();
    let mut episode_len = vec![500; episodes];
    if let Some(last) = episode_len.last_mut() {
        *last = rows - 500 * (episodes - 1);
    }
    Frames {
        fps: 10,
        robot_type: Some("synthetic".into()),
        state_names: (1..=8).map(|i| format!("s{i}")).collect(),
        action_names: vec!["a1".into(), "a2".into()],
        state: sensors.iter().map(|&v| v as f32).collect(),
        action,
        under_control: None,
        episode_task: (0..episodes).map(|e| e % operators).collect(),
        episode_len,
        tasks: (0..operators).map(|o| format!("operator {o}")).collect(),
    }
}
