//! Exact incremental mean quantization error (eq. 2 of the paper) over every example seen.
//!
//! `MQE = (1/u) Σ_k (1/n) ‖m_bmu(k) − a_k‖`, the BMU of every past example taken under the
//! *current* weights, recomputed after every example. Recomputing it naively costs
//! O(N·u·n) per example. After an update only the nodes in the winner's bounded neighbourhood
//! have moved, so this tracker revisits only the examples whose answer can have changed:
//!
//! - **Examples of a moved node** get their distance recomputed (n operations). Each example
//!   keeps a lower bound on its distance to every *other* node (Hamerly's k-means bound); all
//!   bounds shrink by how far any node may have moved since they were set, kept as running
//!   sums per epoch of `u` steps (the `drift` module) so that untouched examples cost nothing
//!   and a node that wins once counts once. If the new distance is below the
//!   bound, the BMU stands. It also stands if the node's nearest other node is more than twice
//!   that distance away (Elkan's lemma), or if the BMU came no farther and no other *moved*
//!   node is as near (the nodes that did not move are where they were when it beat them).
//!   Otherwise the candidates are the nodes within twice that distance of the BMU, from a
//!   list of the nodes any member can reach, built once per step without sorting, which also
//!   yields a fresh bound.
//! - **Examples of a node that did not move** keep their distance; only a node that moved can
//!   have come closer, and only if it is within twice the example's distance of the node.
//!   A node scanned repeatedly without changing gets its members sorted farthest first, so
//!   later scans stop at the first member too close to be taken; each member scanned is tested against its
//!   bound, then against the moved nodes near enough to matter.
//! - Per-node sums of member distances are re-added only for nodes whose members changed, so the MQE is a fresh sum, not an accumulation of rounding errors.
//!
//! Every shortcut is a strict inequality with a small safety margin for floating-point
//! rounding, so it can only send more examples to the exact check, never fewer; ties between
//! equally near nodes go to the lowest node index, as in [`Som::bmu`]. The result equals the
//! naive recomputation ([`crate::NaiveMqe`]): the same BMU for every example, and the same
//! MQE up to summation order (tested to a relative 1e-9 on random streams).
//!
//! Storage is member-local: each node keeps its members' values, distances and bounds side by
//! side, so re-measuring a moved node's members streams through memory instead of jumping
//! across the whole data set (on a million examples that jump, a cache miss per example, was
//! most of the time). An example moves its values when it changes node.
//!
//! Memory beyond the data: a BMU index and list position per example, and its id, distance and
//! `f32` bound in its node's list — 24 bytes per example, plus the unused capacity of lists
//! that grow by an eighth (see [`MqeTracker::memory_bytes`]).

mod drift;
mod members;
mod revisit;

use crate::config::SomConfig;
use crate::error::SomError;
use crate::map::{distance, Moved, Som};
use drift::Drift;
use members::{grow, Members, Scratch};

/// The outcome of one training example.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// BMU of the new example under the updated weights.
    pub bmu: usize,
    /// MQE over all examples so far, after this one (eq. 2).
    pub mqe: f64,
}

/// A past example whose BMU changed during the last step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BmuChange {
    /// Example index (order of arrival, from 0).
    pub example: usize,
    /// Previous BMU.
    pub from: usize,
    /// New BMU.
    pub to: usize,
}

/// An online SOM that knows, exactly and cheaply, the MQE and the BMU of every example seen.
#[derive(Debug, Clone)]
pub struct MqeTracker {
    som: Som,
    /// BMU of each example, by order of arrival.
    bmu: Vec<u32>,
    /// Position of each example in its BMU's member list.
    slot: Vec<u32>,
    members: Vec<Members>,
    node_sum: Vec<f64>,
    node_radius: Vec<f64>,
    /// Whether a node's members are sorted farthest first (sorted when next scanned).
    sorted: Vec<bool>,
    /// Scans of a node since it last changed, while unsorted.
    unsorted_scans: Vec<u32>,
    drift: Drift,
    mqe: f64,
    changes: Vec<BmuChange>,
    scratch: Scratch,
}

