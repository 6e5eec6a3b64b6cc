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

/// For every sensor node with at least one example, the spread of its examples' actions,
/// widest first (ties by node). `bmus[k]` is example k's sensor node and `actions` holds the
/// examples' actions row-major, `dim` values each.
pub fn regions_of(nodes: usize, bmus: &[u32], actions: &[f64], dim: usize) -> Vec<Region> {
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); nodes];
    for (k, &b) in bmus.iter().enumerate() {
        members[b as usize].push(k);
    }
    let row = |k: usize| &actions[k * dim..(k + 1) * dim];
    let mut out: Vec<Region> = members
        .into_iter()
        .enumerate()
        .filter(|(_, m)| !m.is_empty())
        .map(|(node, members)| {
            let n = members.len() as f64;
            let mut mean = vec![0.0; dim];
            for &k in &members {
                mean.iter_mut().zip(row(k)).for_each(|(m, v)| *m += v / n);
            }
            let var = members
                .iter()
                .map(|&k| {
                    row(k)
                        .iter()
                        .zip(&mean)
                        .map(|(v, m)| (v - m).powi(2))
                        .sum::<f64>()
                })
                .sum::<f64>()
                / n;
            Region {
                node,
                examples: members.len(),
                mean_action: mean,
                spread: var.sqrt(),
                members,
            }
        })
        .collect();
    out.sort_by(|a, b| b.spread.total_cmp(&a.spread).then(a.node.cmp(&b.node)));
    out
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
