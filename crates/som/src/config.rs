//! Map parameters: [`SomParams`] as written by people and files, checked once into a
//! [`SomConfig`] that the algorithms accept.

use serde::{Deserialize, Serialize};

use crate::error::SomError;
use crate::grid::Topology;
use crate::schedule::Schedule;

/// The neighbourhood function of the grid distance `g` to the winner, for radius `σ`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Kernel {
    /// `exp(−g²/2σ²)` for `g ≤ truncate·σ`, else 0: smooth, and bounded so that an update
    /// moves only the nodes within `truncate·σ` of the winner.
    Gaussian {
        /// Cut-off in multiples of σ (default 2).
        truncate: f64,
    },
    /// 1 for `g ≤ σ`, else 0.
    Bubble,
}

impl Kernel {
    /// The farthest grid distance at which [`Kernel::weight`] can be above 0.
    pub(crate) fn reach(&self, sigma: f64) -> f64 {
        match *self {
            Kernel::Gaussian { truncate } => truncate * sigma,
            Kernel::Bubble => sigma,
        }
    }

    /// Weight of a node at grid distance `g` for radius `sigma`; 0 means it does not move.
    pub fn weight(&self, g: f64, sigma: f64) -> f64 {
        match *self {
            Kernel::Gaussian { truncate } => {
                if g <= truncate * sigma {
                    (-(g * g) / (2.0 * sigma * sigma)).exp()
                } else {
                    0.0
                }
            }
            Kernel::Bubble => {
                if g <= sigma {
                    1.0
                } else {
                    0.0
                }
            }
        }
    }
}

/// Most nodes a map may have (256 × 256). Every example's BMU search and the exact tracker's
/// candidate scans visit each node, so at this size one example already costs 65 536 distance
/// evaluations (about a third of a millisecond at 8-D) and a 1M-row data set hours: a larger
/// grid is a typing slip, not a study, and is refused before it reaches the allocator.
pub const MAX_NODES: usize = 65_536;

/// Unchecked map parameters. `Default` is the project's sensor map: 10×10 rectangular,
/// learning rate 0.5 → 0.02 (half-life 50 examples), radius 3 → 0.4 (half-life 50), truncated
/// Gaussian at 2σ (below σ = 0.5 only the winner moves, which keeps the exact MQE cheap), nodes starting within ±0.05 of the centre of the unit cube.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SomParams {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Layout.
    pub topology: Topology,
    /// Learning rate α(t), in (0, 1].
    pub learning_rate: Schedule,
    /// Neighbourhood radius σ(t) in lattice units, > 0.
    pub radius: Schedule,
    /// Neighbourhood function.
    pub kernel: Kernel,
    /// Half-width of the box around 0.5 in which node weights start (≥ 0).
    pub init_spread: f64,
    /// Seed of the initial weights.
    pub seed: u64,
}

impl Default for SomParams {
    fn default() -> Self {
        Self {
            width: 10,
            height: 10,
            topology: Topology::Rectangular,
            learning_rate: Schedule::Harmonic {
                start: 0.5,
                end: 0.02,
                half_life: 50.0,
            },
            radius: Schedule::Harmonic {
                start: 3.0,
                end: 0.4,
                half_life: 50.0,
            },
            kernel: Kernel::Gaussian { truncate: 2.0 },
            init_spread: 0.05,
            seed: 0,
        }
    }
}

impl SomParams {
    /// The default parameters on a `width × height` grid.
    pub fn with_grid(width: usize, height: usize) -> Self {
        Self {
            width,
            height,
            ..Self::default()
        }
    }

    /// The same parameters with the initial weights drawn from `seed`.
    pub fn with_seed(self, seed: u64) -> Self {
        Self { seed, ..self }
    }

    /// Checks every rule and returns the configuration the map accepts.
    pub fn validate(self) -> Result<SomConfig, SomError> {
        if self.width == 0 || self.height == 0 {
            return Err(SomError::EmptyMap {
                width: self.width,
                height: self.height,
            });
        }
        // Each side may be fine while the product overflows: check the product itself.
        if self
            .width
            .checked_mul(self.height)
            .is_none_or(|n| n > MAX_NODES)
        {
            return Err(SomError::TooManyNodes {
                width: self.width,
                height: self.height,
                max: MAX_NODES,
            });
        }
        let check = |name, ok: bool, value: f64, expected| {
            if ok && value.is_finite() {
                Ok(())
            } else {
                Err(SomError::Parameter {
                    name,
                    value,
                    expected,
                })
            }
        };
        let (lo, hi) = self.learning_rate.range();
        check(
            "learning_rate",
            lo > 0.0,
            lo,
            "learning rates must lie in (0, 1]",
        )?;
        check(
            "learning_rate",
            hi <= 1.0,
            hi,
            "learning rates must lie in (0, 1]",
        )?;
        let (rlo, rhi) = self.radius.range();
        check(
            "radius",
            rlo > 0.0,
            rlo,
            "the neighbourhood radius must be > 0",
        )?;
        check(
            "radius",
            true,
            rhi,
            "the neighbourhood radius must be finite",
        )?;
        for s in [self.learning_rate, self.radius] {
            if let Some(h) = s.half_life() {
                check("half_life", h > 0.0, h, "a half-life must be > 0 examples")?;
            }
        }
        if let Kernel::Gaussian { truncate } = self.kernel {
            check(
                "truncate",
                truncate > 0.0,
                truncate,
                "the Gaussian cut-off must be > 0 radii",
            )?;
        }
        check(
            "init_spread",
            self.init_spread >= 0.0,
            self.init_spread,
            "the initial spread must be ≥ 0",
        )?;
        Ok(SomConfig(self))
    }
}

/// Map parameters that passed [`SomParams::validate`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SomConfig(SomParams);

impl SomConfig {
    /// The checked parameters.
    pub fn params(&self) -> &SomParams {
        &self.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid() {
        assert!(SomParams::default().validate().is_ok());
    }

    #[test]
    fn bad_parameters_are_named() {
        let e = SomParams {
            width: 0,
            ..SomParams::default()
        }
        .validate();
        assert_eq!(
            e,
            Err(SomError::EmptyMap {
                width: 0,
                height: 10
            })
        );
        let e = SomParams {
            learning_rate: Schedule::Constant { value: 1.5 },
            ..SomParams::default()
        }
        .validate();
        assert!(matches!(
            e,
            Err(SomError::Parameter {
                name: "learning_rate",
                ..
            })
        ));
        let e = SomParams {
            radius: Schedule::Constant { value: 0.0 },
            ..SomParams::default()
        }
        .validate();
        assert!(matches!(e, Err(SomError::Parameter { name: "radius", .. })));
    }

    #[test]
    fn map_size_overflow_is_refused_not_wrapped() {
        let huge = 1usize << (usize::BITS / 2);
        let e = SomParams::with_grid(huge, huge).validate();
        assert!(matches!(e, Err(SomError::TooManyNodes { .. })), "{e:?}");
        let e = SomParams::with_grid(257, 256).validate();
        assert!(matches!(e, Err(SomError::TooManyNodes { .. })), "{e:?}");
        assert!(SomParams::with_grid(256, 256).validate().is_ok());
    }
}
