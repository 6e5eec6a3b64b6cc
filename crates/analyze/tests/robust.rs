//! The score holds up on data it was not tuned on: the three properties issue 12 names, on
//! data generated here, each with its threshold and the reason for it written before the
//! data was run.

use coherence_analyze::score::rank::spearman;
use coherence_analyze::{analyze, output, AnalyzeConfig};
use rand::rngs::SmallRng;
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;

use crate::data::{state, Rows};

fn gauss(rng: &mut SmallRng) -> f64 {
    rng.sample::<f64, _>(StandardNormal)
}

#[test]
fn an_episode_in_states_no_one_else_visits_is_unsupported_not_coherent() {
    let mut rows = Rows::new(false);
    let mut rng = SmallRng::seed_from_u64(31);
    for e in 0..6 {
        for _ in 0..200 {
            let (s, a) = state(&mut rng);
            let a = [a[0] + 0.05 * gauss(&mut rng), a[1] + 0.05 * gauss(&mut rng)];
            rows.push(&s, &a, &format!("ep{e}"), "");
        }
    }
    // A careful operator, but somewhere else: sensors in a range the others never reach,
    // actions an exact function of them. Nothing in the data says whether that is right.
    for _ in 0..200 {
        let (s, a) = state(&mut rng);
        let s: Vec<f64> = s.iter().map(|x| x + 0.8).collect();
        rows.push(&s, &a, "elsewhere", "");
    }
    let table = rows.table;
    let a = analyze(&table, &AnalyzeConfig::default(), &mut |_| {}).unwrap();
    for s in &a.episodes {
        eprintln!(
            "{}: incoherence {:.3}, support {:.2}, rank {:?}",
            s.name, s.incoherence, s.support, s.rank
        );
    }
    let far = a.episodes.iter().find(|s| s.name == "elsewhere").unwrap();
    assert!(!far.supported && far.rank.is_none(), "{far:?}");
    assert!(
        far.incoherence.is_finite(),
        "still scored against the nearest visited states"
    );
    assert!(
        a.episodes
            .iter()
            .filter(|s| s.name != "elsewhere")
            .all(|s| s.supported && s.rank.is_some()),
        "the others share their states and are ranked"
    );
    let summary = output::summary(&a, &table, "test", output::Timings::default());
    assert_eq!(summary.unsupported_episodes, ["elsewhere"]);
    assert!(!summary
        .most_coherent_episodes
        .contains(&"elsewhere".to_string()));
    let mut csv = Vec::new();
    output::write_episodes(&a, &mut csv).unwrap();
    let csv = String::from_utf8(csv).unwrap();
    assert!(
        csv.lines()
            .any(|l| l.starts_with("elsewhere,") && l.ends_with(",unsupported,")),
        "{csv}"
    );
}

/// How a careless operator acts, ignoring the sensors.
#[derive(Debug, Clone, Copy)]
enum Careless {
    /// A few clean actions picked at random.
    RandomClean,
    /// Always the same action, the data's average.
    Constant,
    /// A slow random walk of its own.
    Drift,
}

#[test]
fn an_operator_who_ignores_the_sensors_ranks_among_the_least_coherent() {
    // Four careful operators with growing motor noise and one careless operator who gives
    // 5 of the 17 episodes (29 % of the data): enough for the careless episodes to vouch for
    // one another if they were compared with data that includes them.
    for how in [Careless::RandomClean, Careless::Constant, Careless::Drift] {
        let mut rows = Rows::new(true);
        let mut rng = SmallRng::seed_from_u64(77);
        for (op, sd) in [("A", 0.02), ("B", 0.05), ("C", 0.08), ("D", 0.12)] {
            for e in 0..3 {
                for _ in 0..200 {
                    let (s, a) = state(&mut rng);
                    let a = [a[0] + sd * gauss(&mut rng), a[1] + sd * gauss(&mut rng)];
                    rows.push(&s, &a, &format!("{op}{e}"), op);
                }
            }
        }
        for e in 0..5 {
            let mut walk = [0.5, 0.5];
            for _ in 0..200 {
                let (s, _) = state(&mut rng);
                let a = match how {
                    Careless::RandomClean => {
                        [[0.1, 0.9], [0.9, 0.1], [0.5, 0.5]][rng.random_range(0..3)]
                    }
                    Careless::Constant => [0.5, 0.5],
                    Careless::Drift => {
                        for w in &mut walk {
                            *w = (*w + 0.03 * gauss(&mut rng)).clamp(0.1, 0.9);
                        }
                        walk
                    }
                };
                rows.push(&s, &a, &format!("E{e}"), "E");
            }
        }
        let a = analyze(&rows.table, &AnalyzeConfig::default(), &mut |_| {}).unwrap();
        let ops: Vec<(String, Option<usize>, f64)> = a
            .operators
            .iter()
            .map(|s| (s.name.clone(), s.rank, s.incoherence))
            .collect();
        let mean_episode = |op: &str| {
            let v: Vec<f64> = a
                .episodes
                .iter()
                .filter(|s| s.operator.as_deref() == Some(op))
                .map(|s| s.incoherence)
                .collect();
            v.iter().sum::<f64>() / v.len() as f64
        };
        eprintln!(
            "{how:?}: operators {ops:?}; mean episode incoherence A {:.3} D {:.3} E {:.3}",
            mean_episode("A"),
            mean_episode("D"),
            mean_episode("E")
        );
        let e = ops.iter().find(|o| o.0 == "E").unwrap();
        // Among the least coherent = one of the last two of five.
        assert!(e.1.is_some_and(|r| r >= 4), "{how:?}: {ops:?}");
    }
}

