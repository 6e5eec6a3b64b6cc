//! Weights stored by dimension, and the searches over them that vectorise across nodes: the
//! squared distances from one point to many nodes, and the nearest node.

/// Nodes whose squared distances are summed side by side: sixteen sums fit the registers of
/// even a baseline x86-64 (eight of two lanes, of its sixteen), so they stay there across the
/// dimensions, and each dimension's loop overhead is shared by sixteen nodes.
const LANES: usize = 16;

/// Nodes whose squared distances are held at once on the stack.
const CHUNK: usize = 64;

/// Whether the CPU has AVX2, for the distance loops (looked up once, then cached by `std`).
#[cfg(target_arch = "x86_64")]
#[inline]
pub(crate) fn wide() -> bool {
    std::arch::is_x86_feature_detected!("avx2")
}

/// Node weights by dimension: `data[d · nodes + i]` is node i's d-th weight.
#[derive(Debug, Clone, PartialEq, Default)]
pub(crate) struct Columns {
    nodes: usize,
    data: Vec<f64>,
}

impl Columns {
    /// The columns of `weights`, `dim` per node, node after node.
    pub(crate) fn of(weights: &[f64], dim: usize) -> Self {
        let nodes = weights.len() / dim.max(1);
        Self {
            nodes,
            data: (0..dim * nodes)
                .map(|k| weights[(k % nodes) * dim + k / nodes])
                .collect(),
        }
    }

    /// Sets node `i`'s `d`-th weight.
    #[inline]
    pub(crate) fn set(&mut self, i: usize, d: usize, w: f64) {
        self.data[d * self.nodes + i] = w;
    }

    /// Writes `‖m_i − x‖²` for the nodes `start..start + out.len()` into `out`. Each node's
    /// sum runs over the dimensions in order from 0, exactly as
    /// [`crate::map::squared_distance`] adds them, so the values are bit-identical to it;
    /// only the nodes are taken [`LANES`] at a time, side by side, their sums held in
    /// registers while the dimensions go by.
    #[inline]
    pub(crate) fn squared_into(&self, x: &[f64], start: usize, out: &mut [f64]) {
        #[cfg(target_arch = "x86_64")]
        if wide() {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { self.squared_into_avx2(x, start, out) };
        }
        self.squared_into_here(x, start, out);
    }

    /// [`Columns::squared_into`] compiled for AVX2: four lanes to a register instead of two,
    /// the same additions in the same order (no fused multiply-add), so the same bits.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn squared_into_avx2(&self, x: &[f64], start: usize, out: &mut [f64]) {
        self.squared_into_here(x, start, out);
    }

    /// The body of [`Columns::squared_into`], inlined into each instruction set's copy: the
    /// nodes [`LANES`] at a time, then the rest four at a time, then one by one.
    #[inline(always)]
    fn squared_into_here(&self, x: &[f64], start: usize, out: &mut [f64]) {
        let mut lanes = out.chunks_exact_mut(LANES);
        let mut first = start;
        for acc in &mut lanes {
            self.block::<LANES>(x, first, acc);
            first += LANES;
        }
        let mut fours = lanes.into_remainder().chunks_exact_mut(4);
        for acc in &mut fours {
            self.block::<4>(x, first, acc);
            first += 4;
        }
        for (k, acc) in fours.into_remainder().chunks_exact_mut(1).enumerate() {
            self.block::<1>(x, first + k, acc);
        }
    }

    /// `‖m_i − x‖²` for the `L` nodes from `first` into `out`, side by side.
    #[inline(always)]
    fn block<const L: usize>(&self, x: &[f64], first: usize, out: &mut [f64]) {
        let u = self.nodes;
        // The sums live in an array of their own, not in `out`, so that they stay in
        // registers (a store per dimension otherwise), and each dimension's row is cut once,
        // so that the lanes carry no bounds checks.
        let mut sum = [0.0f64; L];
        for (d, &xd) in x.iter().enumerate() {
            let at = d * u + first;
            for (a, &w) in sum.iter_mut().zip(&self.data[at..at + L]) {
                *a += (w - xd) * (w - xd);
            }
        }
        out.copy_from_slice(&sum);
    }

    /// Calls `f(i, ‖m_i − x‖²)` for every node i in order, the values of
    /// [`Columns::squared_into`] taken [`CHUNK`] nodes at a time.
    #[inline]
    pub(crate) fn each_squared(&self, x: &[f64], mut f: impl FnMut(usize, f64)) {
        let u = self.nodes;
        let mut buf = [0.0f64; CHUNK];
        for start in (0..u).step_by(CHUNK) {
            let sq = &mut buf[..CHUNK.min(u - start)];
            self.squared_into(x, start, sq);
            for (k, &v) in sq.iter().enumerate() {
                f(start + k, v);
            }
        }
    }

    /// The first node at the least [`distance`](crate::distance) from `x` and that distance
    /// (`(0, ∞)` with no nodes), found without a root per node: per [`CHUNK`] nodes the least
    /// squared distance `m` is a plain minimum, and the first node whose root equals `√m` is
    /// the chunk's winner (`sqrt` is monotonic, so no smaller root exists, and a root equal to
    /// `√m` needs a square within a few units in the last place of `m`, hence the cheap
    /// pre-test). A later chunk wins only with a strictly smaller root, so ties across chunks
    /// also go to the lower index.
    pub(crate) fn bmu(&self, x: &[f64]) -> (usize, f64) {
        #[cfg(target_arch = "x86_64")]
        if wide() {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { self.bmu_avx2(x) };
        }
        self.bmu_here(x)
    }

    /// [`Columns::bmu`] compiled for AVX2, as [`Columns::squared_into_avx2`].
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn bmu_avx2(&self, x: &[f64]) -> (usize, f64) {
        self.bmu_here(x)
    }

    /// The body of [`Columns::bmu`].
    #[inline(always)]
    fn bmu_here(&self, x: &[f64]) -> (usize, f64) {
        let u = self.nodes;
        let mut best = (0, f64::INFINITY);
        let mut buf = [0.0f64; CHUNK];
        for start in (0..u).step_by(CHUNK) {
            let sq = &mut buf[..CHUNK.min(u - start)];
            self.squared_into_here(x, start, sq);
            let m = sq.iter().copied().fold(f64::INFINITY, f64::min);
            let root = m.sqrt();
            if root < best.1 {
                let near = m * (1.0 + 1e-15);
                // The node at `m` itself always matches, so this finds one.
                if let Some(k) = sq.iter().position(|&v| v <= near && v.sqrt() == root) {
                    best = (start + k, root);
                }
            }
        }
        best
    }
}

