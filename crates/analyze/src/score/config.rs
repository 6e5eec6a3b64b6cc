//! How to analyse: both maps' settings, the MQE checkpoints and the stability seeds, and the
//! check that names the first setting out of range.

use coherence_som::{Som, SomParams};

use super::Normalize;
use crate::error::AnalyzeError;

/// How to analyse.
#[derive(Debug, Clone, PartialEq)]
pub struct AnalyzeConfig {
    /// Scaling.
    pub normalize: Normalize,
    /// The sensor map (its dimension follows the data).
    pub sensor_map: SomParams,
    /// The action map.
    pub action_map: SomParams,
    /// Exact MQE every this many rows (1 = after every row, as the paper).
    pub mqe_every: usize,
    /// Sensor-map seeds for the ranking's stability (the reported map's and the next ones);
    /// below 2, none is measured.
    pub stability_seeds: usize,
}

impl Default for AnalyzeConfig {
    fn default() -> Self {
        Self {
            normalize: Normalize::Minmax,
            sensor_map: SomParams::with_grid(10, 10).with_seed(1),
            // As fine as the sensor map: data sets' action spaces are not known to be small, and
            // fewer examples per node keeps the exact MQE cheap.
            action_map: SomParams::with_grid(10, 10).with_seed(2),
            mqe_every: 1,
            stability_seeds: 5,
        }
    }
}

/// Most sensor-map seeds [`AnalyzeConfig::stability_seeds`] may ask for: each one streams the
/// whole data set through another map.
pub const MAX_STABILITY_SEEDS: usize = 100;

impl AnalyzeConfig {
    /// Checks every setting (both maps' parameters, the checkpoint spacing, the seeds),
    /// naming the first one out of range. [`crate::analyze`] and [`crate::analyze_stream`] call it; callers that turn flags into
    /// a configuration call it before reading any data.
    pub fn validate(&self) -> Result<(), AnalyzeError> {
        for (field, map) in [
            ("sensor_map", &self.sensor_map),
            ("action_map", &self.action_map),
        ] {
            map.clone().validate().map_err(|e| AnalyzeError::Config {
                field,
                message: e.to_string(),
            })?;
        }
        if self.mqe_every == 0 {
            return Err(AnalyzeError::Config {
                field: "mqe_every",
                message: "expected at least 1 row between exact MQEs".into(),
            });
        }
        if self.stability_seeds > MAX_STABILITY_SEEDS {
            return Err(AnalyzeError::Config {
                field: "stability_seeds",
                message: format!(
                    "{} seeds: expected at most {MAX_STABILITY_SEEDS} (each one analyses the data again)",
                    self.stability_seeds
                ),
            });
        }
        Ok(())
    }

    /// The sensor-map seeds of the stability measure after the reported map's.
    pub(super) fn other_seeds(&self) -> Vec<u64> {
        let base = self.sensor_map.seed;
        (1..self.stability_seeds.max(1) as u64)
            .map(|k| base.wrapping_add(k))
            .collect()
    }

    /// Fresh sensor maps of the other seeds.
    pub(super) fn other_maps(&self, ds: usize) -> Result<Vec<Som>, AnalyzeError> {
        self.other_seeds()
            .into_iter()
            .map(|seed| {
                let params = self.sensor_map.clone().with_seed(seed);
                Ok(Som::new(params.validate()?, ds)?)
            })
            .collect()
    }
}
