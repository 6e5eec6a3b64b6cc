//! The self-organizing map itself: weights, best-matching units, online updates, and the map
//! quality measures (quantization and topographic error, U-matrix).

use rand::rngs::SmallRng;
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};

use crate::columns::{Columns, Subset};
use crate::config::{SomConfig, SomParams};
use crate::error::SomError;
use crate::grid::Grid;

/// Euclidean (not squared) distance, the `‖m_i − a_k‖` of eq. 2. Every distance in the crate
/// goes through this one function, so that the incremental and naive trackers break ties on
/// bit-identical values.
#[inline]
pub fn distance(a: &[f64], b: &[f64]) -> f64 {
    squared_distance(a, b).sqrt()
}

/// Squared Euclidean distance: a cheap pre-test before [`distance`] is needed exactly.
///
/// The squares are added one after another from the first dimension (what
/// `iter().sum()` does), four to a loop turn so that the loop's own overhead is shared.
#[inline]
pub fn squared_distance(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (mut qa, mut qb) = (a[..n].chunks_exact(4), b[..n].chunks_exact(4));
    // `-0.0`, as `iter().sum()` starts since Rust 1.83, so that even an empty sum agrees.
    let mut sum = -0.0;
    for (x, y) in (&mut qa).zip(&mut qb) {
        sum += (x[0] - y[0]) * (x[0] - y[0]);
        sum += (x[1] - y[1]) * (x[1] - y[1]);
        sum += (x[2] - y[2]) * (x[2] - y[2]);
        sum += (x[3] - y[3]) * (x[3] - y[3]);
    }
    for (x, y) in qa.remainder().iter().zip(qb.remainder()) {
        sum += (x - y) * (x - y);
    }
    sum
}

/// An online SOM over `dim`-dimensional data.
///
/// Initialisation is zero knowledge: before any example, every node sits near the centre of
/// the unit cube (inputs are expected scaled to [0, 1]), spread by a seeded uniform
/// perturbation of ±`init_spread` that breaks the symmetry between nodes. Nothing about the
/// data is assumed; the first examples pull the winner and its neighbourhood out to them.
#[derive(Debug, Clone, PartialEq)]
pub struct Som {
    config: SomConfig,
    grid: Grid,
    dim: usize,
    weights: Vec<f64>,
    /// The weights again, by dimension, for the searches that vectorise across nodes.
    columns: Columns,
    steps: u64,
}

/// A node moved by one update: its index and how far it moved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Moved {
    /// Node index.
    pub node: u32,
    /// Distance moved in data units.
    pub displacement: f64,
}

#[derive(Serialize, Deserialize)]
struct WeightsFile {
    params: SomParams,
    dim: usize,
    steps: u64,
    weights: Vec<Vec<f64>>,
}

impl Som {
    /// A fresh map for `dim`-dimensional data.
    pub fn new(config: SomConfig, dim: usize) -> Result<Self, SomError> {
        if dim == 0 {
            return Err(SomError::ZeroDimension);
        }
        let p = config.params();
        let grid = Grid::new(p.width, p.height, p.topology);
        let mut rng = SmallRng::seed_from_u64(p.seed);
        let weights = (0..grid.len() * dim)
            .map(|_| 0.5 + p.init_spread * (2.0 * rng.random::<f64>() - 1.0))
            .collect();
        let mut som = Self {
            config,
            grid,
            dim,
            weights,
            columns: Columns::default(),
            steps: 0,
        };
        som.rebuild_columns();
        Ok(som)
    }

    fn rebuild_columns(&mut self) {
        self.columns = Columns::of(&self.weights, self.dim);
    }

    /// Writes `‖m_i − x‖²` for the nodes `start..start + out.len()` into `out`
    /// ([`Columns::squared_into`]).
    #[inline]
    pub(crate) fn squared_into(&self, x: &[f64], start: usize, out: &mut [f64]) {
        self.columns.squared_into(x, start, out);
    }

    /// Calls `f(i, ‖m_i − x‖²)` for every node i in order ([`Columns::each_squared`]).
    #[inline]
    pub(crate) fn each_squared(&self, x: &[f64], f: impl FnMut(usize, f64)) {
        self.columns.each_squared(x, f);
    }

