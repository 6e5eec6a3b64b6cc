//! `coherence bench score`: the analyzer's incoherence against three baselines on data sets of
//! known incoherence ([`generate`]), seed by seed.
//!
//! Per seed, every scorer scores every episode of the same data set (higher = less
//! coherent), and is judged by
//! - **Spearman** between the episodes' true noise level and the score, over the graded
//!   episodes (operators 0–4);
//! - **bad share**: the fraction of the bad operators' episodes (the one who ignores the state,
//!   the one with decoupled sensors) scored above the graded episodes' median.
//!
//! Our score *beats* a baseline on a seed when its Spearman is higher and its bad share no
//! lower. Each task (behaviour) is scored on its own ([`scores`]). The per-dimension
//! diagnosis is checked on the decoupled sensors: the share of (episode, sensor) pairs
//! flagged among the decoupled ones, and among all the others. Beside them, the sensor
//! ceiling ([`ceiling`]): how well a scorer that knew the noise-free behaviour ranks the
//! graded episodes.
//!
//! Seven operators × 6 episodes (3 per task) per data set, of known incoherence (the generator is
//! `crates/analyze/src/bench/generate.rs`: a range-sensor robot in a square arena, every reading 0
//! far from a wall, 5 graded AR(1) action-noise levels, one operator who ignores the state, one
//! whose robot's s4, s5 drift and s6 is stuck, lengths 150–400 in shuffled order, two tasks —
//! wall following and wandering — each scored on its own). ρ = Spearman between the true noise
//! level and the score over the 30 graded episodes; bad = share of the 12 bad-operator episodes
//! scored above the graded median; *beats all* = higher ρ than all three baselines and a bad share
//! no lower; flagged = share of (episode, sensor) pairs the per-dimension diagnosis flags among
//! the decoupled ones and among all others. Tuned on seeds 101–105 only; seeds 1–10 reported.
//!
//! Measured 2026-12-18 (`coherence bench score --seeds 10 --markdown`, release build).
//!
//! **Met: bad share 90 % (target ≥ 90 %, no margin), beats all three baselines on 9 of 10 seeds
//! (≥ 9; it loses to the KSG baseline on seed 10, 0.814 against 0.817), decoupled sensors flagged
//! 94 % (≥ 90 %) with 2.5 % of clean ones (≤ 5 %). Not met: median ρ 0.861 (≥ 0.95), minimum
//! 0.754 (≥ 0.90).** The score is the precision-weighted estimate of each episode's extra action
//! variance, the score test of a Gaussian model (derived in
//! `crates/analyze/src/score/incoherence.rs`): a row in a state the sensors cannot tell apart
//! counts little, a row where the others agree counts much. Against the RMS of per-row ratios it
//! replaced (same seeds): median ρ 0.805 → 0.861, minimum 0.684 → 0.754, beats all three 7 → 9 of
//! 10, decoupled sensors flagged 78 % → 94 %, clean ones 3.9 % → 2.5 %; the bad share fell from
//! 96 % to 90 %: the robot with decoupled sensors acts like the noise-free operator, and in wall
//! following its five sound sensors still place its rows among the others' states, where its
//! clean actions agree with them (on seed 1 its three wall-following episodes scored lowest of
//! that task's 21). The issue's own robust k-NN recipe, 0.96–0.98 on the held-out sets,
//! scores median 0.70 here. Why ρ stays under 0.95, measured on the tuning seeds 101–105: in the
//! wandering task 61–65 % of the sound operators' rows see nothing (every reading 0; wall
//! following 9–13 %), and there the careful operators' turns follow a goal the sensors cannot see
//! (the noise-free operator's blind turn has a standard deviation of 0.26–0.29), so graded noise
//! of 0.08–0.32 hides in that ambiguity; the robust k-NN's ρ within wall following alone is
//! 0.79–0.93 (median 0.86), within wandering alone 0.20–0.86 (median 0.58). The smoothness of the
//! noise is not what stops it: an oracle that sees each graded episode's AR(1) noise exactly and
//! ranks by its mean square reaches ρ median 0.984 (5th percentile 0.973, minimum 0.962) over 400
//! simulated sets of this design (30 episodes, lengths 150–400, ρ_AR 0.9;
//! `scripts/score-oracle.py`); what is lost is
//! knowing the clean action from the sensors alone. That blindness is the simulator's: its
//! wandering teacher driving every tick in the paper arena sees nothing in 58–69 % of the ticks,
//! with a blind turn spread of 0.19–0.29 (the generator's module docs).
//!
//! **What the sensors allow** (last column; [`ceiling`]): each graded episode scored against
//! a large noise-free reference of the same generator (100 clean episodes per task and seed),
//! by the clean conditional median and spread at its rows' states, with the noise variance's
//! maximum likelihood. Median 0.954, minimum 0.945 over seeds 1–10 (the best of three
//! statistics on each seed; rows independent given their state alone: 0.953 / 0.945; AR(1)
//! noise: 0.907 / 0.863; the robust k-NN rule: 0.652 / 0.523). So a scorer that knew the
//! clean behaviour exactly, judging each row by its current state, would clear the median
//! target of 0.95 only just (per seed 0.945–0.972: seed 5 under it, seed 7 at 0.950), and
//! the minimum target of 0.90 with room. A scorer that, like ours (0.861), must learn what is
//! done in a state from the *other*, noisy operators has less to go on; what we tried to close
//! the gap, with numbers, is in the ceiling's module docs.
//!
//! | seed | coherence ρ | coherence bad | knn_mean ρ | knn_mean bad | knn_robust ρ | knn_robust bad | ksg_mi ρ | ksg_mi bad | beats all | decoupled flagged | clean flagged | sensor ceiling ρ (robust / iid / AR(1)) |
//! |---|---|---|---|---|---|---|---|---|---|---|---|---|
//! | 1 | 0.869 | 75 % | 0.436 | 75 % | 0.738 | 75 % | 0.776 | 17 % | yes | 94 % | 2.5 % | 0.953 (0.523 / 0.953 / 0.934) |
//! | 2 | 0.885 | 92 % | 0.515 | 92 % | 0.743 | 92 % | 0.705 | 17 % | yes | 89 % | 4.1 % | 0.969 (0.724 / 0.969 / 0.877) |
//! | 3 | 0.795 | 83 % | 0.452 | 83 % | 0.387 | 42 % | 0.746 | 25 % | yes | 100 % | 2.5 % | 0.972 (0.719 / 0.972 / 0.959) |
//! | 4 | 0.937 | 100 % | 0.716 | 75 % | 0.602 | 83 % | 0.743 | 25 % | yes | 100 % | 2.2 % | 0.967 (0.667 / 0.950 / 0.967) |
//! | 5 | 0.904 | 92 % | 0.547 | 92 % | 0.880 | 92 % | 0.836 | 25 % | yes | 94 % | 2.8 % | 0.945 (0.610 / 0.945 / 0.912) |
//! | 6 | 0.863 | 83 % | 0.310 | 67 % | 0.773 | 75 % | 0.536 | 33 % | yes | 67 % | 1.9 % | 0.953 (0.705 / 0.953 / 0.901) |
//! | 7 | 0.754 | 92 % | 0.479 | 83 % | 0.648 | 75 % | 0.645 | 42 % | yes | 100 % | 2.2 % | 0.950 (0.624 / 0.950 / 0.890) |
//! | 8 | 0.852 | 100 % | 0.468 | 100 % | 0.681 | 83 % | 0.645 | 17 % | yes | 100 % | 3.5 % | 0.956 (0.637 / 0.956 / 0.863) |
//! | 9 | 0.858 | 83 % | 0.362 | 75 % | 0.368 | 42 % | 0.760 | 33 % | yes | 94 % | 1.6 % | 0.972 (0.561 / 0.972 / 0.942) |
//! | 10 | 0.814 | 100 % | 0.403 | 100 % | 0.719 | 100 % | 0.817 | 17 % | no | 100 % | 1.6 % | 0.953 (0.673 / 0.953 / 0.901) |
//! | median (min) | 0.861 (0.754) | 90 % | 0.460 (0.310) | 84 % | 0.700 (0.368) | 76 % | 0.745 (0.536) | 25 % | 9 of 10 | 94 % | 2.5 % | 0.954 (0.945); medians 0.652 / 0.953 / 0.907 |

