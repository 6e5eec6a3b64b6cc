//! The noise cases of Table I: what corrupts the learner's view or the teacher's commands.
//!
//! - Case 1: none.
//! - Case 2: sensor noise — sensors 4, 5 and 6 (the right side, critical for wall following)
//!   are replaced by i.i.d. U(0, 1024) in what the learner sees.
//! - Case 3: actuator noise — two N(1, 5) numbers (mean 1, *variance* 5) are added to the two
//!   joystick values in Khepera units; the noisy command is executed and recorded.
//! - Case 4: both.

use rand::{Rng, RngExt};
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

use crate::{Action, LearnError};

/// One of the four cases of Table I.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum NoiseCase {
    /// No noise.
    Case1,
    /// Sensor noise.
    Case2,
    /// Actuator noise.
    Case3,
    /// Both.
    Case4,
}

impl NoiseCase {
    /// All four, in order.
    pub const ALL: [NoiseCase; 4] = [
        NoiseCase::Case1,
        NoiseCase::Case2,
        NoiseCase::Case3,
        NoiseCase::Case4,
    ];

    /// The case with number 1–4.
    pub fn from_number(n: u8) -> Option<Self> {
        Self::ALL.get(usize::from(n).checked_sub(1)?).copied()
    }
    /// Its number, 1–4.
    pub fn number(self) -> u8 {
        self as u8 + 1
    }
    /// Whether the learner's sensors are corrupted.
    pub fn sensor_noise(self) -> bool {
        matches!(self, NoiseCase::Case2 | NoiseCase::Case4)
    }
    /// Whether the teacher's commands are corrupted.
    pub fn actuator_noise(self) -> bool {
        matches!(self, NoiseCase::Case3 | NoiseCase::Case4)
    }
}

/// The noise parameters; `Default` is the paper's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct NoiseParams {
    /// Sensors replaced by noise, numbered 1–8 (default 4, 5, 6).
    pub sensors: Vec<usize>,
    /// Upper end of the uniform replacement (default 1024; lower end 0).
    pub sensor_high: f64,
    /// Mean of the added actuator noise, Khepera units (default 1).
    pub action_mean: f64,
    /// Variance of the added actuator noise, units² (default 5).
    pub action_variance: f64,
}

impl Default for NoiseParams {
    fn default() -> Self {
        Self {
            sensors: vec![4, 5, 6],
            sensor_high: 1024.0,
            action_mean: 1.0,
            action_variance: 5.0,
        }
    }
}

impl NoiseParams {
    /// Checks that the parameters describe the noise they name: sensors numbered 1–8, a
    /// finite positive upper end, a finite mean and a finite variance ≥ 0.
    pub fn validate(&self) -> Result<(), LearnError> {
        let bad = |field, value: f64, expected| {
            Err(LearnError::Noise {
                field,
                value,
                expected,
            })
        };
        if let Some(&s) = self.sensors.iter().find(|s| !(1..=8).contains(*s)) {
            return bad("sensors", s as f64, "sensor numbers 1 to 8");
        }
        if !(self.sensor_high.is_finite() && self.sensor_high > 0.0) {
            return bad("sensor_high", self.sensor_high, "a finite number > 0");
        }
        if !self.action_mean.is_finite() {
            return bad("action_mean", self.action_mean, "a finite number");
        }
        if !(self.action_variance.is_finite() && self.action_variance >= 0.0) {
            return bad(
                "action_variance",
                self.action_variance,
                "a finite number ≥ 0",
            );
        }
        Ok(())
    }
}

/// Applies a case's noise with a seeded generator.
#[derive(Debug, Clone)]
pub struct Noise {
    case: NoiseCase,
    params: NoiseParams,
    normal: Normal<f64>,
}

impl Noise {
    /// The noise of `case` with `params`, which must pass [`NoiseParams::validate`].
    pub fn new(case: NoiseCase, params: NoiseParams) -> Result<Self, LearnError> {
        params.validate()?;
        let normal =
            Normal::new(params.action_mean, params.action_variance.sqrt()).map_err(|_| {
                LearnError::Noise {
                    field: "action_variance",
                    value: params.action_variance,
                    expected: "a finite number ≥ 0",
                }
            })?;
        Ok(Self {
            case,
            params,
            normal,
        })
    }

