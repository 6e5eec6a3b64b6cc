//! Storage of the tracker: each node's members as parallel columns, and the per-step
//! working memory.

use crate::map::Moved;

/// The examples whose BMU a node is, as parallel columns in one order.
///
/// The lower bounds are stored as `f32` rounded *down* (towards −∞): a bound that is lower
/// than the true one is still a bound, and only sends an example to the exact check a little
/// sooner. The loss is below one `f32` unit in the last place of the stored value (a relative
/// 2⁻²⁴ ≈ 6e-8 of `bound + drift`); distances, which enter the MQE, stay `f64`.
#[derive(Debug, Clone, Default)]
pub(super) struct Members {
    /// Example indices.
    pub(super) id: Vec<u32>,
    /// Distance to the node.
    pub(super) dist: Vec<f64>,
    /// Lower bound on the distance to any other node, plus the drift at the time it was set,
    /// rounded down.
    pub(super) lower: Vec<f32>,
    /// Values, `dim` per member.
    pub(super) x: Vec<f64>,
}

/// `v` as the largest `f32` not above it (NaN stays NaN, and fails every bound test).
#[inline]
pub(super) fn round_down(v: f64) -> f32 {
    let f = v as f32;
    if f as f64 <= v || f.is_nan() {
        return f;
    }
    // The next `f32` below `f` (`f32::next_down`, spelt out for the crate's MSRV 1.85).
    if f == 0.0 {
        -f32::from_bits(1)
    } else if f > 0.0 {
        f32::from_bits(f.to_bits() - 1)
    } else {
        f32::from_bits(f.to_bits() + 1)
    }
}

/// Makes room for `extra` more items, growing by an eighth rather than doubling: the lists
/// together hold every example, so doubling would leave up to the data's own size unused.
#[inline]
pub(super) fn grow<T>(v: &mut Vec<T>, extra: usize) {
    if v.len() + extra > v.capacity() {
        v.reserve_exact(extra.max(v.len() / 8).max(4 * extra));
    }
}

impl Members {
    pub(super) fn len(&self) -> usize {
        self.id.len()
    }
    pub(super) fn is_empty(&self) -> bool {
        self.id.is_empty()
    }
    pub(super) fn row(&self, at: usize, n: usize) -> &[f64] {
        &self.x[at * n..(at + 1) * n]
    }
    /// The bound of member `at` under the current `drift`.
    #[inline]
    pub(super) fn bound(&self, at: usize, drift: f64) -> f64 {
        f64::from(self.lower[at]) - drift
    }
    pub(super) fn push(&mut self, id: u32, dist: f64, lower: f64, x: &[f64]) {
        grow(&mut self.id, 1);
        grow(&mut self.dist, 1);
        grow(&mut self.lower, 1);
        grow(&mut self.x, x.len());
        self.id.push(id);
        self.dist.push(dist);
        self.lower.push(round_down(lower));
        self.x.extend_from_slice(x);
    }
    /// Bytes held, by capacity, beyond the values themselves.
    pub(super) fn overhead_bytes(&self) -> usize {
        self.id.capacity() * 4
            + self.dist.capacity() * 8
            + self.lower.capacity() * 4
            + (self.x.capacity() - self.x.len()) * 8
            + 4 * std::mem::size_of::<Vec<u8>>()
    }
    /// Removes the member at `at`, moving the last one into its place; returns that one's id.
    pub(super) fn swap_remove(&mut self, at: usize, n: usize) -> Option<u32> {
        let last = self.len() - 1;
        self.id.swap_remove(at);
        self.dist.swap_remove(at);
        self.lower.swap_remove(at);
        if at != last {
            self.x.copy_within(last * n..(last + 1) * n, at * n);
        }
        self.x.truncate(last * n);
        self.id.get(at).copied()
    }
    /// Orders the members farthest first (ties by id) and records their new positions.
    /// `order` and `spare` are working memory, so sorting allocates nothing once warm.
    pub(super) fn sort_farthest_first(
        &mut self,
        n: usize,
        slot: &mut [u32],
        order: &mut Vec<(u64, u32, u32)>,
        spare: &mut Members,
    ) {
        // Distances are ≥ 0, where the bit patterns order as the values: sorting the
        // complemented bits ascending puts the farthest first, and the id breaks ties.
        let key = |i: usize| (!self.dist[i].to_bits(), self.id[i]);
        // Keys are unique, so a list already in order is the sorted one: nothing moves.
        if (1..self.len()).all(|i| key(i - 1) < key(i)) {
            return;
        }
        order.clear();
        order.extend((0..self.len()).map(|i| {
            let (far, id) = key(i);
            (far, id, i as u32)
        }));
        order.sort_unstable();
        spare.id.clear();
        spare.dist.clear();
        spare.lower.clear();
        spare.x.clear();
        spare.x.reserve_exact(self.x.len());
        for &(_, id, i) in order.iter() {
            let i = i as usize;
            slot[id as usize] = spare.id.len() as u32;
            spare.id.push(id);
            spare.dist.push(self.dist[i]);
            spare.lower.push(self.lower[i]);
            spare.x.extend_from_slice(self.row(i, n));
        }
        std::mem::swap(self, spare);
    }
}