pub mod baselines;
pub mod ceiling;
pub mod generate;
pub mod whole_run;

use serde::Serialize;

use crate::score::rank::spearman;
use crate::{analyze, AnalyzeConfig, AnalyzeError, Table};
use generate::{Behaviour, Kind, Size, Truth};

/// The scorers, in the order they are reported.
pub const SCORERS: [&str; 4] = ["coherence", "knn_mean", "knn_robust", "ksg_mi"];

/// What to run.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchConfig {
    /// Data-set seeds.
    pub seeds: Vec<u64>,
    /// Each data set's size.
    pub size: Size,
    /// The analyzer's settings.
    pub analyze: AnalyzeConfig,
}

/// How one scorer did on one seed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Judged {
    /// Scorer name (one of [`SCORERS`]).
    pub scorer: &'static str,
    /// Spearman's ρ between true noise level and score over the graded episodes.
    pub spearman: f64,
    /// Share of bad-operator episodes scored above the graded median.
    pub bad_share: f64,
}

/// One seed's results.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SeedResult {
    /// Data-set seed.
    pub seed: u64,
    /// Episodes and rows.
    pub episodes: usize,
    /// Rows.
    pub rows: usize,
    /// Episodes the analyzer left unranked for lack of support.
    pub unsupported: usize,
    /// Every scorer, in [`SCORERS`] order.
    pub scorers: Vec<Judged>,
    /// Whether our score beats every baseline on this seed.
    pub beats_all: bool,
    /// The per-dimension diagnosis.
    pub diagnosis: Diagnosed,
    /// What the sensors allow ([`ceiling`]).
    pub ceiling: ceiling::Ceiling,
}

