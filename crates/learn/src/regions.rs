//! Where teaching is inconsistent: for each sensor node, how widely the actions of its
//! examples spread.
//!
//! A coherent teacher does the same thing for the same sensor evidence, so the examples that
//! share a sensor BMU should share an action. The spread is the root-mean-square distance of
//! those examples' actions from their mean, in Khepera units.

use serde::{Deserialize, Serialize};

use crate::learner::Learner;

/// The incoherence of one sensor node.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Region {
    /// Sensor node.
    pub node: usize,
    /// Examples whose sensor BMU it is.
    pub examples: usize,
    /// Their mean action (one value per action dimension).
    pub mean_action: Vec<f64>,
    /// RMS distance of their actions from the mean, in the actions' units.
    pub spread: f64,
    /// Indices of the node's examples (order of arrival, from 0).
    pub members: Vec<usize>,
}

/// Per-node action statistics gathered row by row in two passes over the examples — first
/// [`RegionStats::count`] for every example, then [`RegionStats::deviate`] for every example
/// — so that a data set too large to hold in memory can be summarized as it streams past.
#[derive(Debug, Clone)]
pub struct RegionStats {
    dim: usize,
    keep: usize,
    examples: Vec<usize>,
    sum: Vec<f64>,
    squares: Vec<f64>,
    members: Vec<Vec<usize>>,
}

impl RegionStats {
    /// Statistics for `nodes` nodes and `dim`-dimensional actions, keeping the first `keep`
    /// member indices of each node.
    pub fn new(nodes: usize, dim: usize, keep: usize) -> Self {
        Self {
            dim,
            keep,
            examples: vec![0; nodes],
            sum: vec![0.0; nodes * dim],
            squares: vec![0.0; nodes],
            members: vec![Vec::new(); nodes],
        }
    }

    /// First pass: example `k` with sensor node `node` and `action`.
    pub fn count(&mut self, node: usize, k: usize, action: &[f64]) {
        self.examples[node] += 1;
        self.sum[node * self.dim..(node + 1) * self.dim]
            .iter_mut()
            .zip(action)
            .for_each(|(s, v)| *s += v);
        if self.members[node].len() < self.keep {
            self.members[node].push(k);
        }
    }

    /// The mean action of `node`'s examples so far (zeros for none).
    pub fn mean(&self, node: usize) -> Vec<f64> {
        let n = self.examples[node].max(1) as f64;
        self.sum[node * self.dim..(node + 1) * self.dim]
            .iter()
            .map(|s| s / n)
            .collect()
    }

    /// Second pass, after every example was counted: an example's squared distance from
    /// its node's mean action. `means` is [`RegionStats::means`].
    pub fn deviate(&mut self, node: usize, action: &[f64], means: &[f64]) {
        let m = &means[node * self.dim..(node + 1) * self.dim];
        self.squares[node] += action
            .iter()
            .zip(m)
            .map(|(v, m)| (v - m).powi(2))
            .sum::<f64>();
    }

    /// Every node's mean action, row-major, for [`RegionStats::deviate`].
    pub fn means(&self) -> Vec<f64> {
        (0..self.examples.len())
            .flat_map(|b| self.mean(b))
            .collect()
    }

    /// For every node with at least one example, the spread of its examples' actions,
    /// widest first (ties by node).
    pub fn finish(self) -> Vec<Region> {
        let means = self.means();
        let dim = self.dim;
        let mut out: Vec<Region> = self
            .members
            .into_iter()
            .enumerate()
            .filter(|&(node, _)| self.examples[node] > 0)
            .map(|(node, members)| Region {
                node,
                examples: self.examples[node],
                mean_action: means[node * dim..(node + 1) * dim].to_vec(),
                spread: (self.squares[node] / self.examples[node] as f64).sqrt(),
                members,
            })
            .collect();
        out.sort_by(|a, b| b.spread.total_cmp(&a.spread).then(a.node.cmp(&b.node)));
        out
    }
}

/// For every sensor node with at least one example, the spread of its examples' actions,
/// widest first (ties by node). `bmus[k]` is example k's sensor node and `actions` holds the
/// examples' actions row-major, `dim` values each.
fn regions_of(nodes: usize, bmus: &[u32], actions: &[f64], dim: usize) -> Vec<Region> {
    let mut stats = RegionStats::new(nodes, dim, usize::MAX);
    let row = |k: usize| &actions[k * dim..(k + 1) * dim];
    for (k, &b) in bmus.iter().enumerate() {
        stats.count(b as usize, k, row(k));
    }
    let means = stats.means();
    for (k, &b) in bmus.iter().enumerate() {
        stats.deviate(b as usize, row(k), &means);
    }
    stats.finish()
}

/// The regions of a learner, actions in Khepera units.
pub fn regions(learner: &Learner) -> Vec<Region> {
    let actions: Vec<f64> = (0..learner.len())
        .flat_map(|k| {
            let a = learner.action_of(k);
            [a.left, a.right]
        })
        .collect();
    regions_of(
        learner.sensor_map().som().nodes(),
        learner.sensor_map().bmus(),
        &actions,
        2,
    )
}