/// Per-step working memory, kept to avoid allocating on every example.
#[derive(Debug, Clone, Default)]
pub(super) struct Scratch {
    pub(super) moved: Vec<Moved>,
    /// Weights at the last refresh, for batches.
    pub(super) snapshot: Vec<f64>,
    pub(super) is_moved: Vec<bool>,
    /// `moved × nodes` squared distances from each moved node's new weights to every node.
    pub(super) moved_to_node: Vec<f64>,
    /// For the unmoved node being scanned, the moved nodes near enough to take a member,
    /// with their distances.
    pub(super) near: Vec<(f64, u32)>,
    /// For moved node `i` (by position in `moved`), the other nodes its members can reach,
    /// with their distances, built on demand.
    pub(super) candidates: Vec<Vec<(f64, u32)>>,
    /// For moved node `i`, the distance to its nearest other node.
    pub(super) nearest_gap: Vec<f64>,
    /// For each node, the squared distance to the nearest moved node (0 if it moved).
    pub(super) nearest_moved: Vec<f64>,
    /// For moved node `i`, the distance to the nearest node left out of `candidates[i]`.
    pub(super) beyond: Vec<f64>,
    pub(super) candidates_ready: Vec<bool>,
    pub(super) pending: Vec<Reassign>,
    /// The new distances of one moved node's members.
    pub(super) fresh: Vec<f64>,
    /// One example's values, while it moves between two nodes' lists.
    pub(super) row: Vec<f64>,
    pub(super) dirty: Vec<bool>,
    pub(super) dirty_list: Vec<u32>,
    /// Sort keys and the columns being rebuilt, for [`Members::sort_farthest_first`].
    pub(super) order: Vec<(u64, u32, u32)>,
    pub(super) spare: Members,
}

#[derive(Debug, Clone, Copy)]
pub(super) struct Reassign {
    pub(super) example: u32,
    pub(super) to: u32,
    pub(super) dist: f64,
    pub(super) lower: f64,
}

#[cfg(test)]
mod tests {
    use super::round_down;

    #[test]
    fn rounding_down_never_rounds_up() {
        for v in [
            0.1,
            -0.1,
            1.0 / 3.0,
            -2.0 / 3.0,
            1e-50,
            -1e-50,
            0.0,
            1e300,
            f64::INFINITY,
        ] {
            let f = round_down(v);
            assert!(f64::from(f) <= v, "{v} -> {f}");
            // And by less than one f32 step.
            assert!(f64::from(f) > v - (v.abs() * 1.2e-7 + 1.5e-45) || v.abs() > 3.4e38);
        }
        assert!(round_down(f64::NAN).is_nan());
    }
}
