//! The naive MQE: every BMU recomputed from scratch after every example. O(N·u·n) per
//! example; kept as the reference for tests and benchmarks.

use crate::config::SomConfig;
use crate::error::SomError;
use crate::map::{Moved, Som};
use crate::tracker::Step;

/// A SOM with the MQE of eq. 2 recomputed naively.
#[derive(Debug, Clone)]
pub struct NaiveMqe {
    som: Som,
    data: Vec<f64>,
    bmus: Vec<u32>,
    moved: Vec<Moved>,
}

impl NaiveMqe {
    /// A fresh map for `dim`-dimensional data.
    pub fn new(config: SomConfig, dim: usize) -> Result<Self, SomError> {
        Ok(Self {
            som: Som::new(config, dim)?,
            data: Vec::new(),
            bmus: Vec::new(),
            moved: Vec::new(),
        })
    }
    /// Continues from a trained `som` that has already seen `data` (row-major).
    pub fn from_state(som: Som, data: Vec<f64>) -> Self {
        Self {
            som,
            data,
            bmus: Vec::new(),
            moved: Vec::new(),
        }
    }

    /// The map.
    pub fn som(&self) -> &Som {
        &self.som
    }
    /// BMUs of all examples after the last step.
    pub fn bmus(&self) -> &[u32] {
        &self.bmus
    }

    /// Trains on `x`, then recomputes the BMU of every example and the MQE.
    pub fn train_one(&mut self, x: &[f64]) -> Result<Step, SomError> {
        self.som.train(x, &mut self.moved)?;
        self.data.extend_from_slice(x);
        let mqe = self.recompute();
        Ok(Step {
            bmu: self.bmus[self.bmus.len() - 1] as usize,
            mqe,
        })
    }

    /// Recomputes every BMU under the current weights and returns the MQE.
    pub fn recompute(&mut self) -> f64 {
        self.bmus.clear();
        let mut total = 0.0;
        for x in self.data.chunks_exact(self.som.dim()) {
            let (b, d) = self.som.bmu(x);
            self.bmus.push(b as u32);
            total += d;
        }
        total / (self.som.nodes() * self.som.dim()) as f64
    }
}