    /// The nodes `nodes` (in that order) as a map of their own to search: [`Subset::bmu`]
    /// gives the position in `nodes` of the first at the least [`distance`], bit for bit the
    /// distances [`Som::bmu`] compares. Indices past the map's last node are left out.
    pub fn subset(&self, nodes: &[usize]) -> Subset {
        let weights: Vec<f64> = nodes
            .iter()
            .filter(|&&i| i < self.nodes())
            .flat_map(|&i| self.node(i).iter().copied())
            .collect();
        Subset {
            columns: Columns::of(&weights, self.dim),
        }
    }

    /// Data dimension n.
    pub fn dim(&self) -> usize {
        self.dim
    }
    /// Number of nodes u.
    pub fn nodes(&self) -> usize {
        self.grid.len()
    }
    /// The lattice.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }
    /// Examples trained on so far (the schedules' t).
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// The parameters.
    pub fn config(&self) -> &SomConfig {
        &self.config
    }
    /// Weights of node `i`.
    pub fn node(&self, i: usize) -> &[f64] {
        &self.weights[i * self.dim..(i + 1) * self.dim]
    }

    /// Checks that `x` has the map's dimension and only finite values.
    pub fn check(&self, x: &[f64]) -> Result<(), SomError> {
        if x.len() != self.dim {
            return Err(SomError::Dimension {
                got: x.len(),
                expected: self.dim,
            });
        }
        match x.iter().position(|v| !v.is_finite()) {
            Some(index) => Err(SomError::NotFinite {
                index,
                value: x[index],
            }),
            None => Ok(()),
        }
    }

    /// The best-matching unit of `x` and its distance; ties go to the lowest node index.
    ///
    /// Exactly the first node at the least [`distance`], found without a root per node: per
    /// 64 nodes the least squared distance is a plain minimum, and only its root is compared
    /// (`sqrt` is monotonic); a later group of nodes wins only with a strictly smaller root.
    pub fn bmu(&self, x: &[f64]) -> (usize, f64) {
        self.columns.bmu(x)
    }

    /// The best and second-best units of `x` with their distances (the second is
    /// `(usize::MAX, ∞)` on a one-node map); roots only where they can matter, as in
    /// [`Som::bmu`].
    pub fn best_two(&self, x: &[f64]) -> ((usize, f64), (usize, f64)) {
        let mut best = (0, f64::INFINITY);
        let mut second = (usize::MAX, f64::INFINITY);
        let (mut best_sq, mut second_sq) = (f64::INFINITY, f64::INFINITY);
        self.each_squared(x, |i, sq| {
            if sq >= second_sq {
                return;
            }
            let d = sq.sqrt();
            if d < best.1 {
                second = best;
                second_sq = best_sq;
                best = (i, d);
                best_sq = sq;
            } else if d < second.1 {
                second = (i, d);
                second_sq = sq;
            }
        });
        (best, second)
    }

    /// One online update towards `x`: finds the winner, moves it and its neighbourhood, and
    /// records every node that moved in `moved` (cleared first). Returns the winner.
    pub fn train(&mut self, x: &[f64], moved: &mut Vec<Moved>) -> Result<usize, SomError> {
        self.check(x)?;
        moved.clear();
        let p = self.config.params();
        let alpha = p.learning_rate.at(self.steps);
        let sigma = p.radius.at(self.steps);
        let kernel = p.kernel;
        let (winner, _) = self.bmu(x);
        // Nodes surely beyond the kernel's reach have weight 0: no root needed to know it.
        let reach = kernel.reach(sigma);
        let beyond = reach * reach * (1.0 + 1e-12);
        for j in 0..self.grid.len() {
            let g2 = self.grid.squared_distance(winner, j);
            if g2 > beyond {
                continue;
            }
            let h = kernel.weight(g2.sqrt(), sigma);
            if h <= 0.0 {
                continue;
            }
            let rate = alpha * h;
            let w = &mut self.weights[j * self.dim..(j + 1) * self.dim];
            let mut step2 = 0.0;
            for (d, (wi, xi)) in w.iter_mut().zip(x).enumerate() {
                let before = *wi;
                *wi += rate * (xi - *wi);
                step2 += (*wi - before) * (*wi - before);
                self.columns.set(j, d, *wi);
            }
            if step2 > 0.0 {
                moved.push(Moved {
                    node: j as u32,
                    displacement: step2.sqrt(),
                });
            }
        }
        self.steps += 1;
        Ok(winner)
    }