/// Spearman and bad share of `score` (by episode) against the truth.
pub fn judge(scorer: &'static str, score: &[f64], truth: &[Truth]) -> Judged {
    let (mut level, mut graded) = (Vec::new(), Vec::new());
    for (s, t) in score.iter().zip(truth) {
        if let Kind::Graded(l) = t.kind {
            level.push(l);
            graded.push(*s);
        }
    }
    let rho = spearman(&level, &graded).unwrap_or(f64::NAN);
    let mid = crate::score::rank::median(&mut graded.clone());
    let bad: Vec<f64> = score
        .iter()
        .zip(truth)
        .filter(|(_, t)| t.kind.is_bad())
        .map(|(s, _)| *s)
        .collect();
    let above = bad.iter().filter(|&&s| s > mid).count();
    Judged {
        scorer,
        spearman: rho,
        bad_share: above as f64 / bad.len().max(1) as f64,
    }
}

/// The analyzer's settings the benchmark runs: the defaults, with the MQE series only at
/// episode ends (eq. 3 plays no part in the score, and the series is most of the time).
pub fn analyzer_config() -> AnalyzeConfig {
    AnalyzeConfig {
        mqe_every: usize::MAX / 2,
        ..AnalyzeConfig::default()
    }
}

/// The rows of the episodes `keep` accepts, renumbered, and each kept episode's index in
/// `t`.
pub fn episodes_of(t: &Table, keep: impl Fn(usize) -> bool) -> (Table, Vec<usize>) {
    let (ds, da) = (t.sensor_dim(), t.action_dim());
    let kept: Vec<usize> = (0..t.episode_names.len()).filter(|&e| keep(e)).collect();
    let mut new_index = vec![None; t.episode_names.len()];
    for (i, &e) in kept.iter().enumerate() {
        new_index[e] = Some(i as u32);
    }
    let mut out = Table {
        episode_names: kept.iter().map(|&e| t.episode_names[e].clone()).collect(),
        operator: t.operator.as_ref().map(|_| Vec::new()),
        ..t.meta()
    };
    for r in 0..t.len() {
        let Some(e) = new_index[t.episode[r] as usize] else {
            continue;
        };
        out.sensors
            .extend_from_slice(&t.sensors[r * ds..(r + 1) * ds]);
        out.actions
            .extend_from_slice(&t.actions[r * da..(r + 1) * da]);
        out.episode.push(e);
        out.source_row.push(t.source_row[r]);
        if let (Some(o), Some(src)) = (out.operator.as_mut(), t.operator.as_ref()) {
            o.push(src[r]);
        }
    }
    (out, kept)
}

/// What every scorer made of one data set, by episode index.
#[derive(Debug, Clone, PartialEq)]
pub struct Scores {
    /// Per scorer (in [`SCORERS`] order), every episode's score.
    pub scores: Vec<Vec<f64>>,
    /// Per episode, per sensor: whether the analyzer's diagnosis flagged it.
    pub flagged: Vec<Vec<bool>>,
    /// Episodes the analyzer left unranked for lack of support.
    pub unsupported: usize,
}

