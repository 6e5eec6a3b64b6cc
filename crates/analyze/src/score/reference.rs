//! What the other groups did in each sensor state, from per-node sums that stream: the
//! reference action, each action dimension's variance there and the state gap of a row
//! ([`References::residual`]); [`super::incoherence`] turns them into scores.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use coherence_som::{distance, Som};

use super::incoherence::{PRIOR_ROWS, SPREAD_FLOOR};

/// The hash of a (node, group) pair: one multiply per word (the Fx hash), instead of the
/// standard SipHash, whose protection against chosen keys buys nothing for node and group
/// numbers and cost a tenth of a streamed run's time in the lookups of every row. Nothing is
/// ever iterated in hash order, so the choice changes no output.
#[derive(Debug, Clone, Copy, Default)]
pub struct PairHasher(u64);

impl Hasher for PairHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        bytes.iter().for_each(|&b| self.write_u32(u32::from(b)));
    }
    fn write_u32(&mut self, x: u32) {
        self.0 = (self.0.rotate_left(5) ^ u64::from(x)).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
}

/// A map keyed by (node, group) pairs.
type PairMap<V> = HashMap<(u32, u32), V, BuildHasherDefault<PairHasher>>;

/// Per node, and per (node, group) pair, the rows' count, action sum and — when state gaps
/// are wanted — sensor sum. Memory grows with the pairs that occur, not with the rows.
#[derive(Debug, Clone)]
pub struct NodeSums {
    da: usize,
    ds: usize,
    groups: usize,
    node: Vec<f64>,
    index: PairMap<usize>,
    part: Vec<f64>,
}

impl NodeSums {
    /// Sums for `nodes` nodes and `groups` groups of `da`-dimensional actions; `ds` > 0 also
    /// sums the `ds`-dimensional sensor vectors, for the state gaps.
    pub fn new(nodes: usize, groups: usize, da: usize, ds: usize) -> Self {
        Self {
            da,
            ds,
            groups,
            node: vec![0.0; nodes * (1 + 2 * da + ds)],
            index: PairMap::default(),
            part: Vec::new(),
        }
    }

    /// Count, action sum, sum of squared actions (per dimension), sensor sum.
    fn width(&self) -> usize {
        1 + 2 * self.da + self.ds
    }

    /// Adds a row of `group` whose sensor BMU is `node` (`sensors` is ignored unless gaps
    /// are summed).
    pub fn add(&mut self, node: u32, group: u32, action: &[f64], sensors: &[f64]) {
        let w = self.width();
        let at = match self.index.get(&(node, group)) {
            Some(&at) => at,
            None => {
                let at = self.part.len();
                self.part.resize(at + w, 0.0);
                self.index.insert((node, group), at);
                at
            }
        };
        let (ds, da) = (self.ds, self.da);
        let add = |acc: &mut [f64]| {
            acc[0] += 1.0;
            acc[1..=da]
                .iter_mut()
                .zip(action)
                .for_each(|(s, v)| *s += v);
            acc[1 + da..1 + 2 * da]
                .iter_mut()
                .zip(action)
                .for_each(|(s, v)| *s += v * v);
            acc[1 + 2 * da..]
                .iter_mut()
                .zip(&sensors[..ds])
                .for_each(|(s, v)| *s += v);
        };
        let b = node as usize;
        add(&mut self.node[b * w..(b + 1) * w]);
        add(&mut self.part[at..at + w]);
    }

    /// Every row's action, summed over all nodes, and the number of rows.
    pub fn action_total(&self) -> (Vec<f64>, f64) {
        let w = self.width();
        let mut total = vec![0.0; self.da];
        let mut rows = 0.0;
        for acc in self.node.chunks_exact(w) {
            rows += acc[0];
            total
                .iter_mut()
                .zip(&acc[1..=self.da])
                .for_each(|(t, v)| *t += v);
        }
        (total, rows)
    }

    /// The references under `som`, the map whose BMUs were summed.
    pub fn references(self, som: &Som) -> References<'_> {
        let (w, da) = (self.width(), self.da);
        let mut squares = vec![0.0; da];
        for acc in self.node.chunks_exact(w) {
            squares
                .iter_mut()
                .zip(&acc[1 + da..1 + 2 * da])
                .for_each(|(s, v)| *s += v);
        }
        let (total, rows) = self.action_total();
        let rows = f64::max(rows, 1.0);
        References {
            prior: squares
                .iter()
                .zip(&total)
                .map(|(s, t)| (s / rows - (t / rows).powi(2)).max(0.0))
                .collect(),
            fallback: PairMap::default(),
            terms: Vec::with_capacity(da),
            som,
            sums: self,
        }
    }
}