#[test]
fn temporally_smooth_action_noise_ranks_like_white_noise_of_the_same_size() {
    // Two noise sizes; at each, four episodes of white noise and four of AR(1) noise with
    // ρ = 0.95 scaled to the same marginal standard deviation.
    let (rho, len) = (0.95f64, 600);
    let mut rows = Rows::new(false);
    let mut rng = SmallRng::seed_from_u64(5);
    let mut kinds = Vec::new();
    for (level, sd) in [(0, 0.04), (1, 0.12)] {
        for smooth in [false, true] {
            for k in 0..4 {
                let name = format!("{}{level}-{k}", if smooth { "smooth" } else { "white" });
                let mut z = [gauss(&mut rng), gauss(&mut rng)];
                for _ in 0..len {
                    let (s, a) = state(&mut rng);
                    for zi in &mut z {
                        *zi = if smooth {
                            rho * *zi + (1.0 - rho * rho).sqrt() * gauss(&mut rng)
                        } else {
                            gauss(&mut rng)
                        };
                    }
                    rows.push(&s, &[a[0] + sd * z[0], a[1] + sd * z[1]], &name, "");
                }
                kinds.push((name, level, smooth));
            }
        }
    }
    let a = analyze(&rows.table, &AnalyzeConfig::default(), &mut |_| {}).unwrap();
    let score = |name: &str| {
        a.episodes
            .iter()
            .find(|s| s.name == name)
            .map_or(f64::NAN, |s| s.incoherence)
    };
    let mean = |level, smooth| {
        let v: Vec<f64> = kinds
            .iter()
            .filter(|k| k.1 == level && k.2 == smooth)
            .map(|k| score(&k.0))
            .collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    // The score is an excess variance over the others' (1 + v̂/σ̄², with an origin that is
    // not 0), so "same size ⇒ same score" is judged against the gap between the two sizes,
    // not as a ratio of scores.
    let gap = (mean(1, false) + mean(1, true) - mean(0, false) - mean(0, true)) / 2.0;
    for level in [0, 1] {
        let (w, s) = (mean(level, false), mean(level, true));
        eprintln!(
            "noise level {level}: white {w:.4}, smooth {s:.4}, difference {:.3} of the gap between the sizes",
            (s - w) / gap
        );
        // Same size ⇒ same score. Smooth noise has fewer independent draws per episode
        // (600 · (1 − ρ)/(1 + ρ) ≈ 15), so four episodes' mean noise variance varies by about
        // √(2/15/4) ≈ 18 %: at the larger size (variance 0.0144 against 0.0016) about 20 % of
        // the gap, at the smaller 2 %. Half the gap is 2.5 of those at the larger size.
        assert!(
            (s - w).abs() <= 0.5 * gap,
            "level {level}: smooth {s} vs white {w}, gap {gap}"
        );
    }
    // And the size decides the order, whatever the kind of noise.
    let small_worst = kinds
        .iter()
        .filter(|k| k.1 == 0)
        .map(|k| score(&k.0))
        .fold(f64::NEG_INFINITY, f64::max);
    let large_best = kinds
        .iter()
        .filter(|k| k.1 == 1)
        .map(|k| score(&k.0))
        .fold(f64::INFINITY, f64::min);
    assert!(small_worst < large_best, "{small_worst} vs {large_best}");
    let sizes: Vec<f64> = kinds.iter().map(|k| k.1 as f64).collect();
    let scores: Vec<f64> = kinds.iter().map(|k| score(&k.0)).collect();
    eprintln!(
        "Spearman(noise size, incoherence) = {:?}",
        spearman(&sizes, &scores)
    );
}
