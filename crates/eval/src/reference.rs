//! The reference wall-following controller of eq. 4 and the weights it sets.
//!
//! The paper weights its performance metric by a controller "devised using evolutionary
//! techniques": α1 = 1/d_ref and α2 = 1/t_ref from that controller's mean wall distance and
//! lap time, so that it scores exactly 2. Here the controller is linear and reactive — each
//! wheel speed is a bias plus a weighted sum of the 8 readings scaled to [0, 1]; the search
//! that finds it is `coherence_study::evolve`.

use std::path::Path;

use coherence_learn::Action;
use serde::{Deserialize, Serialize};

use crate::error::EvalError;

/// Bias and 8 weights for each wheel; speeds in Khepera units, readings scaled by 1/1023.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LinearController {
    /// Left wheel: bias, then the weights of sensors 1–8.
    pub left: [f64; 9],
    /// Right wheel: bias, then the weights of sensors 1–8.
    pub right: [f64; 9],
}

impl LinearController {
    /// The command for `readings`.
    pub fn act(&self, readings: &[f64; 8]) -> Action {
        let wheel = |w: &[f64; 9]| {
            w[0] + readings
                .iter()
                .zip(&w[1..])
                .map(|(r, k)| k * r / coherence_sim::khepera::MAX_READING)
                .sum::<f64>()
        };
        Action {
            left: wheel(&self.left),
            right: wheel(&self.right),
        }
    }
}

/// The weights of eq. 4, `α1·d + α2·t`: α1 = 1/d_ref per mm, α2 = 1/t_ref per second.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Eq4Weights {
    /// α1 = 1/d_ref.
    pub alpha1: f64,
    /// α2 = 1/t_ref.
    pub alpha2: f64,
}

impl Eq4Weights {
    /// The weights under which a controller with distance `d_ref_mm` and lap time `t_ref_s`
    /// scores exactly 2.
    pub fn of(d_ref_mm: f64, t_ref_s: f64) -> Self {
        Self {
            alpha1: 1.0 / d_ref_mm,
            alpha2: 1.0 / t_ref_s,
        }
    }

    /// Eq. 4 of a lap with mean wall distance `distance_mm` and lap time `time_s`.
    pub fn score(&self, distance_mm: f64, time_s: f64) -> f64 {
        self.alpha1 * distance_mm + self.alpha2 * time_s
    }
}

/// The reference: the controller, how it was found, and the weights of eq. 4.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Reference {
    /// Behaviour (wall-following).
    pub behavior: String,
    /// Arena it was evolved and measured on.
    pub arena: String,
    /// Seed of the search.
    pub seed: u64,
    /// Generations run.
    pub generations: u32,
    /// Population size.
    pub population: u32,
    /// The controller.
    pub controller: LinearController,
    /// Its mean body-to-wall distance over the evaluation starts, mm.
    pub d_ref_mm: f64,
    /// Its mean lap time over the evaluation starts, s.
    pub t_ref_s: f64,
    /// Eq. 4's weights (in the file as `alpha1` and `alpha2`, beside `d_ref_mm` and
    /// `t_ref_s` they are derived from).
    #[serde(flatten)]
    pub weights: Eq4Weights,
    /// Laps finished of those started, at measurement.
    pub laps_finished: usize,
    /// Laps started at measurement.
    pub laps_started: usize,
}

/// The reference committed with the project (`crates/eval/reference/wall-following.json`).
pub const DEFAULT_REFERENCE: &str = include_str!("../reference/wall-following.json");

/// A controller evolved through case 2's sensors (sensors 4–6 replaced by U(0, 1024)), the
/// bound of what a linear reactive controller reaches from the view the case-2 and case-4
/// learners have (`crates/eval/reference/wall-following-case2.json`). Made by
/// `coherence evolve --case 2 --out wall-following-case2.json` (seed 1, 40 generations × 48,
/// the `paper` arena; 22 s on 2 cores): the same command gives the same bytes.
pub const CASE2_BOUND: &str = include_str!("../reference/wall-following-case2.json");