    /// Mean distance of the rows of `data` (row-major, `dim` per row) to their BMUs — the
    /// textbook quantization error, averaged over examples. (The coherence measure, eq. 2,
    /// divides by the number of nodes instead; see [`crate::MqeTracker`].)
    pub fn quantization_error(&self, data: &[f64]) -> f64 {
        let rows = data.len() / self.dim;
        if rows == 0 {
            return 0.0;
        }
        data.chunks_exact(self.dim)
            .map(|x| self.bmu(x).1)
            .sum::<f64>()
            / rows as f64
    }

    /// Fraction of rows whose best and second-best units are not lattice neighbours.
    pub fn topographic_error(&self, data: &[f64]) -> f64 {
        let rows = data.len() / self.dim;
        if rows == 0 || self.nodes() < 2 {
            return 0.0;
        }
        let bad = data
            .chunks_exact(self.dim)
            .filter(|x| {
                let ((a, _), (b, _)) = self.best_two(x);
                !self.grid.adjacent(a, b)
            })
            .count();
        bad as f64 / rows as f64
    }

    /// For each node, the mean distance of its weights to its lattice neighbours' (the
    /// U-matrix heights: high values mark cluster borders).
    pub fn u_matrix(&self) -> Vec<f64> {
        (0..self.nodes())
            .map(|i| {
                let (sum, count) = (0..self.nodes())
                    .filter(|&j| self.grid.adjacent(i, j))
                    .fold((0.0, 0usize), |(s, c), j| {
                        (s + distance(self.node(i), self.node(j)), c + 1)
                    });
                if count == 0 {
                    0.0
                } else {
                    sum / count as f64
                }
            })
            .collect()
    }

    /// The map as JSON: parameters, dimension, steps and weights, so that training can be
    /// resumed exactly where it stopped.
    pub fn to_json(&self) -> String {
        let file = WeightsFile {
            params: self.config.params().clone(),
            dim: self.dim,
            steps: self.steps,
            weights: self
                .weights
                .chunks_exact(self.dim)
                .map(<[f64]>::to_vec)
                .collect(),
        };
        serde_json::to_string_pretty(&file).unwrap_or_default()
    }

