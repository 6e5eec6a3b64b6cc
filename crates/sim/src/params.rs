//! Simulation parameters: one plain, serde-able struct whose fields state their units.

use serde::{Deserialize, Serialize};

use crate::khepera;

/// Every tunable of the simulator. `Default` gives the Khepera values of DESIGN.md.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SimParams {
    /// Control tick in seconds (default 0.1 s, 10 Hz).
    pub dt_s: f64,
    /// Physics sub-steps per control tick (default 4), so a sub-step moves at most 4 mm.
    pub substeps: u32,
    /// Distance between the wheels in mm (default 53).
    pub wheel_base_mm: f64,
    /// mm/s per Khepera speed unit (default 8).
    pub speed_unit_mm_s: f64,
    /// Wheel commands clamp to ±this many units (default 20).
    pub max_speed_units: f64,
    /// The IR sensors.
    pub sensor: SensorParams,
}

/// The IR sensor model (see [`crate::sensors`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SensorParams {
    /// Beyond this distance from the sensor a wall reads 0 (default 50 mm).
    pub range_mm: f64,
    /// Decay length of the exponential response (default 25 mm, as Enki's Khepera model).
    pub decay_mm: f64,
    /// Rays cast over each sensor's cone (default 3; at most [`MAX_RAYS`]).
    pub rays: u32,
    /// Half opening angle of the cone in degrees (default 15°).
    pub cone_half_angle_deg: f64,
    /// Relative uniform noise on each ray's distance, ± this fraction (default 0.03, Enki's).
    pub distance_noise: f64,
    /// Standard deviation of additive Gaussian noise on the reading, in reading units
    /// (default 4, the flicker of a Khepera's IR receivers in the dark).
    pub reading_noise_sd: f64,
}

/// Most rays a sensor cone may cast.
pub const MAX_RAYS: u32 = 9;

impl Default for SimParams {
    fn default() -> Self {
        Self {
            dt_s: khepera::TICK_S,
            substeps: 4,
            wheel_base_mm: khepera::WHEEL_BASE_MM,
            speed_unit_mm_s: khepera::SPEED_UNIT_MM_S,
            max_speed_units: khepera::MAX_SPEED_UNITS,
            sensor: SensorParams::default(),
        }
    }
}

impl Default for SensorParams {
    fn default() -> Self {
        Self {
            range_mm: 50.0,
            decay_mm: 25.0,
            rays: 3,
            cone_half_angle_deg: 15.0,
            distance_noise: 0.03,
            reading_noise_sd: 4.0,
        }
    }
}

impl SensorParams {
    /// The same sensors without any noise, for tests and for the reference geometry.
    pub fn noiseless(self) -> Self {
        Self {
            distance_noise: 0.0,
            reading_noise_sd: 0.0,
            ..self
        }
    }
}
