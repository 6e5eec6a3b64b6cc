//! Where teaching is inconsistent: for each sensor node, how widely the actions of its
//! examples spread.
//!
//! A coherent teacher does the same thing for the same sensor evidence, so the examples that
//! share a sensor BMU should share an action. The spread is the root-mean-square distance of
//! those examples' actions from their mean, in Khepera units.

use serde::{Deserialize, Serialize};

use crate::learner::{Action, Learner};

/// The incoherence of one sensor node.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Region {
    /// Sensor node.
    pub node: usize,
    /// Examples whose sensor BMU it is.
    pub examples: usize,
    /// Their mean action.
    pub mean_action: Action,
    /// RMS distance of their actions from the mean, Khepera units.
    pub spread: f64,
    /// Indices of the node's examples (order of arrival, from 0).
    pub members: Vec<usize>,
}

/// Every sensor node with at least one example, widest spread first (ties by node).
pub fn regions(learner: &Learner) -> Vec<Region> {
    let map = learner.sensor_map();
    let mut out: Vec<Region> = (0..map.som().nodes())
        .filter(|&i| !map.members(i).is_empty())
        .map(|i| {
            let mut members: Vec<usize> = map.members(i).iter().map(|&k| k as usize).collect();
            members.sort_unstable();
            let n = members.len() as f64;
            let (sl, sr) = members.iter().fold((0.0, 0.0), |(l, r), &k| {
                let a = learner.action_of(k);
                (l + a.left, r + a.right)
            });
            let mean = Action {
                left: sl / n,
                right: sr / n,
            };
            let var = members
                .iter()
                .map(|&k| {
                    let a = learner.action_of(k);
                    (a.left - mean.left).powi(2) + (a.right - mean.right).powi(2)
                })
                .sum::<f64>()
                / n;
            Region {
                node: i,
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
