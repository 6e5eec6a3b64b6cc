//! Feature statistics in LeRobot's layout: per episode `min, max, mean, std, count` and the
//! quantiles `q01 … q99` of each element, and their aggregate over the data set as LeRobot
//! aggregates them (`lerobot.datasets.compute_stats.aggregate_feature_stats`: count-weighted
//! means, pooled variance, count-weighted quantiles). Our quantiles are exact (linear
//! interpolation between order statistics, numpy's default); LeRobot's own are read off a
//! histogram, so they may differ in the last digits.

use coherence_learn::stats::quantile_sorted;
use serde_json::{json, Value};

/// The quantiles LeRobot 0.6 records, and their names.
pub const QUANTILES: [(&str, f64); 5] = [
    ("q01", 0.01),
    ("q10", 0.10),
    ("q50", 0.50),
    ("q90", 0.90),
    ("q99", 0.99),
];

/// Statistics of one feature, one value per element.
#[derive(Debug, Clone, PartialEq)]
pub struct FeatureStats {
    /// Minimum.
    pub min: Vec<f64>,
    /// Maximum.
    pub max: Vec<f64>,
    /// Mean.
    pub mean: Vec<f64>,
    /// Standard deviation (population, as numpy's default).
    pub std: Vec<f64>,
    /// Values per element.
    pub count: u64,
    /// The [`QUANTILES`], in order.
    pub quantiles: [Vec<f64>; 5],
}

impl FeatureStats {
    /// The statistics of `rows` values of `dim` elements, `value(row, element)`; `rows` > 0.
    pub fn of(rows: usize, dim: usize, value: impl Fn(usize, usize) -> f64) -> Self {
        let mut s = FeatureStats {
            min: Vec::with_capacity(dim),
            max: Vec::with_capacity(dim),
            mean: Vec::with_capacity(dim),
            std: Vec::with_capacity(dim),
            count: rows as u64,
            quantiles: Default::default(),
        };
        let mut col = Vec::with_capacity(rows);
        for k in 0..dim {
            col.clear();
            col.extend((0..rows).map(|r| value(r, k)));
            col.sort_by(f64::total_cmp);
            let mean = col.iter().sum::<f64>() / rows as f64;
            let var = col.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / rows as f64;
            s.min.push(col[0]);
            s.max.push(col[rows - 1]);
            s.mean.push(mean);
            s.std.push(var.sqrt());
            for (q, (_, p)) in s.quantiles.iter_mut().zip(QUANTILES) {
                q.push(quantile_sorted(&col, p));
            }
        }
        s
    }

    /// The statistics of the union of the episodes `parts` summarise (LeRobot's formula).
    pub fn aggregate(parts: &[FeatureStats]) -> Self {
        let dim = parts.first().map_or(0, |p| p.mean.len());
        let total: f64 = parts.iter().map(|p| p.count as f64).sum();
        let weighted = |f: &dyn Fn(&FeatureStats, usize) -> f64| -> Vec<f64> {
            (0..dim)
                .map(|k| parts.iter().map(|p| f(p, k) * p.count as f64).sum::<f64>() / total)
                .collect()
        };
        let mean = weighted(&|p, k| p.mean[k]);
        let var = weighted(&|p, k| p.std[k].powi(2) + (p.mean[k] - mean[k]).powi(2));
        let fold = |f: fn(f64, f64) -> f64, pick: fn(&FeatureStats) -> &Vec<f64>, start| {
            (0..dim)
                .map(|k| parts.iter().map(|p| pick(p)[k]).fold(start, f))
                .collect()
        };
        let mut quantiles: [Vec<f64>; 5] = Default::default();
        for (i, q) in quantiles.iter_mut().enumerate() {
            *q = weighted(&|p, k| p.quantiles[i][k]);
        }
        FeatureStats {
            min: fold(f64::min, |p| &p.min, f64::INFINITY),
            max: fold(f64::max, |p| &p.max, f64::NEG_INFINITY),
            mean,
            std: var.into_iter().map(f64::sqrt).collect(),
            count: total as u64,
            quantiles,
        }
    }

    /// Named value lists, `count` last among the moments as LeRobot writes them.
    pub fn named(&self) -> Vec<(&'static str, Vec<f64>)> {
        let mut v = vec![
            ("min", self.min.clone()),
            ("max", self.max.clone()),
            ("mean", self.mean.clone()),
            ("std", self.std.clone()),
        ];
        v.extend(
            QUANTILES
                .iter()
                .zip(&self.quantiles)
                .map(|((name, _), q)| (*name, q.clone())),
        );
        v
    }

    /// As `meta/stats.json` holds one feature.
    pub fn to_json(&self) -> Value {
        let mut m = serde_json::Map::new();
        for (name, values) in self.named() {
            m.insert(name.into(), json!(values));
        }
        m.insert("count".into(), json!([self.count]));
        Value::Object(m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn aggregate_equals_the_statistics_of_the_union() {
        let a: Vec<f64> = (0..10).map(|v| v as f64).collect();
        let b: Vec<f64> = (0..30).map(|v| (v * 7 % 13) as f64 + 0.5).collect();
        let all: Vec<f64> = a.iter().chain(&b).copied().collect();
        let sa = FeatureStats::of(a.len(), 1, |r, _| a[r]);
        let sb = FeatureStats::of(b.len(), 1, |r, _| b[r]);
        let whole = FeatureStats::of(all.len(), 1, |r, _| all[r]);
        let agg = FeatureStats::aggregate(&[sa, sb]);
        assert_eq!(agg.count, 40);
        assert_eq!((agg.min[0], agg.max[0]), (whole.min[0], whole.max[0]));
        assert!((agg.mean[0] - whole.mean[0]).abs() < 1e-12);
        assert!((agg.std[0] - whole.std[0]).abs() < 1e-12);
    }

    #[test]
    fn quantiles_interpolate_as_numpy() {
        // numpy.quantile([1, 2, 3, 4], [0.1, 0.5, 0.9]) = [1.3, 2.5, 3.7]
        let s = FeatureStats::of(4, 1, |r, _| (r + 1) as f64);
        assert!((s.quantiles[1][0] - 1.3).abs() < 1e-12);
        assert!((s.quantiles[2][0] - 2.5).abs() < 1e-12);
        assert!((s.quantiles[3][0] - 3.7).abs() < 1e-12);
        assert!((s.std[0] - 1.25f64.sqrt()).abs() < 1e-12);
    }
}
