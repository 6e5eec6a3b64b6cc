//! The reference wall-following controller of eq. 4, found by an evolutionary search.
//!
//! The paper weights its performance metric by a controller "devised using evolutionary
//! techniques": α1 = 1/d_ref and α2 = 1/t_ref from that controller's mean wall distance and
//! lap time, so that it scores exactly 2. Here the controller is linear and reactive — each
//! wheel speed is a bias plus a weighted sum of the 8 readings scaled to [0, 1] — and a
//! generational GA (tournament selection, uniform crossover, Gaussian mutation, elitism)
//! minimises, averaged over the starts, `t/60 s + band + 0.5·collisions`: `band` is the mean
//! over ticks of how far (per 20 mm) the body strays outside 10–40 mm from the wall — within
//! sensor range yet clear of it, since eq. 4 alone would reward scraping along the wall — and
//! an unfinished lap is scored by its progress as in eq. 4 ([`EvalSettings::scored_time`]). Every candidate is scored on the same fixed starts and
//! sensor-noise seeds, in parallel.

use coherence_learn::{Action, Noise};
use coherence_sim::{Arena, SimParams};
use coherence_teach::Behavior;
use rand::rngs::SmallRng;
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::StudyError;
use crate::performance::{evaluate, EvalSettings, Evaluation};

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
    fn from_genes(g: &[f64; 18]) -> Self {
        let mut left = [0.0; 9];
        let mut right = [0.0; 9];
        left.copy_from_slice(&g[..9]);
        right.copy_from_slice(&g[9..]);
        Self { left, right }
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
    /// α1 = 1/d_ref.
    pub alpha1: f64,
    /// α2 = 1/t_ref.
    pub alpha2: f64,
    /// Laps finished of those started, at measurement.
    pub laps_finished: usize,
    /// Laps started at measurement.
    pub laps_started: usize,
}

/// The reference committed with the project (`crates/study/reference/wall-following.json`).
pub const DEFAULT_REFERENCE: &str = include_str!("../reference/wall-following.json");

impl Reference {
    /// Parses and checks a reference file's text: the weights of eq. 4 must be what the
    /// measured distance and time make them, and every number finite.
    pub fn from_json(text: &str) -> Result<Self, StudyError> {
        let r: Self = serde_json::from_str(text).map_err(|e| StudyError::Reference {
            field: "file".into(),
            expected: format!("a reference controller as `coherence evolve` writes it ({e})"),
        })?;
        r.validate()?;
        Ok(r)
    }

    /// The built-in reference.
    pub fn builtin() -> Result<Self, StudyError> {
        Self::from_json(DEFAULT_REFERENCE)
    }