    /// A map from [`Som::to_json`] output.
    pub fn from_json(text: &str) -> Result<Self, SomError> {
        let file: WeightsFile =
            serde_json::from_str(text).map_err(|e| SomError::Weights(e.to_string()))?;
        let config = file.params.validate()?;
        let mut som = Som::new(config, file.dim)?;
        if file.weights.len() != som.nodes() {
            return Err(SomError::Weights(format!(
                "{} weight vectors for a map of {} nodes",
                file.weights.len(),
                som.nodes()
            )));
        }
        for (i, w) in file.weights.iter().enumerate() {
            if w.len() != file.dim {
                return Err(SomError::Weights(format!(
                    "node {i} has {} weights, expected {}",
                    w.len(),
                    file.dim
                )));
            }
            if w.iter().any(|v| !v.is_finite()) {
                return Err(SomError::Weights(format!(
                    "node {i} has a weight that is not finite"
                )));
            }
            som.weights[i * file.dim..(i + 1) * file.dim].copy_from_slice(w);
        }
        som.steps = file.steps;
        som.rebuild_columns();
        Ok(som)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn som(w: usize, h: usize, dim: usize) -> Som {
        Som::new(SomParams::with_grid(w, h).validate().unwrap(), dim).unwrap()
    }

    #[test]
    fn training_pulls_the_winner_towards_the_example() {
        let mut s = som(3, 3, 2);
        let x = [1.0, 0.0];
        let (w, d0) = s.bmu(&x);
        let mut moved = Vec::new();
        assert_eq!(s.train(&x, &mut moved).unwrap(), w);
        assert!(distance(s.node(w), &x) < d0);
        assert!(moved.iter().any(|m| m.node as usize == w));
        assert_eq!(s.steps(), 1);
    }

    #[test]
    fn bad_examples_are_typed_errors() {
        let mut s = som(2, 2, 3);
        let mut moved = Vec::new();
        assert_eq!(
            s.train(&[1.0], &mut moved),
            Err(SomError::Dimension {
                got: 1,
                expected: 3
            })
        );
        assert!(matches!(
            s.train(&[0.0, f64::NAN, 0.0], &mut moved),
            Err(SomError::NotFinite { index: 1, .. })
        ));
        assert_eq!(s.steps(), 0);
    }

    #[test]
    fn json_round_trip_resumes_identically() {
        let mut a = som(4, 3, 2);
        let mut moved = Vec::new();
        for i in 0..20 {
            a.train(&[i as f64 / 20.0, 0.3], &mut moved).unwrap();
        }
        let mut b = Som::from_json(&a.to_json()).unwrap();
        assert_eq!(a, b);
        a.train(&[0.9, 0.9], &mut moved).unwrap();
        b.train(&[0.9, 0.9], &mut moved).unwrap();
        assert_eq!(a, b);
        assert!(Som::from_json("{}").is_err());
    }

    #[test]
    fn distances_by_column_equal_the_row_by_row_ones_bit_for_bit() {
        let mut s = som(9, 8, 5);
        let mut moved = Vec::new();
        let check = |s: &Som| {
            for k in 0..40 {
                let x: Vec<f64> = (0..5)
                    .map(|d| ((k * 7 + d * 3) % 11) as f64 / 10.0)
                    .collect();
                let mut seen = 0;
                s.each_squared(&x, |i, sq| {
                    assert_eq!(sq.to_bits(), squared_distance(s.node(i), &x).to_bits());
                    assert_eq!(i, seen);
                    seen += 1;
                });
                assert_eq!(seen, s.nodes());
                // The BMU is the first node at the least root, as a plain scan finds it.
                let plain = (0..s.nodes())
                    .map(|i| (i, distance(s.node(i), &x)))
                    .fold((0, f64::INFINITY), |b, c| if c.1 < b.1 { c } else { b });
                assert_eq!(s.bmu(&x), plain);
            }
        };
        check(&s);
        for k in 0..30 {
            s.train(
                &[(k % 5) as f64 / 4.0, 0.2, 0.9, 0.5, (k % 3) as f64 / 2.0],
                &mut moved,
            )
            .unwrap();
        }
        check(&s);
        check(&Som::from_json(&s.to_json()).unwrap());
    }

    #[test]
    fn squared_distance_adds_in_order_like_a_plain_sum() {
        let mut rng = SmallRng::seed_from_u64(9);
        for n in 0..=13 {
            for _ in 0..50 {
                let a: Vec<f64> = (0..n).map(|_| rng.random::<f64>() * 3.0 - 1.0).collect();
                let b: Vec<f64> = (0..n).map(|_| rng.random::<f64>()).collect();
                let plain: f64 = a.iter().zip(&b).map(|(x, y)| (x - y) * (x - y)).sum();
                assert_eq!(squared_distance(&a, &b).to_bits(), plain.to_bits(), "{n}");
                assert_eq!(distance(&a, &b).to_bits(), plain.sqrt().to_bits());
            }
        }
    }

    #[test]
    fn quantization_error_is_the_mean_distance_to_the_bmu() {
        let s = som(1, 1, 1);
        let w = s.node(0)[0];
        let data = [w + 0.1, w - 0.3];
        assert!((s.quantization_error(&data) - 0.2).abs() < 1e-12);
        assert_eq!(s.quantization_error(&[]), 0.0);
    }

    #[test]
    fn topographic_error_is_zero_for_an_ordered_line() {
        let mut s = som(10, 1, 1);
        let mut moved = Vec::new();
        for k in 0..2000 {
            s.train(&[((k * 37) % 100) as f64 / 100.0], &mut moved)
                .unwrap();
        }
        let data: Vec<f64> = (0..100).map(|i| i as f64 / 100.0).collect();
        assert!(s.topographic_error(&data) < 0.1);
        assert!(s.u_matrix().iter().all(|v| v.is_finite()));
    }
}