/// Some of a map's nodes, in a chosen order, searched as fast as the whole map
/// ([`crate::Som::subset`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Subset {
    pub(crate) columns: Columns,
}

impl Subset {
    /// Nodes held.
    pub fn len(&self) -> usize {
        self.columns.nodes
    }
    /// Whether it holds no node.
    pub fn is_empty(&self) -> bool {
        self.columns.nodes == 0
    }
    /// The position of the first node at the least [`distance`](crate::distance) from `x`,
    /// and that distance: the same distances, bit for bit, as [`crate::Som::bmu`] compares.
    /// `(0, ∞)` when empty.
    pub fn bmu(&self, x: &[f64]) -> (usize, f64) {
        self.columns.bmu(x)
    }
}

#[cfg(test)]
mod tests {
    use rand::rngs::SmallRng;
    use rand::{RngExt, SeedableRng};

    use super::Columns;
    use crate::{distance, Som, SomParams};

    /// The copy the CPU runs (AVX2 where it has it) and the portable one agree bit for bit,
    /// for every count of nodes around the lanes and chunks.
    #[test]
    fn every_instruction_set_gives_the_same_bits() {
        let mut rng = SmallRng::seed_from_u64(5);
        for dim in [1, 2, 3, 8] {
            for nodes in [1, 2, 15, 16, 17, 33, 64, 65, 130] {
                let weights: Vec<f64> = (0..nodes * dim).map(|_| rng.random::<f64>()).collect();
                let columns = Columns::of(&weights, dim);
                for _ in 0..20 {
                    let x: Vec<f64> = (0..dim).map(|_| rng.random::<f64>()).collect();
                    let (mut a, mut b) = (vec![0.0; nodes], vec![0.0; nodes]);
                    columns.squared_into(&x, 0, &mut a);
                    columns.squared_into_here(&x, 0, &mut b);
                    let bits = |v: &[f64]| v.iter().map(|d| d.to_bits()).collect::<Vec<_>>();
                    assert_eq!(bits(&a), bits(&b), "{nodes} nodes of {dim}");
                    assert_eq!(columns.bmu(&x), columns.bmu_here(&x));
                }
            }
        }
    }

    /// Over subsets of every size past a few chunks and lanes, the subset's answer is the
    /// first listed node at the least distance, the distance bit for bit.
    #[test]
    fn a_subset_finds_the_first_listed_node_at_the_least_distance() {
        let mut rng = SmallRng::seed_from_u64(3);
        let mut next = || rng.random::<f64>();
        let config = SomParams::with_grid(12, 12).validate().expect("valid");
        let mut som = Som::new(config, 3).expect("valid");
        let mut moved = Vec::new();
        for _ in 0..300 {
            let x = [next(), next(), (next() * 4.0).round() / 4.0];
            som.train(&x, &mut moved).expect("finite");
        }
        for size in [0, 1, 15, 16, 17, 63, 64, 65, 100, 144] {
            let nodes: Vec<usize> = (0..size).map(|k| (k * 37 + size) % 144).collect();
            let subset = som.subset(&nodes);
            assert_eq!(subset.len(), size);
            for _ in 0..200 {
                let x = [next(), next(), (next() * 4.0).round() / 4.0];
                let want = nodes
                    .iter()
                    .enumerate()
                    .map(|(k, &i)| (k, distance(som.node(i), &x)))
                    .fold(
                        (0, f64::INFINITY),
                        |b, (k, d)| if d < b.1 { (k, d) } else { b },
                    );
                assert_eq!(subset.bmu(&x), want, "{size} nodes");
            }
        }
    }
}
