//! Data generated for the tests: a known policy seen through 8 sensors.

use coherence_analyze::Table;
use rand::rngs::SmallRng;
use rand::RngExt;
use rand_distr::StandardNormal;

/// A 2-D latent state seen through 8 sensors, and the action the policy takes there.
pub fn state(rng: &mut SmallRng) -> ([f64; 8], [f64; 2]) {
    let (u, v): (f64, f64) = (rng.random(), rng.random());
    let mut s = [0.0; 8];
    for (i, x) in s.iter_mut().enumerate() {
        *x = 0.5
            + 0.4 * (2.0 * u + 1.3 * i as f64).sin() * (0.6 + 0.4 * (2.5 * v + i as f64).cos())
            + 0.01 * rng.sample::<f64, _>(StandardNormal);
    }
    (
        s,
        [
            0.5 + 0.4 * (3.0 * u - 1.5).tanh(),
            0.5 + 0.3 * (4.0 * v - 2.0).sin(),
        ],
    )
}

/// Builds a table row by row.
pub struct Rows {
    pub table: Table,
}

impl Rows {
    pub fn new(with_operators: bool) -> Self {
        Rows {
            table: Table {
                sensor_names: (1..=8).map(|i| format!("s{i}")).collect(),
                action_names: vec!["a1".into(), "a2".into()],
                operator: with_operators.then(Vec::new),
                ..Table::default()
            },
        }
    }

    fn id(names: &mut Vec<String>, name: &str) -> u32 {
        match names.iter().position(|n| n == name) {
            Some(i) => i as u32,
            None => {
                names.push(name.to_string());
                (names.len() - 1) as u32
            }
        }
    }

    pub fn push(&mut self, s: &[f64], a: &[f64], episode: &str, operator: &str) {
        let t = &mut self.table;
        t.sensors.extend_from_slice(s);
        t.actions.extend_from_slice(a);
        let e = Self::id(&mut t.episode_names, episode);
        t.episode.push(e);
        if t.operator.is_some() {
            let o = Self::id(&mut t.operator_names, operator);
            if let Some(v) = t.operator.as_mut() {
                v.push(o);
            }
        }
        t.source_row.push(t.source_row.len() + 1);
    }
}