/// Every scorer's score of every episode, each task scored on its own: a data set says
/// which task each episode shows, and an episode is only evidence about episodes of the same
/// task.
pub fn scores(
    table: &Table,
    truth: &[Truth],
    config: &AnalyzeConfig,
) -> Result<Scores, AnalyzeError> {
    let ne = truth.len();
    let mut all = vec![vec![f64::NAN; ne]; SCORERS.len()];
    let mut flagged = vec![Vec::new(); ne];
    let mut unsupported = 0;
    for task in [Behaviour::WallFollowing, Behaviour::Wandering] {
        let (t, kept) = episodes_of(table, |e| truth[e].behaviour == task);
        if kept.is_empty() {
            continue;
        }
        let analysis = analyze(&t, config, &mut |_| {})?;
        unsupported += analysis.episodes.iter().filter(|s| !s.supported).count();
        let ours: Vec<f64> = analysis.episodes.iter().map(|s| s.incoherence).collect();
        let each = [
            ours,
            baselines::knn_mean(&t),
            baselines::knn_robust(&t),
            baselines::ksg_mi(&t),
        ];
        for (k, s) in each.iter().enumerate() {
            for (i, &e) in kept.iter().enumerate() {
                all[k][e] = s[i];
            }
        }
        for (i, &e) in kept.iter().enumerate() {
            flagged[e] = analysis.dimensions.episodes.flags[i].clone();
        }
    }
    Ok(Scores {
        scores: all,
        flagged,
        unsupported,
    })
}

/// The diagnosis on one seed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Diagnosed {
    /// Decoupled (episode, sensor) pairs flagged / all decoupled pairs.
    pub decoupled_flagged: f64,
    /// Clean (episode, sensor) pairs flagged / all clean pairs.
    pub clean_flagged: f64,
}

/// The diagnosis's hit rates on the decoupled sensors and on all the others.
pub fn diagnose(flagged: &[Vec<bool>], truth: &[Truth]) -> Diagnosed {
    let (mut hit, mut decoupled, mut false_flags, mut clean) = (0, 0, 0, 0);
    for (flags, t) in flagged.iter().zip(truth) {
        for (d, &f) in flags.iter().enumerate() {
            if t.kind == Kind::Decoupled && generate::DECOUPLED.contains(&d) {
                decoupled += 1;
                hit += usize::from(f);
            } else {
                clean += 1;
                false_flags += usize::from(f);
            }
        }
    }
    Diagnosed {
        decoupled_flagged: hit as f64 / decoupled.max(1) as f64,
        clean_flagged: false_flags as f64 / clean.max(1) as f64,
    }
}

/// Runs one seed.
pub fn run_seed(seed: u64, config: &BenchConfig) -> Result<SeedResult, AnalyzeError> {
    let (table, truth) = generate::generate(seed, config.size);
    let found = scores(&table, &truth, &config.analyze)?;
    let scorers: Vec<Judged> = SCORERS
        .iter()
        .zip(&found.scores)
        .map(|(&name, s)| judge(name, s, &truth))
        .collect();
    let beats_all = scorers[1..]
        .iter()
        .all(|b| scorers[0].spearman > b.spearman && scorers[0].bad_share >= b.bad_share);
    Ok(SeedResult {
        seed,
        episodes: truth.len(),
        rows: table.len(),
        unsupported: found.unsupported,
        scorers,
        beats_all,
        diagnosis: diagnose(&found.flagged, &truth),
        ceiling: ceiling::ceiling(seed, config.size, &table, &truth),
    })
}

/// Summary over seeds of one scorer.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Overall {
    /// Scorer name.
    pub scorer: &'static str,
    /// Median Spearman over seeds.
    pub spearman_median: f64,
    /// Smallest Spearman.
    pub spearman_min: f64,
    /// Bad-operator episodes above the graded median, pooled over seeds.
    pub bad_share: f64,
}

/// The whole benchmark.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Report {
    /// Per seed.
    pub seeds: Vec<SeedResult>,
    /// Per scorer over all seeds.
    pub overall: Vec<Overall>,
    /// Per ceiling statistic over all seeds.
    pub ceiling: Vec<Overall>,
    /// Median over seeds of each seed's best ceiling statistic.
    pub sensor_ceiling_median: f64,
    /// The smallest.
    pub sensor_ceiling_min: f64,
    /// Seeds on which our score beats all three baselines.
    pub beats_all_seeds: usize,
    /// Decoupled pairs flagged, averaged over seeds.
    pub decoupled_flagged: f64,
    /// Clean pairs flagged, averaged over seeds.
    pub clean_flagged: f64,
}

