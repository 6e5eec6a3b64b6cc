//! Data from a known policy with noise injected at known levels: the score must rank it.

use coherence_analyze::{analyze, input, AnalyzeConfig, ColumnSpec};
use rand::rngs::SmallRng;
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;

use crate::data::state;

struct Episode {
    name: String,
    operator: String,
    /// Injected action noise (sd); `None` for the state-independent operator.
    sigma: Option<f64>,
}

/// Writes the data set as CSV with episodes in `order`; returns the episodes.
fn dataset(path: &std::path::Path, order_seed: Option<u64>) -> Vec<Episode> {
    let mut episodes = Vec::new();
    for (o, base) in [("A", 0.0), ("B", 0.05), ("C", 0.1), ("D", 0.2)] {
        for e in 0..5 {
            episodes.push(Episode {
                name: format!("{o}{e}"),
                operator: o.into(),
                sigma: Some(base + 0.012 * e as f64),
            });
        }
    }
    for e in 0..3 {
        episodes.push(Episode {
            name: format!("E{e}"),
            operator: "E".into(),
            sigma: None,
        });
    }
    let mut order: Vec<usize> = (0..episodes.len()).collect();
    if let Some(seed) = order_seed {
        let mut rng = SmallRng::seed_from_u64(seed);
        for i in (1..order.len()).rev() {
            order.swap(i, rng.random_range(0..=i));
        }
    }
    let mut w = csv::Writer::from_path(path).unwrap();
    w.write_record([
        "s1", "s2", "s3", "s4", "s5", "s6", "s7", "s8", "a1", "a2", "episode", "operator",
    ])
    .unwrap();
    let clean_actions = [[0.1, 0.9], [0.9, 0.1], [0.5, 0.5]];
    for &i in &order {
        let ep = &episodes[i];
        // Each episode's own stream of states, whatever its place in the file.
        let mut rng = SmallRng::seed_from_u64(1000 + i as u64);
        for _ in 0..200 {
            let (s, a) = state(&mut rng);
            let a = match ep.sigma {
                Some(sd) => [
                    a[0] + sd * rng.sample::<f64, _>(StandardNormal),
                    a[1] + sd * rng.sample::<f64, _>(StandardNormal),
                ],
                None => clean_actions[rng.random_range(0..3)],
            };
            let mut row: Vec<String> = s.iter().chain(&a).map(|v| v.to_string()).collect();
            row.push(ep.name.clone());
            row.push(ep.operator.clone());
            w.write_record(&row).unwrap();
        }
    }
    w.flush().unwrap();
    episodes
}

/// Incoherence by episode name.
type EpisodeScores = std::collections::BTreeMap<String, f64>;
/// Operator name, rank and incoherence.
type OperatorScore = (String, usize, f64);

fn spec() -> ColumnSpec {
    ColumnSpec {
        sensors: (1..=8).map(|i| format!("s{i}")).collect(),
        actions: vec!["a1".into(), "a2".into()],
        episode: Some("episode".into()),
        operator: Some("operator".into()),
        ..ColumnSpec::default()
    }
}

fn spearman(x: &[f64], y: &[f64]) -> f64 {
    let rank = |v: &[f64]| {
        let mut idx: Vec<usize> = (0..v.len()).collect();
        idx.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
        let mut r = vec![0.0; v.len()];
        for (k, &i) in idx.iter().enumerate() {
            r[i] = k as f64;
        }
        r
    };
    let (rx, ry) = (rank(x), rank(y));
    let n = x.len() as f64;
    let d2: f64 = rx.iter().zip(&ry).map(|(a, b)| (a - b).powi(2)).sum();
    1.0 - 6.0 * d2 / (n * (n * n - 1.0))
}