/// A node that did not move is sorted once it has been scanned this many times unchanged.
const SORT_AFTER_SCANS: u32 = 3;

/// Safety margin for comparisons of distances (rounding of n-term sums and a square root).
fn tri_slack(a: f64, b: f64) -> f64 {
    1e-10 * (1.0 + a.abs() + b.abs())
}

/// Safety margin for a distance against a bound that has absorbed `drift`.
fn bound_slack(drift: f64, d: f64) -> f64 {
    1e-12 * (1.0 + drift + d.abs())
}

impl MqeTracker {
    /// A tracker over a fresh map for `dim`-dimensional data.
    pub fn new(config: SomConfig, dim: usize) -> Result<Self, SomError> {
        let som = Som::new(config, dim)?;
        let u = som.nodes();
        Ok(Self {
            som,
            bmu: Vec::new(),
            slot: Vec::new(),
            members: vec![Members::default(); u],
            node_sum: vec![0.0; u],
            node_radius: vec![0.0; u],
            sorted: vec![true; u],
            unsorted_scans: vec![0; u],
            drift: Drift::new(u),
            mqe: 0.0,
            changes: Vec::new(),
            scratch: Scratch {
                is_moved: vec![false; u],
                dirty: vec![false; u],
                ..Scratch::default()
            },
        })
    }

    /// The map.
    pub fn som(&self) -> &Som {
        &self.som
    }
    /// The map, without the examples.
    pub fn into_som(self) -> Som {
        self.som
    }
    /// Examples seen.
    pub fn len(&self) -> usize {
        self.bmu.len()
    }
    /// Whether no example has been seen.
    pub fn is_empty(&self) -> bool {
        self.bmu.is_empty()
    }
    /// The current MQE (eq. 2); 0 before any example.
    pub fn mqe(&self) -> f64 {
        self.mqe
    }
    /// Current BMU of example `k`.
    pub fn bmu_of(&self, k: usize) -> usize {
        self.bmu[k] as usize
    }
    /// Current BMUs of all examples, in order of arrival.
    pub fn bmus(&self) -> &[u32] {
        &self.bmu
    }
    /// Example `k`'s values.
    pub fn example(&self, k: usize) -> &[f64] {
        self.members[self.bmu[k] as usize].row(self.slot[k] as usize, self.som.dim())
    }
    /// Past examples whose BMU changed during the last [`MqeTracker::train_one`] (the new
    /// example itself is not listed).
    pub fn changes(&self) -> &[BmuChange] {
        &self.changes
    }

    /// Bytes held beyond the example data itself (by capacity), working memory included.
    pub fn memory_bytes(&self) -> usize {
        let per = self.bmu.capacity() * 4 + self.slot.capacity() * 4;
        let lists: usize = self.members.iter().map(Members::overhead_bytes).sum();
        let spare = self.scratch.spare.overhead_bytes() + self.scratch.spare.x.len() * 8;
        per + lists + spare + self.node_sum.len() * 29
    }

    /// Trains on one example and returns its BMU and the new MQE.
    pub fn train_one(&mut self, x: &[f64]) -> Result<Step, SomError> {
        self.som.check(x)?;
        let mut s = std::mem::take(&mut self.scratch);
        let trained = self.som.train(x, &mut s.moved);
        let bmu = match trained {
            Ok(_) => self.refresh(x, &mut s),
            Err(e) => {
                self.scratch = s;
                return Err(e);
            }
        };
        self.scratch = s;
        Ok(Step { bmu, mqe: self.mqe })
    }

