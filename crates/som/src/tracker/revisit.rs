//! The two revisits of a step: members of the nodes that moved, then members of nodes that
//! did not move but lie near one that did.

use super::members::{round_down, Reassign, Scratch};
use super::{bound_slack, surely_greater, tri_slack, MqeTracker, SORT_AFTER_SCANS};
use crate::map::{squared_distance, Som};

/// Whether a moved node other than `a` (by position `mi` in the moved list) is at least as
/// near to `x` as `a` is at `d`, ties going to the lower index.
fn moved_take(som: &Som, s: &Scratch, mi: usize, a: usize, x: &[f64], d: f64) -> bool {
    let u = som.nodes();
    let row = &s.moved_to_node[mi * u..(mi + 1) * u];
    s.moved.iter().any(|m| {
        let j = m.node as usize;
        if j == a {
            return false;
        }
        let g = row[j].sqrt();
        if g > 2.0 * d + tri_slack(g, d) {
            return false;
        }
        let dj2 = squared_distance(som.node(j), x);
        if surely_greater(dj2, d) {
            return false;
        }
        let dj = dj2.sqrt();
        dj < d || (dj == d && j < a)
    })
}

impl MqeTracker {
    /// Examples whose BMU moved: new distance, and a new BMU if the bound no longer holds.
    #[inline(always)]
    pub(super) fn revisit_moved(&mut self, s: &mut Scratch) {
        let u = self.som.nodes();
        let n = self.som.dim();
        let (drift, anchor) = (self.drift.now(), self.drift.anchor());
        let mut fresh = std::mem::take(&mut s.fresh);
        for mi in 0..s.moved.len() {
            let a = s.moved[mi].node as usize;
            let wa = self.som.node(a);
            let mem = &mut self.members[a];
            // Every member's new distance first, in loops free of branches, so that the
            // sums of many members are under way at once and the roots vectorise.
            fresh.clear();
            fresh.extend(mem.x.chunks_exact(n).map(|xk| squared_distance(wa, xk)));
            for d in fresh.iter_mut() {
                *d = d.sqrt();
            }
            for (at, &d) in fresh.iter().enumerate() {
                let xk = mem.row(at, n);
                let lb = mem.bound(at, drift);
                if d < lb - bound_slack(drift, d) {
                    mem.dist[at] = d;
                    continue;
                }
                let row = &s.moved_to_node[mi * u..(mi + 1) * u];
                // No other node within twice `d` of the BMU: none can be nearer (Elkan).
                let gap = s.nearest_gap[mi];
                if 2.0 * d < gap - tri_slack(gap, d) {
                    mem.dist[at] = d;
                    mem.lower[at] = round_down((gap - d).max(lb) + anchor);
                    continue;
                }
                // The BMU came no farther: the nodes that did not move are where they were
                // when it beat them at the old distance, so only the other moved nodes can
                // take the example.
                if d <= mem.dist[at] && !moved_take(&self.som, s, mi, a, xk, d) {
                    mem.dist[at] = d;
                    continue;
                }
                let (mut best, mut best_d, mut second) = (a, d, f64::INFINITY);
                let limit = 2.0 * d + tri_slack(d, d);
                let mut consider = |c: usize| {
                    // A node clearly farther than the best and the second needs no exact distance.
                    let dc2 = squared_distance(self.som.node(c), xk);
                    if surely_greater(dc2, second.min(f64::MAX)) && surely_greater(dc2, best_d) {
                        return;
                    }
                    let dc = dc2.sqrt();
                    if dc < best_d || (dc == best_d && c < best) {
                        second = second.min(best_d);
                        best = c;
                        best_d = dc;
                    } else {
                        second = second.min(dc);
                    }
                };
                // The other nodes any member can reach, listed once per step: no member is
                // farther than the node's old radius plus its move, so nodes beyond twice
                // that are never scanned; only the nearest of them is kept, as the bound.
                if !s.candidates_ready[mi] {
                    let reach =
                        (self.node_radius[a] + s.moved[mi].displacement) * (1.0 + 1e-9) + 1e-12;
                    let cut = 2.0 * reach + tri_slack(reach, reach);
                    // Left out only if surely beyond `cut`; roots only for those kept.
                    let cut_sq = cut * cut * (1.0 + 1e-12);
                    let list = &mut s.candidates[mi];
                    list.clear();
                    let mut beyond = f64::INFINITY;
                    for (c, &g2) in row.iter().enumerate() {
                        if c == a {
                            continue;
                        }
                        if g2 > cut_sq {
                            beyond = beyond.min(g2);
                        } else {
                            list.push((g2.sqrt(), c as u32));
                        }
                    }
                    s.beyond[mi] = beyond.sqrt();
                    s.candidates_ready[mi] = true;
                }
                let mut unscanned = s.beyond[mi] - d;
                for &(g, c) in &s.candidates[mi] {
                    if g > limit {
                        unscanned = unscanned.min(g - d);
                    } else {
                        consider(c as usize);
                    }
                }
                second = second.min(unscanned.max(lb));
                if best == a {
                    mem.dist[at] = d;
                    mem.lower[at] = round_down(second + anchor);
                } else {
                    s.pending.push(Reassign {
                        example: mem.id[at],
                        to: best as u32,
                        dist: best_d,
                        lower: second + anchor,
                    });
                }
            }
        }
        s.fresh = fresh;
    }