fn scores_by_name(path: &std::path::Path) -> (EpisodeScores, Vec<OperatorScore>) {
    let table = input::read(path, &spec()).unwrap();
    let a = analyze(&table, &AnalyzeConfig::default(), &mut |_| {}).unwrap();
    // The ranking must not be an accident of one map's seed: issue 12's target, fixed before
    // it was measured, is a Spearman of at least 0.9 between the rankings of 5 seeds.
    let st = a.stability.clone().unwrap();
    eprintln!("ranking stability over seeds {:?}: {st:?}", st.seeds);
    assert_eq!(st.seeds.len(), 5);
    assert!(st.spearman_min.is_some_and(|r| r >= 0.9), "{st:?}");
    let eps = a
        .episodes
        .iter()
        .map(|s| (s.name.clone(), s.incoherence))
        .collect();
    let ops = a
        .operators
        .iter()
        .map(|s| (s.name.clone(), s.rank.unwrap_or(0), s.incoherence))
        .collect();
    (eps, ops)
}

fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("coherence-analyze-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn ranking_follows_the_injected_noise_and_survives_shuffling() {
    let dir = scratch("known");
    let episodes = dataset(&dir.join("data.csv"), None);
    let (scores, operators) = scores_by_name(&dir.join("data.csv"));
    let (sig, inc): (Vec<f64>, Vec<f64>) = episodes
        .iter()
        .filter_map(|e| e.sigma.map(|s| (s, scores[&e.name])))
        .unzip();
    let rho = spearman(&sig, &inc);
    eprintln!("episode Spearman(injected noise, incoherence) = {rho:.3}");
    assert!(
        rho >= 0.9,
        "ranking does not follow the injected noise: ρ = {rho}"
    );

    eprintln!("operators (name, rank, incoherence): {operators:?}");
    let rank = |name: &str| operators.iter().find(|o| o.0 == name).map_or(0, |o| o.1);
    let worst_noisy = ["A", "B", "C", "D"]
        .iter()
        .copied()
        .max_by_key(|o| rank(o))
        .unwrap_or("");
    assert_eq!(
        worst_noisy, "D",
        "the noisiest operator must rank last among A–D"
    );
    assert!(
        rank("E") >= 4,
        "clean but state-independent actions must rank among the incoherent (rank {} of 5)",
        rank("E")
    );

    dataset(&dir.join("shuffled.csv"), Some(7));
    let (shuffled, _) = scores_by_name(&dir.join("shuffled.csv"));
    let names: Vec<&String> = scores.keys().collect();
    let a: Vec<f64> = names.iter().map(|n| scores[*n]).collect();
    let b: Vec<f64> = names.iter().map(|n| shuffled[*n]).collect();
    let rho = spearman(&a, &b);
    eprintln!("Spearman(original order, shuffled order) = {rho:.3}");
    assert!(
        rho >= 0.9,
        "shuffling the episodes changed the ranking: ρ = {rho}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn nonsense_sensors_are_incoherent_too() {
    // One episode whose sensors are random: its actions cannot follow them.
    let dir = scratch("nonsense");
    let path = dir.join("data.csv");
    let mut w = csv::Writer::from_path(&path).unwrap();
    w.write_record([
        "s1", "s2", "s3", "s4", "s5", "s6", "s7", "s8", "a1", "a2", "episode",
    ])
    .unwrap();
    for e in 0..6 {
        let mut rng = SmallRng::seed_from_u64(50 + e);
        for _ in 0..200 {
            let (mut s, a) = state(&mut rng);
            if e == 5 {
                s.iter_mut().for_each(|x| *x = rng.random());
            }
            let mut row: Vec<String> = s.iter().chain(&a).map(|v| v.to_string()).collect();
            row.push(format!("ep{e}"));
            w.write_record(&row).unwrap();
        }
    }
    w.flush().unwrap();
    let mut spec = spec();
    spec.operator = None;
    let table = input::read(&path, &spec).unwrap();
    let a = analyze(&table, &AnalyzeConfig::default(), &mut |_| {}).unwrap();
    let worst = a
        .episodes
        .iter()
        .max_by(|x, y| x.incoherence.total_cmp(&y.incoherence))
        .map(|s| s.name.clone());
    eprintln!(
        "{:?}",
        a.episodes
            .iter()
            .map(|s| (&s.name, s.incoherence))
            .collect::<Vec<_>>()
    );
    assert_eq!(worst.as_deref(), Some("ep5"));
    std::fs::remove_dir_all(&dir).ok();
}