/// Rows of other groups at a node: their count, the node's sums, the group's own sums.
type Others<'s> = (f64, &'s [f64], Option<&'s [f64]>);

/// What the other groups did at each node, for [`References::residual`].
#[derive(Debug, Clone)]
pub struct References<'a> {
    som: &'a Som,
    /// The data set's variance of each action dimension: what a state's spread is taken to
    /// be before any row of it is seen.
    prior: Vec<f64>,
    sums: NodeSums,
    /// For a (node, group) pair whose node no other group reached, the nearest node (by
    /// weight distance, ties by index) that one did; built when first needed, which is
    /// rare: most nodes have rows of several groups.
    fallback: PairMap<Option<u32>>,
    /// The last row's terms, one per action dimension.
    terms: Vec<Term>,
}

/// The count of other groups' rows at `node`, with the node's sums and the group's own
/// (none with one group: then every row counts).
fn others(sums: &NodeSums, node: usize, group: u32) -> Option<Others<'_>> {
    let w = sums.width();
    let all = &sums.node[node * w..(node + 1) * w];
    let own = if sums.groups > 1 {
        sums.index
            .get(&(node as u32, group))
            .map(|&at| &sums.part[at..at + w])
    } else {
        None
    };
    let count = all[0] - own.map_or(0.0, |p| p[0]);
    (count > 0.0).then_some((count, all, own))
}

impl References<'_> {
    /// The map whose BMUs were summed.
    pub fn som(&self) -> &Som {
        self.som
    }

    /// The node nearest `node` that another group than `group` reached, for a node none
    /// did.
    fn fallback_node(&mut self, node: usize, group: u32) -> Option<usize> {
        let (som, sums) = (self.som, &self.sums);
        let found = *self
            .fallback
            .entry((node as u32, group))
            .or_insert_with(|| {
                let d = |c: usize| distance(som.node(node), som.node(c));
                (0..som.nodes())
                    .filter(|&c| others(sums, c, group).is_some())
                    .min_by(|&a, &b| d(a).total_cmp(&d(b)).then(a.cmp(&b)))
                    .map(|c| c as u32)
            });
        found.map(|c| c as usize)
    }

    /// The residual, each action dimension's term and the state gap of a row of `group`
    /// whose sensor BMU is `node`; no terms and an infinite gap when no other group has any
    /// row (the gap is ∞ without sensor sums).
    pub fn residual(
        &mut self,
        node: u32,
        group: u32,
        action: &[f64],
        sensors: &[f64],
    ) -> RowResidual<'_> {
        self.terms.clear();
        // The row's own node when another group reached it (nearly always), else the nearest
        // that one did.
        let found = match others(&self.sums, node as usize, group) {
            Some(o) => Some(o),
            None => self
                .fallback_node(node as usize, group)
                .and_then(|at| others(&self.sums, at, group)),
        };
        let Some((count, all, own)) = found else {
            return RowResidual {
                residual: 0.0,
                gap: f64::INFINITY,
                terms: &self.terms,
            };
        };
        let mean = |c: usize| (all[c] - own.map_or(0.0, |p| p[c])) / count;
        let da = self.sums.da;
        let gap_of = |offset: usize, x: &[f64]| {
            x.iter()
                .enumerate()
                .map(|(i, v)| (v - mean(offset + i)).powi(2))
                .sum::<f64>()
                .sqrt()
        };
        let residual = gap_of(1, action);
        // Each action dimension's variance among the others, E a² − (E a)², shrunk toward the
        // data set's by PRIOR_ROWS rows' worth: one or two rows in a node agree with
        // themselves, which says nothing about how much operators agree there.
        let prior = &self.prior;
        let variance = |d: usize| {
            let own = (mean(1 + da + d) - mean(1 + d).powi(2)).max(0.0);
            let shrunk = (count * own + PRIOR_ROWS * prior[d]) / (count + PRIOR_ROWS);
            shrunk.max(SPREAD_FLOOR * SPREAD_FLOOR)
        };
        // Each action dimension in units of its own variance: where the sensors cannot tell
        // situations apart, the operators may disagree about one action (where to turn) and
        // agree about another (full speed ahead); one variance for both would hide a shaky
        // hand on the second in the disagreement about the first.
        self.terms.extend(action.iter().enumerate().map(|(d, v)| {
            let variance = variance(d);
            Term {
                z2: (v - mean(1 + d)).powi(2) / variance,
                variance,
            }
        }));
        let gap = if self.sums.ds > 0 {
            gap_of(1 + 2 * da, &sensors[..self.sums.ds])
        } else {
            f64::INFINITY
        };
        RowResidual {
            residual,
            gap,
            terms: &self.terms,
        }
    }
}