    /// Trains on the rows of `rows` (row-major) one after another, then brings the MQE and
    /// every BMU up to date once: exact after the batch, but with no MQE for the examples
    /// inside it. Between refreshes a node may move many times; only its net displacement
    /// matters to the bounds, so a batch of K rows costs far less than K single steps on
    /// large data. A batch of one row is [`MqeTracker::train_one`]. Returns the last row's BMU.
    /// Rows are all checked before any is learned.
    pub fn train_batch(&mut self, rows: &[f64]) -> Result<Step, SomError> {
        let n = self.som.dim();
        if rows.len() % n != 0 || rows.is_empty() {
            return Err(SomError::Dimension {
                got: rows.len() % n.max(1),
                expected: n,
            });
        }
        for row in rows.chunks_exact(n) {
            self.som.check(row)?;
        }
        if rows.len() == n {
            return self.train_one(rows);
        }
        let mut s = std::mem::take(&mut self.scratch);
        s.snapshot.clear();
        s.snapshot
            .extend((0..self.som.nodes()).flat_map(|j| self.som.node(j).to_vec()));
        for row in rows.chunks_exact(n) {
            // Rows were checked above, so training cannot fail.
            let _ = self.som.train(row, &mut s.moved);
        }
        s.moved.clear();
        for j in 0..self.som.nodes() {
            let d = distance(&s.snapshot[j * n..(j + 1) * n], self.som.node(j));
            if d > 0.0 {
                s.moved.push(Moved {
                    node: j as u32,
                    displacement: d,
                });
            }
        }
        let bmu = self.refresh(rows, &mut s);
        self.scratch = s;
        Ok(Step { bmu, mqe: self.mqe })
    }

    /// After the map moved (the nodes in `s.moved`), revisits what may have changed and adds
    /// the new `rows`; returns the BMU of the last one.
    fn refresh(&mut self, rows: &[f64], s: &mut Scratch) -> usize {
        #[cfg(target_arch = "x86_64")]
        if crate::columns::wide() {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { self.refresh_avx2(rows, s) };
        }
        self.refresh_here(rows, s)
    }

    /// [`MqeTracker::refresh`] compiled for AVX2 (no fused multiply-add, so the same bits).
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn refresh_avx2(&mut self, rows: &[f64], s: &mut Scratch) -> usize {
        self.refresh_here(rows, s)
    }

    /// The body of [`MqeTracker::refresh`], inlined into each instruction set's copy.
    #[inline(always)]
    fn refresh_here(&mut self, rows: &[f64], s: &mut Scratch) -> usize {
        self.changes.clear();
        self.drift.step(&s.moved);
        self.prepare(s);
        self.revisit_moved(s);
        self.revisit_unmoved(s);
        let mut bmu = 0;
        for row in rows.chunks_exact(self.som.dim()) {
            bmu = self.add_example(row, s);
        }
        self.apply(s);
        self.refresh_sums(s);
        for m in &s.moved {
            s.is_moved[m.node as usize] = false;
        }
        bmu
    }

    #[inline(always)]
    fn prepare(&self, s: &mut Scratch) {
        let u = self.som.nodes();
        s.moved_to_node.clear();
        s.nearest_gap.clear();
        s.nearest_moved.clear();
        s.nearest_moved.resize(u, f64::INFINITY);
        for m in &s.moved {
            let start = s.moved_to_node.len();
            s.moved_to_node.resize(start + u, 0.0);
            let row = &mut s.moved_to_node[start..];
            let a = m.node as usize;
            // Bit-identical to the squares of `distance(a, node(b))`, for all nodes side by
            // side. Roots are taken only where needed: `sqrt` is monotonic and correctly
            // rounded, so the root of the least square is the least root, bit for bit.
            self.som.squared_into(self.som.node(a), 0, row);
            // Minima do not depend on the order they are taken in; `a` itself is left out.
            let own = std::mem::replace(&mut row[a], f64::INFINITY);
            let gap = row.iter().copied().fold(f64::INFINITY, f64::min);
            row[a] = own;
            s.nearest_gap.push(gap.sqrt());
            for (near, &d) in s.nearest_moved.iter_mut().zip(row.iter()) {
                *near = near.min(d);
            }
        }
        if s.candidates.len() < s.moved.len() {
            s.candidates.resize(s.moved.len(), Vec::new());
        }
        s.candidates_ready.clear();
        s.candidates_ready.resize(s.moved.len(), false);
        s.beyond.resize(s.moved.len(), f64::INFINITY);
        s.pending.clear();
        for i in 0..s.moved.len() {
            let node = s.moved[i].node;
            s.is_moved[node as usize] = true;
            mark(s, node);
        }
    }

