//! Per-dimension scaling before the maps see the data.

use serde::{Deserialize, Serialize};

/// Per-dimension scaling before the maps see the data.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Normalize {
    /// To [0, 1] by the column's minimum and maximum (a constant column maps to 0.5).
    #[default]
    Minmax,
    /// To mean 0.5 and standard deviation 0.25 (so most values fall in [0, 1]).
    Zscore,
    /// As is (values should already be about unit scale).
    None,
}

/// Per-column scaling `(offset, scale)`: `x' = (x − offset) · scale`.
pub fn scaling(values: &[f64], dim: usize, how: Normalize) -> Vec<(f64, f64)> {
    let rows = values.len() / dim.max(1);
    (0..dim)
        .map(|c| {
            let col = || (0..rows).map(|r| values[r * dim + c]);
            match how {
                Normalize::None => (0.0, 1.0),
                Normalize::Minmax => {
                    let (lo, hi) = col().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                        (a.min(v), b.max(v))
                    });
                    if hi > lo {
                        (lo, 1.0 / (hi - lo))
                    } else {
                        (lo - 0.5, 1.0)
                    }
                }
                Normalize::Zscore => {
                    let mean = col().sum::<f64>() / rows.max(1) as f64;
                    let sd = (col().map(|v| (v - mean).powi(2)).sum::<f64>() / rows.max(1) as f64)
                        .sqrt();
                    if sd > 0.0 {
                        (mean - 0.5 * 4.0 * sd, 1.0 / (4.0 * sd))
                    } else {
                        (mean - 0.5, 1.0)
                    }
                }
            }
        })
        .collect()
}

/// `values` scaled by `s`.
pub fn apply(values: &[f64], dim: usize, s: &[(f64, f64)]) -> Vec<f64> {
    values
        .iter()
        .enumerate()
        .map(|(i, v)| (v - s[i % dim].0) * s[i % dim].1)
        .collect()
}