    fn validate(&self) -> Result<(), StudyError> {
        let bad = |field: &str, expected: String| {
            Err(StudyError::Reference {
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
            ("alpha1", self.alpha1, self.d_ref_mm),
            ("alpha2", self.alpha2, self.t_ref_s),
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

/// Settings of the search.
#[derive(Debug, Clone)]
pub struct EvolveConfig {
    /// Arena.
    pub arena: Arena,
    /// Simulator parameters.
    pub sim: SimParams,
    /// Population size.
    pub population: usize,
    /// Generations.
    pub generations: u32,
    /// Seed.
    pub seed: u64,
    /// How laps are scored.
    pub eval: EvalSettings,
}

/// Fewest candidates a generation may hold (the search keeps the best quarter).
pub const MIN_POPULATION: usize = 4;

/// Most candidates or generations a search may have.
pub const MAX_SEARCH: usize = 10_000;

impl EvolveConfig {
    /// Checks the settings, naming the first one out of range.
    pub fn validate(&self) -> Result<(), StudyError> {
        if !(MIN_POPULATION..=MAX_SEARCH).contains(&self.population) {
            return Err(StudyError::config(
                "population",
                self.population,
                &format!("{MIN_POPULATION} to {MAX_SEARCH} candidates"),
            ));
        }
        if !(1..=MAX_SEARCH).contains(&(self.generations as usize)) {
            return Err(StudyError::config(
                "generations",
                self.generations,
                &format!("1 to {MAX_SEARCH} generations"),
            ));
        }
        if !(self.sim.dt_s.is_finite() && self.sim.dt_s > 0.0) {
            return Err(StudyError::config(
                "sim.dt_s",
                self.sim.dt_s,
                "a positive number of seconds",
            ));
        }
        self.eval.validate()
    }
}

fn cost(e: &Evaluation, settings: &EvalSettings) -> f64 {
    e.runs
        .iter()
        .map(|r| {
            let t = settings.scored_time(r);
            let band = r
                .clearances
                .iter()
                .map(|&c| ((10.0 - c).max(0.0) + (c - 40.0).max(0.0)) / 20.0)
                .sum::<f64>()
                / r.clearances.len().max(1) as f64;
            t / 60.0 + band + 0.5 * f64::from(r.collisions)
        })
        .sum::<f64>()
        / e.runs.len().max(1) as f64
}

fn score(c: &LinearController, config: &EvolveConfig) -> Evaluation {
    let policy = |r: &[f64; 8]| c.act(r);
    evaluate(
        &policy,
        Behavior::WallFollowing,
        &config.arena,
        &config.sim,
        &Noise::none(),
        &config.eval,
    )
}

/// Runs the search; `generation_done(g, best_cost)` is called after each generation.
pub fn evolve(config: &EvolveConfig, generation_done: &(dyn Fn(u32, f64) + Sync)) -> Reference {
    let mut rng = SmallRng::seed_from_u64(config.seed);
    let p = config.population.max(MIN_POPULATION);
    let mut pop: Vec<[f64; 18]> = (0..p)
        .map(|_| {
            let mut g = [0.0; 18];
            for (i, v) in g.iter_mut().enumerate() {
                *v = if i % 9 == 0 {
                    rng.random_range(2.0..12.0)
                } else {
                    rng.random_range(-20.0..20.0)
                };
            }
            g
        })
        .collect();
    let mut best = (f64::INFINITY, pop[0]);
    for gen in 0..config.generations {
        let costs: Vec<f64> = pop
            .par_iter()
            .map(|g| {
                cost(
                    &score(&LinearController::from_genes(g), config),
                    &config.eval,
                )
            })
            .collect();
        let mut order: Vec<usize> = (0..p).collect();
        order.sort_by(|&a, &b| costs[a].total_cmp(&costs[b]).then(a.cmp(&b)));
        if costs[order[0]] < best.0 {
            best = (costs[order[0]], pop[order[0]]);
        }
        generation_done(gen + 1, best.0);
        let tournament = |rng: &mut SmallRng| {
            (0..3)
                .map(|_| rng.random_range(0..p))
                .min_by(|&a, &b| costs[a].total_cmp(&costs[b]).then(a.cmp(&b)))
                .unwrap_or(0)
        };
        let mut next: Vec<[f64; 18]> = order.iter().take(2).map(|&i| pop[i]).collect();
        while next.len() < p {
            let (a, b) = (tournament(&mut rng), tournament(&mut rng));
            let mut child = [0.0; 18];
            for (i, c) in child.iter_mut().enumerate() {
                *c = if rng.random::<f64>() < 0.5 {
                    pop[a][i]
                } else {
                    pop[b][i]
                };
                if rng.random::<f64>() < 0.3 {
                    let scale = if i % 9 == 0 { 1.5 } else { 6.0 };
                    *c += scale * rng.sample::<f64, _>(StandardNormal);
                }
            }
            next.push(child);
        }
        pop = next;
    }
    let controller = LinearController::from_genes(&best.1);
    measure(controller, config)
}

/// Measures `controller` as the reference of eq. 4.
pub fn measure(controller: LinearController, config: &EvolveConfig) -> Reference {
    let e = score(&controller, config);
    let d = e.mean_distance_mm();
    let t = e.mean_time_s(&config.eval);
    Reference {
        behavior: Behavior::WallFollowing.name().to_string(),
        arena: config.arena.name().to_string(),
        seed: config.seed,
        generations: config.generations,
        population: config.population as u32,
        d_ref_mm: d,
        t_ref_s: t,
        alpha1: 1.0 / d,
        alpha2: 1.0 / t,
        laps_finished: e.runs.iter().filter(|r| r.finished).count(),
        laps_started: e.runs.len(),
        controller,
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
    }

    #[test]
    fn a_hand_edited_alpha_or_a_bad_distance_is_named() {
        let e = Reference::from_json(&edited("alpha1", 7.0.into())).map(|_| ());
        assert!(
            matches!(&e, Err(StudyError::Reference { field, .. }) if field == "alpha1"),
            "{e:?}"
        );
        let e = Reference::from_json(&edited("t_ref_s", (-3.0).into())).map(|_| ());
        assert!(
            matches!(&e, Err(StudyError::Reference { field, .. }) if field == "t_ref_s"),
            "{e:?}"
        );
        let e = Reference::from_json("{}").map(|_| ());
        assert!(
            matches!(&e, Err(StudyError::Reference { field, .. }) if field == "file"),
            "{e:?}"
        );
    }
}
