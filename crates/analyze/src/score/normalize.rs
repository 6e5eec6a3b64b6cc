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

impl Normalize {
    /// Every scaling, in the order `--help` lists them.
    pub const ALL: [Self; 3] = [Self::Minmax, Self::Zscore, Self::None];

    /// The name on the command line and in `summary.json`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Minmax => "minmax",
            Self::Zscore => "zscore",
            Self::None => "none",
        }
    }

    /// The scaling called `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|n| n.name() == name)
    }
}

/// Per-column statistics gathered chunk by chunk (minimum, maximum, and mean and variance by
/// Welford's update), so that a streamed data set is scaled exactly as one held in memory.
#[derive(Debug, Clone)]
pub struct ColumnStats {
    dim: usize,
    rows: u64,
    lo: Vec<f64>,
    hi: Vec<f64>,
    mean: Vec<f64>,
    m2: Vec<f64>,
}

impl ColumnStats {
    /// No rows yet, `dim` columns.
    pub fn new(dim: usize) -> Self {
        Self {
            dim,
            rows: 0,
            lo: vec![f64::INFINITY; dim],
            hi: vec![f64::NEG_INFINITY; dim],
            mean: vec![0.0; dim],
            m2: vec![0.0; dim],
        }
    }

    /// Adds row-major `values`.
    pub fn add(&mut self, values: &[f64]) {
        for row in values.chunks_exact(self.dim.max(1)) {
            self.rows += 1;
            let n = self.rows as f64;
            for (c, &v) in row.iter().enumerate() {
                self.lo[c] = self.lo[c].min(v);
                self.hi[c] = self.hi[c].max(v);
                let delta = v - self.mean[c];
                self.mean[c] += delta / n;
                self.m2[c] += delta * (v - self.mean[c]);
            }
        }
    }

    /// Per-column scaling `(offset, scale)`: `x' = (x − offset) · scale`; the first column
    /// whose values cannot be scaled in floating point (a range or a variance beyond the
    /// largest `f64`, which would turn finite values into NaN) is the error, with its
    /// smallest and largest value.
    pub fn scaling(&self, how: Normalize) -> Result<Vec<(f64, f64)>, (usize, f64, f64)> {
        (0..self.dim)
            .map(|c| {
                let s = match how {
                    Normalize::None => (0.0, 1.0),
                    Normalize::Minmax => {
                        let (lo, hi) = (self.lo[c], self.hi[c]);
                        if hi > lo {
                            (lo, 1.0 / (hi - lo))
                        } else {
                            (lo - 0.5, 1.0)
                        }
                    }
                    Normalize::Zscore => {
                        let mean = self.mean[c];
                        let sd = (self.m2[c] / self.rows.max(1) as f64).sqrt();
                        if sd > 0.0 {
                            (mean - 0.5 * 4.0 * sd, 1.0 / (4.0 * sd))
                        } else {
                            (mean - 0.5, 1.0)
                        }
                    }
                };
                let ends = [self.lo[c], self.hi[c]].map(|v| (v - s.0) * s.1);
                let usable = s.1 > 0.0 && ends.iter().all(|v| v.is_finite());
                if usable || self.rows == 0 {
                    Ok(s)
                } else {
                    Err((c, self.lo[c], self.hi[c]))
                }
            })
            .collect()
    }
}

/// `values` scaled by `s`.
pub fn apply(values: &[f64], dim: usize, s: &[(f64, f64)]) -> Vec<f64> {
    values
        .iter()
        .enumerate()
        .map(|(i, v)| (v - s[i % dim].0) * s[i % dim].1)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_scaling_is_named_as_serde_writes_it() {
        for n in Normalize::ALL {
            assert_eq!(
                serde_json::to_value(n).ok(),
                Some(serde_json::json!(n.name()))
            );
            assert_eq!(Normalize::from_name(n.name()), Some(n));
        }
        assert_eq!(Normalize::from_name("MinMax"), None);
    }
}