    /// No noise (case 1).
    pub fn none() -> Self {
        Self {
            case: NoiseCase::Case1,
            params: NoiseParams::default(),
            normal: Normal::new(0.0, 0.0).unwrap_or_else(|_| unreachable!("σ = 0 is valid")),
        }
    }
    /// The case.
    pub fn case(&self) -> NoiseCase {
        self.case
    }
    /// Replaces the configured sensors by uniform noise when the case says so.
    pub fn corrupt_sensors<R: Rng + ?Sized>(&self, readings: &mut [f64; 8], rng: &mut R) {
        if self.case.sensor_noise() {
            for &s in &self.params.sensors {
                if let Some(v) = readings.get_mut(s.wrapping_sub(1)) {
                    *v = rng.random::<f64>() * self.params.sensor_high;
                }
            }
        }
    }
    /// Adds actuator noise to a teacher's command when the case says so.
    pub fn corrupt_action<R: Rng + ?Sized>(&self, action: Action, rng: &mut R) -> Action {
        if self.case.actuator_noise() {
            Action {
                left: action.left + self.normal.sample(rng),
                right: action.right + self.normal.sample(rng),
            }
        } else {
            action
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{rngs::SmallRng, SeedableRng};

    #[test]
    fn parameters_that_describe_no_noise_are_refused_by_name() {
        for (params, field) in [
            (
                NoiseParams {
                    action_mean: f64::NAN,
                    ..NoiseParams::default()
                },
                "action_mean",
            ),
            (
                NoiseParams {
                    action_variance: -1.0,
                    ..NoiseParams::default()
                },
                "action_variance",
            ),
            (
                NoiseParams {
                    sensors: vec![9],
                    ..NoiseParams::default()
                },
                "sensors",
            ),
            (
                NoiseParams {
                    sensor_high: f64::INFINITY,
                    ..NoiseParams::default()
                },
                "sensor_high",
            ),
        ] {
            let e = Noise::new(NoiseCase::Case4, params).map(|_| ());
            assert!(
                matches!(e, Err(LearnError::Noise { field: f, .. }) if f == field),
                "{e:?}"
            );
        }
    }

    #[test]
    fn case_numbers_round_trip() {
        for c in NoiseCase::ALL {
            assert_eq!(NoiseCase::from_number(c.number()), Some(c));
        }
        assert_eq!(NoiseCase::from_number(0), None);
        assert_eq!(NoiseCase::from_number(5), None);
    }

    #[test]
    fn case_2_replaces_only_sensors_4_to_6() {
        let noise = Noise::new(NoiseCase::Case2, NoiseParams::default()).unwrap();
        let mut rng = SmallRng::seed_from_u64(1);
        let mut r = [7.0; 8];
        noise.corrupt_sensors(&mut r, &mut rng);
        assert_eq!(&r[..3], &[7.0; 3]);
        assert_eq!(&r[6..], &[7.0; 2]);
        assert!(r[3..6]
            .iter()
            .all(|v| *v != 7.0 && (0.0..=1024.0).contains(v)));
        let a = noise.corrupt_action(
            Action {
                left: 1.0,
                right: 2.0,
            },
            &mut rng,
        );
        assert_eq!(
            a,
            Action {
                left: 1.0,
                right: 2.0
            }
        );
    }

    #[test]
    fn case_3_noise_has_mean_1_and_variance_5() {
        let noise = Noise::new(NoiseCase::Case3, NoiseParams::default()).unwrap();
        let mut rng = SmallRng::seed_from_u64(2);
        let n = 200_000;
        let xs: Vec<f64> = (0..n)
            .map(|_| noise.corrupt_action(Action::default(), &mut rng).left)
            .collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!((mean - 1.0).abs() < 0.02, "{mean}");
        assert!((var - 5.0).abs() < 0.1, "{var}");
    }
}