    #[inline(always)]
    fn add_example(&mut self, x: &[f64], s: &mut Scratch) -> usize {
        let ((b, d), (_, d2)) = self.som.best_two(x);
        let k = self.bmu.len() as u32;
        grow(&mut self.bmu, 1);
        grow(&mut self.slot, 1);
        self.bmu.push(b as u32);
        self.slot.push(self.members[b].len() as u32);
        self.members[b].push(k, d, d2 + self.drift.anchor(), x);
        mark(s, b as u32);
        b
    }

    #[inline(always)]
    fn apply(&mut self, s: &mut Scratch) {
        let n = self.som.dim();
        for i in 0..s.pending.len() {
            let r = s.pending[i];
            let k = r.example as usize;
            let from = self.bmu[k] as usize;
            let to = r.to as usize;
            let at = self.slot[k] as usize;
            s.row.clear();
            s.row.extend_from_slice(self.members[from].row(at, n));
            if let Some(moved_in) = self.members[from].swap_remove(at, n) {
                self.slot[moved_in as usize] = at as u32;
            }
            self.slot[k] = self.members[to].len() as u32;
            self.members[to].push(r.example, r.dist, r.lower, &s.row);
            self.bmu[k] = to as u32;
            self.changes.push(BmuChange {
                example: k,
                from,
                to,
            });
            mark(s, from as u32);
            mark(s, to as u32);
        }
    }

    /// Re-adds the member distances of every node touched this step; their order is now stale.
    #[inline(always)]
    fn refresh_sums(&mut self, s: &mut Scratch) {
        for &i in &s.dirty_list {
            let i = i as usize;
            let (sum, radius) = self.members[i]
                .dist
                .iter()
                .fold((0.0, 0.0f64), |(acc, r), &d| (acc + d, r.max(d)));
            self.node_sum[i] = sum;
            self.node_radius[i] = radius;
            self.sorted[i] = false;
            self.unsorted_scans[i] = 0;
            s.dirty[i] = false;
        }
        s.dirty_list.clear();
        let total: f64 = self.node_sum.iter().sum();
        self.mqe = total / (self.som.nodes() * self.som.dim()) as f64;
    }
}

/// Whether `squared > value²` holds with room to spare for rounding, so that
/// `sqrt(squared) > value` is certain.
#[inline]
fn surely_greater(squared: f64, value: f64) -> bool {
    squared > value * value * (1.0 + 1e-12)
}

fn mark(s: &mut Scratch, node: u32) {
    if !s.dirty[node as usize] {
        s.dirty[node as usize] = true;
        s.dirty_list.push(node);
    }
}

#[cfg(test)]
mod tests {
    use super::MqeTracker;
    use crate::bench::sensor_like_stream;
    use crate::SomParams;

    /// The copy of `refresh` the CPU runs (AVX2 where it has it) and the portable one give the
    /// same BMUs, changes and MQE bits, step after step.
    #[test]
    fn every_instruction_set_refreshes_alike() {
        let config = SomParams::with_grid(6, 5).validate().expect("valid");
        let data = sensor_like_stream(3, 800, 4);
        let mut fast = MqeTracker::new(config, 3).expect("valid");
        let mut plain = fast.clone();
        for row in data.chunks_exact(3) {
            let step = fast.train_one(row).expect("finite");
            let mut s = std::mem::take(&mut plain.scratch);
            plain.som.train(row, &mut s.moved).expect("finite");
            let bmu = plain.refresh_here(row, &mut s);
            plain.scratch = s;
            assert_eq!(bmu, step.bmu);
            assert_eq!(plain.mqe.to_bits(), step.mqe.to_bits());
            assert_eq!(plain.changes(), fast.changes());
        }
        assert_eq!(plain.bmus(), fast.bmus());
    }
}
