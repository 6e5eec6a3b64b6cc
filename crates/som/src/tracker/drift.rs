//! How loose the stored lower bounds may have become: a bound set earlier still holds once
//! lowered by the farthest any node has moved since.
//!
//! The farthest any node moved since a time t₀ is at most the sum, over the epochs from t₀'s
//! on, of each epoch's largest single-node movement. One running sum of every step's largest
//! move (Hamerly's bound) counts a different node each step; here a node that wins once in
//! an epoch counts once, so at the schedule's floor, where one node moves per step, bounds
//! loosen about `u` times more slowly. A bound is stored plus the sum of the epochs before
//! its own ([`Drift::anchor`]) and read minus the sum up to now, the current epoch included
//! ([`Drift::now`]).

use crate::map::Moved;

/// The running sums of node movement.
#[derive(Debug, Clone)]
pub(super) struct Drift {
    /// Sum of the largest node movement of each finished epoch.
    base: f64,
    /// Each node's movement in the current epoch.
    moved: Vec<f64>,
    /// The largest entry of `moved`.
    max: f64,
    /// Steps taken in the current epoch.
    steps: usize,
    /// Steps per epoch.
    length: usize,
}

/// Inflates a running sum so that its own rounding can only make bounds looser.
#[inline]
fn add_up(sum: f64, value: f64) -> f64 {
    sum + value * (1.0 + 1e-9) + sum * 1e-15
}

impl Drift {
    /// Epochs of `nodes` steps: at the floor of the schedule about every node wins once per
    /// epoch, so an epoch's largest movement stays near one step's move; shorter epochs
    /// would add a maximum per few steps, longer ones let a frequent winner's total grow.
    pub(super) fn new(nodes: usize) -> Self {
        Self {
            base: 0.0,
            moved: vec![0.0; nodes],
            max: 0.0,
            steps: 0,
            length: nodes.max(1),
        }
    }

    /// Counts one step's movement.
    pub(super) fn step(&mut self, moved: &[Moved]) {
        if self.steps == self.length {
            self.base = add_up(self.base, self.max);
            self.moved.fill(0.0);
            self.max = 0.0;
            self.steps = 0;
        }
        self.steps += 1;
        for m in moved {
            let total = &mut self.moved[m.node as usize];
            *total = add_up(*total, m.displacement);
            self.max = self.max.max(*total);
        }
    }

    /// What a bound set now is stored plus.
    #[inline]
    pub(super) fn anchor(&self) -> f64 {
        self.base
    }

    /// What a stored bound is read minus.
    #[inline]
    pub(super) fn now(&self) -> f64 {
        self.base + self.max
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A seeded stream in [0, 1).
    fn uniform(seed: u64) -> impl FnMut() -> f64 {
        let mut s = seed.wrapping_mul(6364136223846793005) | 1;
        move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// For every pair of times t₀ < t, a bound stored at t₀ and read at t is lowered by at
    /// least the farthest any single node travelled in between, whatever moved.
    #[test]
    fn reading_lowers_a_bound_by_at_least_any_node_s_travel_since() {
        for (nodes, seed) in [(1, 1), (3, 2), (7, 3), (16, 4)] {
            let mut next = uniform(seed);
            let mut drift = Drift::new(nodes);
            // Each node's total travel, and the anchors, after every step.
            let mut travel = vec![vec![0.0f64; nodes]];
            let mut anchors = vec![drift.anchor()];
            let mut nows = vec![drift.now()];
            for _ in 0..120 {
                let mut moved = Vec::new();
                for j in 0..nodes {
                    if next() < 0.4 {
                        let scale = if next() < 0.2 { 10.0 } else { 0.01 };
                        moved.push(Moved {
                            node: j as u32,
                            displacement: next() * scale,
                        });
                    }
                }
                drift.step(&moved);
                let mut t = travel[travel.len() - 1].clone();
                for m in &moved {
                    t[m.node as usize] += m.displacement;
                }
                travel.push(t);
                anchors.push(drift.anchor());
                nows.push(drift.now());
            }
            for t0 in 0..travel.len() {
                for t in t0..travel.len() {
                    let farthest = (0..nodes)
                        .map(|j| travel[t][j] - travel[t0][j])
                        .fold(0.0, f64::max);
                    assert!(
                        nows[t] - anchors[t0] >= farthest,
                        "{nodes} nodes, t0 {t0}, t {t}: {} < {farthest}",
                        nows[t] - anchors[t0]
                    );
                }
            }
        }
    }

    /// A node that moves once per epoch counts once per epoch, not once per step.
    #[test]
    fn one_winner_per_step_loosens_bounds_by_about_one_move_per_epoch() {
        let nodes = 10;
        let mut drift = Drift::new(nodes);
        for step in 0..100 {
            drift.step(&[Moved {
                node: (step % nodes) as u32,
                displacement: 1.0,
            }]);
        }
        // Ten epochs of one unit each, where a running sum of every step's move gives 100.
        assert!(drift.now() < 10.0 + 1e-6, "{}", drift.now());
        assert!(drift.now() >= 10.0);
    }
}