    /// Examples of nodes that did not move: only a moved node can have taken them.
    #[inline(always)]
    pub(super) fn revisit_unmoved(&mut self, s: &mut Scratch) {
        let u = self.som.nodes();
        let n = self.som.dim();
        let (drift, anchor) = (self.drift.now(), self.drift.anchor());
        for b in 0..u {
            if s.is_moved[b] || self.members[b].is_empty() {
                continue;
            }
            let nearest_moved = s.nearest_moved[b].sqrt();
            let r = self.node_radius[b];
            if nearest_moved > 2.0 * r + tri_slack(nearest_moved, r) {
                continue;
            }
            // No member is farther than `r`: a moved node that none can reach is left out.
            s.near.clear();
            for (mi, m) in s.moved.iter().enumerate() {
                let g = s.moved_to_node[mi * u + b].sqrt();
                if g <= 2.0 * r + tri_slack(g, r) {
                    s.near.push((g, m.node));
                }
            }
            // Sorting pays only for a node scanned several times before it changes again.
            if !self.sorted[b] {
                self.unsorted_scans[b] += 1;
            }
            if !self.sorted[b] && self.unsorted_scans[b] >= SORT_AFTER_SCANS {
                self.members[b].sort_farthest_first(n, &mut self.slot, &mut s.order, &mut s.spare);
                self.sorted[b] = true;
            }
            let sorted = self.sorted[b];
            let mem = &self.members[b];
            for at in 0..mem.len() {
                let d = mem.dist[at];
                if nearest_moved > 2.0 * d + tri_slack(nearest_moved, d) {
                    // Sorted farthest first: no later member can be taken either.
                    if sorted {
                        break;
                    }
                    continue;
                }
                let lb = mem.bound(at, drift);
                if d < lb - bound_slack(drift, d) {
                    continue;
                }
                let xk = mem.row(at, n);
                let (mut best, mut best_d, mut second) = (b, d, f64::INFINITY);
                for &(g, j) in &s.near {
                    if g > 2.0 * d + tri_slack(g, d) {
                        continue;
                    }
                    let j = j as usize;
                    // Only a node as near as the BMU matters; the others' exact distances cannot
                    // change the result (if another node takes the example, `d` bounds them).
                    let dj2 = squared_distance(self.som.node(j), xk);
                    if surely_greater(dj2, d) {
                        continue;
                    }
                    let dj = dj2.sqrt();
                    if dj < best_d || (dj == best_d && j < best) {
                        second = second.min(best_d);
                        best = j;
                        best_d = dj;
                    } else {
                        second = second.min(dj);
                    }
                }
                if best != b {
                    s.pending.push(Reassign {
                        example: mem.id[at],
                        to: best as u32,
                        dist: best_d,
                        lower: second.min(lb) + anchor,
                    });
                }
            }
        }
    }
}