impl Reference {
    /// Parses and checks a reference file's text: the weights of eq. 4 must be what the
    /// measured distance and time make them, and every number finite.
    pub fn from_json(text: &str) -> Result<Self, EvalError> {
        let r: Self = serde_json::from_str(text).map_err(|e| EvalError::Reference {
            field: "file".into(),
            expected: format!("a reference controller as `coherence evolve` writes it ({e})"),
        })?;
        r.validate()?;
        Ok(r)
    }

    /// Reads and checks the reference file `path`, as `coherence evolve` writes it.
    pub fn from_file(path: &Path) -> Result<Self, EvalError> {
        let fail = |what: &str, e: &dyn std::fmt::Display| EvalError::File {
            path: path.display().to_string(),
            message: format!("{what}: {e}"),
        };
        let text =
            std::fs::read_to_string(path).map_err(|e| fail("cannot read reference file", &e))?;
        Self::from_json(&text).map_err(|e| fail("not a reference controller file", &e))
    }

    /// The built-in reference.
    pub fn builtin() -> Result<Self, EvalError> {
        Self::from_json(DEFAULT_REFERENCE)
    }

    /// The built-in case-2 bound ([`CASE2_BOUND`]).
    pub fn case2_bound() -> Result<Self, EvalError> {
        Self::from_json(CASE2_BOUND)
    }

    fn validate(&self) -> Result<(), EvalError> {
        let bad = |field: &str, expected: String| {
            Err(EvalError::Reference {
                field: field.into(),
                expected,
            })
        };
        for (field, v) in [("d_ref_mm", self.d_ref_mm), ("t_ref_s", self.t_ref_s)] {
            if !(v.is_finite() && v > 0.0) {
                return bad(field, format!("a finite number > 0, not {v}"));
            }
        }
        // α is derived, so a file whose α disagrees with its d or t was edited by hand; the
        // tolerance only absorbs the rounding of the JSON numbers.
        for (field, alpha, of) in [
            ("alpha1", self.weights.alpha1, self.d_ref_mm),
            ("alpha2", self.weights.alpha2, self.t_ref_s),
        ] {
            let want = 1.0 / of;
            if !alpha.is_finite() || (alpha - want).abs() > 1e-9 * want {
                return bad(field, format!("1/{of} = {want}, not {alpha}"));
            }
        }
        let weights = self.controller.left.iter().chain(&self.controller.right);
        if let Some(w) = weights.copied().find(|w| !w.is_finite()) {
            return bad("controller", format!("finite weights, not {w}"));
        }
        if self.laps_finished > self.laps_started {
            return bad(
                "laps_finished",
                format!("at most laps_started = {}", self.laps_started),
            );
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn edited(key: &str, value: serde_json::Value) -> String {
        let mut v: serde_json::Value = serde_json::from_str(DEFAULT_REFERENCE).unwrap_or_default();
        v[key] = value;
        v.to_string()
    }

    #[test]
    fn the_builtin_reference_holds_together() {
        assert!(Reference::builtin().is_ok());
        let bound = Reference::case2_bound().unwrap();
        // It was evolved on the reference's arena, and drives better than it can score 2.
        assert_eq!(bound.arena, "paper");
        let w = Reference::builtin().unwrap().weights;
        assert!(w.score(bound.d_ref_mm, bound.t_ref_s) < 2.0);
    }

    #[test]
    fn a_hand_edited_alpha_or_a_bad_distance_is_named() {
        let e = Reference::from_json(&edited("alpha1", 7.0.into())).map(|_| ());
        assert!(
            matches!(&e, Err(EvalError::Reference { field, .. }) if field == "alpha1"),
            "{e:?}"
        );
        let e = Reference::from_json(&edited("t_ref_s", (-3.0).into())).map(|_| ());
        assert!(
            matches!(&e, Err(EvalError::Reference { field, .. }) if field == "t_ref_s"),
            "{e:?}"
        );
        let e = Reference::from_json("{}").map(|_| ());
        assert!(
            matches!(&e, Err(EvalError::Reference { field, .. }) if field == "file"),
            "{e:?}"
        );
    }
}
