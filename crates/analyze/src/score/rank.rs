//! Ranking episodes and operators, and how stable the ranking is across map seeds.

use serde::Serialize;

use super::Score;

/// Ranks the supported scores by incoherence, 1 = most coherent (ties by order); the
/// unsupported get no rank.
pub fn rank(scores: &mut [Score]) {
    let mut order: Vec<usize> = (0..scores.len()).filter(|&i| scores[i].supported).collect();
    order.sort_by(|&a, &b| {
        scores[a]
            .incoherence
            .total_cmp(&scores[b].incoherence)
            .then(a.cmp(&b))
    });
    for s in scores.iter_mut() {
        s.rank = None;
    }
    for (r, &i) in order.iter().enumerate() {
        scores[i].rank = Some(r + 1);
    }
}

/// Ranks from 1 with ties given their average rank.
fn average_ranks(v: &[f64]) -> Vec<f64> {
    let mut idx: Vec<usize> = (0..v.len()).collect();
    idx.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
    let mut r = vec![0.0; v.len()];
    let mut i = 0;
    while i < idx.len() {
        let mut j = i;
        while j + 1 < idx.len() && v[idx[j + 1]] == v[idx[i]] {
            j += 1;
        }
        let avg = (i + j) as f64 / 2.0 + 1.0;
        for &k in &idx[i..=j] {
            r[k] = avg;
        }
        i = j + 1;
    }
    r
}

/// Spearman's rank correlation (Pearson on average ranks); `None` with fewer than 3 values
/// or when either side is constant.
pub fn spearman(x: &[f64], y: &[f64]) -> Option<f64> {
    if x.len() != y.len() || x.len() < 3 {
        return None;
    }
    let (rx, ry) = (average_ranks(x), average_ranks(y));
    let n = x.len() as f64;
    let (mx, my) = (rx.iter().sum::<f64>() / n, ry.iter().sum::<f64>() / n);
    let cov: f64 = rx.iter().zip(&ry).map(|(a, b)| (a - mx) * (b - my)).sum();
    let vx: f64 = rx.iter().map(|a| (a - mx).powi(2)).sum();
    let vy: f64 = ry.iter().map(|b| (b - my).powi(2)).sum();
    (vx > 0.0 && vy > 0.0).then(|| cov / (vx * vy).sqrt())
}

/// How much the episode ranking depends on the sensor map's seed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Stability {
    /// The sensor-map seeds compared (the first is the reported map's).
    pub seeds: Vec<u64>,
    /// Episodes compared (those supported under the reported map).
    pub episodes: usize,
    /// Spearman's ρ between the rankings of every pair of seeds: mean.
    pub spearman_mean: Option<f64>,
    /// The smallest pairwise ρ.
    pub spearman_min: Option<f64>,
}

/// The stability of the rankings `scores[seed][episode]` over `episodes` indices.
pub fn stability(seeds: Vec<u64>, scores: &[Vec<f64>], episodes: &[usize]) -> Stability {
    let pick = |s: &Vec<f64>| episodes.iter().map(|&e| s[e]).collect::<Vec<f64>>();
    let mut rhos = Vec::new();
    for a in 0..scores.len() {
        for b in a + 1..scores.len() {
            if let Some(r) = spearman(&pick(&scores[a]), &pick(&scores[b])) {
                rhos.push(r);
            }
        }
    }
    let complete = rhos.len() == scores.len() * scores.len().saturating_sub(1) / 2;
    Stability {
        seeds,
        episodes: episodes.len(),
        spearman_mean: (complete && !rhos.is_empty())
            .then(|| rhos.iter().sum::<f64>() / rhos.len() as f64),
        spearman_min: (complete && !rhos.is_empty())
            .then(|| rhos.iter().copied().fold(f64::INFINITY, f64::min)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spearman_handles_ties_and_order() {
        assert_eq!(spearman(&[1.0, 2.0, 3.0], &[10.0, 20.0, 30.0]), Some(1.0));
        assert_eq!(spearman(&[1.0, 2.0, 3.0], &[3.0, 2.0, 1.0]), Some(-1.0));
        assert_eq!(spearman(&[1.0, 1.0, 1.0], &[1.0, 2.0, 3.0]), None);
        let r = spearman(&[1.0, 2.0, 2.0, 3.0], &[1.0, 2.0, 3.0, 4.0]).unwrap_or(0.0);
        assert!((r - 0.9486832980505138).abs() < 1e-12, "{r}");
    }
}