/// What [`References::residual`] finds for one row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RowResidual<'t> {
    /// Distance of the row's action from the others' mean action in its state.
    pub residual: f64,
    /// Distance of the row's sensors from the others' mean sensors there.
    pub gap: f64,
    /// Per action dimension, the row's term (none when no other group has any row).
    pub terms: &'t [Term],
}

/// One action dimension of a row against the others in its state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Term {
    /// The squared distance from the others' mean, in units of their variance there.
    pub z2: f64,
    /// That variance (shrunk toward the data set's, floored at [`SPREAD_FLOOR`]²).
    pub variance: f64,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::score::incoherence::PRIOR_ROWS;

    fn one_node() -> Som {
        let params = coherence_som::SomParams::with_grid(1, 1).validate();
        Som::new(params.unwrap_or_else(|e| panic!("{e}")), 1).unwrap_or_else(|e| panic!("{e}"))
    }

    #[test]
    fn the_others_variance_is_shrunk_toward_the_data_sets() {
        let som = one_node();
        let mut sums = NodeSums::new(1, 3, 1, 1);
        // The others (groups 1 and 2) did 0 and 2 at the same node: mean 1, variance 1; all
        // three rows (5, 0, 2) have mean 7/3 and variance 38/9, the prior.
        sums.add(0, 0, &[5.0], &[0.0]);
        sums.add(0, 1, &[0.0], &[0.0]);
        sums.add(0, 2, &[2.0], &[0.0]);
        let mut refs = sums.references(&som);
        let r = refs.residual(0, 0, &[5.0], &[0.0]);
        let variance = (2.0 * 1.0 + PRIOR_ROWS * 38.0 / 9.0) / (2.0 + PRIOR_ROWS);
        assert_eq!((r.residual, r.gap, r.terms.len()), (4.0, 0.0, 1));
        assert!((r.terms[0].variance - variance).abs() < 1e-12, "{r:?}");
        assert!((r.terms[0].z2 - 16.0 / variance).abs() < 1e-12, "{r:?}");
    }

    #[test]
    fn each_action_dimension_is_judged_by_its_own_variance_and_unanimity_by_the_floor() {
        let som = one_node();
        // Many others agree on going ahead (1) and disagree on the turn (±0.5), so the
        // prior shrinkage hardly matters.
        let mut sums = NodeSums::new(1, 2, 2, 0);
        for k in 0..1000 {
            let turn = if k % 2 == 0 { 0.5 } else { -0.5 };
            sums.add(0, 1, &[1.0, turn], &[]);
        }
        let mut refs = sums.references(&som);
        let shaky_turn = refs.residual(0, 0, &[1.0, 0.5], &[]);
        // 0.5 off on the turn is one turn spread: z² ≈ 1 there, 0 ahead.
        assert_eq!(shaky_turn.residual, 0.5);
        let (ahead, turn) = (shaky_turn.terms[0], shaky_turn.terms[1]);
        assert!(ahead.z2 == 0.0 && (turn.z2 - 1.0).abs() < 1e-2, "{turn:?}");
        let shaky_forward = refs.residual(0, 0, &[0.5, 0.0], &[]);
        // 0.5 off ahead, where the others are unanimous: judged by the floor.
        let ahead = shaky_forward.terms[0];
        assert_eq!(ahead.variance, SPREAD_FLOOR * SPREAD_FLOOR);
        assert!(
            (ahead.z2 - (0.5 / SPREAD_FLOOR).powi(2)).abs() < 1e-6,
            "{ahead:?}"
        );
    }

    #[test]
    fn without_another_group_there_is_no_term_and_no_support() {
        let som = one_node();
        let mut sums = NodeSums::new(1, 2, 1, 1);
        sums.add(0, 0, &[1.0], &[0.0]);
        let mut refs = sums.references(&som);
        let r = refs.residual(0, 0, &[1.0], &[0.0]);
        assert!(r.terms.is_empty() && r.gap.is_infinite(), "{r:?}");
    }
}