/// Runs every seed; `progress(done)` after each.
pub fn run(config: &BenchConfig, progress: &mut dyn FnMut(usize)) -> Result<Report, AnalyzeError> {
    let mut seeds = Vec::new();
    for (i, &seed) in config.seeds.iter().enumerate() {
        seeds.push(run_seed(seed, config)?);
        progress(i + 1);
    }
    let overall = SCORERS
        .iter()
        .enumerate()
        .map(|(k, &scorer)| over_seeds(scorer, &seeds, |s| &s.scorers[k]))
        .collect();
    let ceiling = ceiling::STATISTICS
        .iter()
        .enumerate()
        .map(|(k, &scorer)| over_seeds(scorer, &seeds, |s| &s.ceiling.statistics[k]))
        .collect();
    let mut best: Vec<f64> = seeds.iter().map(|s| s.ceiling.sensor_ceiling).collect();
    let pooled = |f: fn(&Diagnosed) -> f64| {
        seeds.iter().map(|s| f(&s.diagnosis)).sum::<f64>() / seeds.len().max(1) as f64
    };
    Ok(Report {
        beats_all_seeds: seeds.iter().filter(|s| s.beats_all).count(),
        decoupled_flagged: pooled(|d| d.decoupled_flagged),
        clean_flagged: pooled(|d| d.clean_flagged),
        overall,
        ceiling,
        sensor_ceiling_min: best.iter().copied().fold(f64::INFINITY, f64::min),
        sensor_ceiling_median: crate::score::rank::median(&mut best),
        seeds,
    })
}

/// One scorer's Spearman median and minimum over the seeds, and its pooled bad share.
fn over_seeds(
    scorer: &'static str,
    seeds: &[SeedResult],
    of: impl Fn(&SeedResult) -> &Judged,
) -> Overall {
    let mut rho: Vec<f64> = seeds.iter().map(|s| of(s).spearman).collect();
    let bad = seeds.iter().map(|s| of(s).bad_share).sum::<f64>();
    Overall {
        scorer,
        spearman_min: rho.iter().copied().fold(f64::INFINITY, f64::min),
        spearman_median: crate::score::rank::median(&mut rho),
        bad_share: bad / seeds.len().max(1) as f64,
    }
}

impl Report {
    /// The report as a markdown table: one row per seed (Spearman / bad share of each scorer),
    /// then the medians and minima.
    pub fn markdown(&self) -> String {
        let mut s = String::from("| seed |");
        for name in SCORERS {
            s.push_str(&format!(" {name} ρ | {name} bad |"));
        }
        s.push_str(" beats all | decoupled flagged | clean flagged |");
        s.push_str(" sensor ceiling ρ (robust / iid / AR(1)) |\n|---|");
        s.push_str(&"---|---|".repeat(SCORERS.len()));
        s.push_str("---|---|---|---|\n");
        for r in &self.seeds {
            s.push_str(&format!("| {} |", r.seed));
            for j in &r.scorers {
                s.push_str(&format!(
                    " {:.3} | {:.0} % |",
                    j.spearman,
                    100.0 * j.bad_share
                ));
            }
            let each: Vec<f64> = r.ceiling.statistics.iter().map(|j| j.spearman).collect();
            s.push_str(&format!(
                " {} | {:.0} % | {:.1} % | {:.3} ({}) |\n",
                if r.beats_all { "yes" } else { "no" },
                100.0 * r.diagnosis.decoupled_flagged,
                100.0 * r.diagnosis.clean_flagged,
                r.ceiling.sensor_ceiling,
                three(&each),
            ));
        }
        s.push_str("| median (min) |");
        for o in &self.overall {
            s.push_str(&format!(
                " {:.3} ({:.3}) | {:.0} % |",
                o.spearman_median,
                o.spearman_min,
                100.0 * o.bad_share
            ));
        }
        let medians: Vec<f64> = self.ceiling.iter().map(|o| o.spearman_median).collect();
        s.push_str(&format!(
            " {} of {} | {:.0} % | {:.1} % | {:.3} ({:.3}); medians {} |\n",
            self.beats_all_seeds,
            self.seeds.len(),
            100.0 * self.decoupled_flagged,
            100.0 * self.clean_flagged,
            self.sensor_ceiling_median,
            self.sensor_ceiling_min,
            three(&medians),
        ));
        s
    }
}

/// Spearmans as "a / b / c".
fn three(rho: &[f64]) -> String {
    let each: Vec<String> = rho.iter().map(|r| format!("{r:.3}")).collect();
    each.join(" / ")
}
