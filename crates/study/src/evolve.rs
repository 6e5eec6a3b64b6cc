//! The evolutionary search for the reference controller of eq. 4
//! ([`coherence_eval::Reference`]).
//!
//! The controller is linear and reactive (each wheel speed a bias plus a weighted sum of the
//! 8 readings scaled to [0, 1]), and a generational GA (tournament selection, uniform
//! crossover, Gaussian mutation, elitism) minimises, averaged over the starts,
//! `t/60 s + band + 0.5·collisions`: `band` is the mean over ticks of how far (per 20 mm) the
//! body strays outside 10–40 mm from the wall — within sensor range yet clear of it, since
//! eq. 4 alone would reward scraping along the wall — and an unfinished lap is scored by its
//! progress as in eq. 4 ([`EvalSettings::scored_time`]). Every candidate is scored on the
//! same fixed starts and sensor-noise seeds, in parallel.
//!
//! [`EvolveConfig::noise`] lets the candidates drive through a noise case's sensors: evolved
//! on case 2's corrupted readings, the search bounds the eq. 4 any linear reactive controller
//! reaches from the view the case-2 learner has (the project's reference is evolved without
//! noise).

use coherence_eval::{
    evaluate, Driven, Eq4Weights, EvalSettings, Evaluation, LinearController, Reference,
};
use coherence_learn::Noise;
use coherence_sim::{Arena, SimConfig};
use coherence_teach::Behavior;
use rand::rngs::SmallRng;
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;
use rayon::prelude::*;

use crate::error::StudyError;

/// Settings of the search: the arena and simulator the candidates drive in, the population
/// size and generations of the GA, its seed, and how laps are scored.
#[derive(Debug, Clone)]
#[allow(missing_docs)]
pub struct EvolveConfig {
    pub arena: Arena,
    pub sim: SimConfig,
    pub population: usize,
    pub generations: u32,
    pub seed: u64,
    pub eval: EvalSettings,
    /// The noise the candidates drive through ([`Noise::none`] for the reference of eq. 4).
    pub noise: Noise,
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
        Ok(self.eval.validate()?)
    }
}

/// The controller whose left wheel has the first 9 genes and the right wheel the rest.
fn controller_of(g: &[f64; 18]) -> LinearController {
    let mut left = [0.0; 9];
    let mut right = [0.0; 9];
    left.copy_from_slice(&g[..9]);
    right.copy_from_slice(&g[9..]);
    LinearController { left, right }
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
        Driven::Learned(&policy),
        Behavior::WallFollowing,
        &config.arena,
        &config.sim,
        &config.noise,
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
            .map(|g| cost(&score(&controller_of(g), config), &config.eval))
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
    let controller = controller_of(&best.1);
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
        weights: Eq4Weights::of(d, t),
        laps_finished: e.runs.iter().filter(|r| r.finished).count(),
        laps_started: e.runs.len(),
        controller,
    }
}
