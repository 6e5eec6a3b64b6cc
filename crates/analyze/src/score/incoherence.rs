//! The incoherence score and its evidence, gathered in two passes over the rows so that a data
//! set too large to hold can stream through: [`NodeSums`] in the first, then
//! [`References::residual`] into [`GroupResiduals`] in the second.
//!
//! For every row, the **reference** is what the *other* groups (episodes, or operators)
//! did in the same sensor state: the mean action and mean sensor vector of the other groups'
//! rows whose sensor BMU is the row's, or, if none of them reached that node, of the
//! nearest node (by weight distance) that they reached. The row's **residual** is the
//! distance of its action from the reference action; its **state gap** is the distance of
//! its sensor vector from the reference's mean sensor vector.
//!
//! **Support.** A row whose state gap is more than [`SUPPORT_FACTOR`] times the data set's
//! median gap is *unsupported*: the others never visited a state like it, and the nearest
//! state they did visit is no evidence of what should be done there. A group with fewer than
//! [`MIN_SUPPORT`] of its rows supported is reported as unsupported and left out of the
//! ranking, instead of being called coherent (or incoherent) for lack of evidence; its
//! score against the nearest visited states is still reported.

use std::collections::HashMap;

use coherence_som::{distance, Som};

/// A row is supported when its state gap is at most this many times the median gap. Three
/// times the typical distance to the others' states is well outside the cell they share
/// with it (a row inside a shared cell is about one median away), yet it tolerates the
/// coarse cells of a small map; it was fixed before the test data was generated.
pub const SUPPORT_FACTOR: f64 = 3.0;

/// A group needs at least this fraction of supported rows to be ranked: a majority of its
/// rows must have evidence from others.
pub const MIN_SUPPORT: f64 = 0.5;

/// Per node, and per (node, group) pair, the rows' count, action sum and — when state gaps
/// are wanted — sensor sum. Memory grows with the pairs that occur, not with the rows.
#[derive(Debug, Clone)]
pub struct NodeSums {
    da: usize,
    ds: usize,
    groups: usize,
    node: Vec<f64>,
    index: HashMap<(u32, u32), usize>,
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
            node: vec![0.0; nodes * (1 + da + ds)],
            index: HashMap::new(),
            part: Vec::new(),
        }
    }

    fn width(&self) -> usize {
        1 + self.da + self.ds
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
        let ds = self.ds;
        let add = |acc: &mut [f64]| {
            acc[0] += 1.0;
            acc[1..=action.len()]
                .iter_mut()
                .zip(action)
                .for_each(|(s, v)| *s += v);
            acc[1 + action.len()..]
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
        References {
            fallback: vec![None; som.nodes()],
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
    sums: NodeSums,
    /// Per node, the nodes by weight distance from it, built when a row first needs to look
    /// beyond its own node (rarely: most nodes have rows of several groups).
    fallback: Vec<Option<Vec<u32>>>,
}

impl References<'_> {
    /// The map whose BMUs were summed.
    pub fn som(&self) -> &Som {
        self.som
    }

    /// The count of other groups' rows at `node`, with the node's sums and the group's own
    /// (none with one group: then every row counts).
    fn others(&self, node: usize, group: u32) -> Option<Others<'_>> {
        let w = self.sums.width();
        let all = &self.sums.node[node * w..(node + 1) * w];
        let own = if self.sums.groups > 1 {
            self.sums
                .index
                .get(&(node as u32, group))
                .map(|&at| &self.sums.part[at..at + w])
        } else {
            None
        };
        let count = all[0] - own.map_or(0.0, |p| p[0]);
        (count > 0.0).then_some((count, all, own))
    }

    fn nearest(&mut self, node: usize) -> &[u32] {
        let som = self.som;
        self.fallback[node].get_or_insert_with(|| {
            let mut o: Vec<u32> = (0..som.nodes() as u32).collect();
            o.sort_by(|&a, &b| {
                distance(som.node(node), som.node(a as usize))
                    .total_cmp(&distance(som.node(node), som.node(b as usize)))
                    .then(a.cmp(&b))
            });
            o
        })
    }

    /// The residual and state gap of a row of `group` whose sensor BMU is `node`:
    /// `(0, ∞)` when no other group has any row (the gap is ∞ without sensor sums).
    pub fn residual(
        &mut self,
        node: u32,
        group: u32,
        action: &[f64],
        sensors: &[f64],
    ) -> (f64, f64) {
        let mut at = node as usize;
        if self.others(at, group).is_none() {
            let found = self
                .nearest(at)
                .to_vec()
                .into_iter()
                .find(|&c| self.others(c as usize, group).is_some());
            match found {
                Some(c) => at = c as usize,
                None => return (0.0, f64::INFINITY),
            }
        }
        let Some((count, all, own)) = self.others(at, group) else {
            return (0.0, f64::INFINITY);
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
        let gap = if self.sums.ds > 0 {
            gap_of(1 + da, &sensors[..self.sums.ds])
        } else {
            f64::INFINITY
        };
        (residual, gap)
    }
}

/// Per group, the rows, the sum of residuals and — for support — every row's state gap.
///
/// The gaps are kept per group as `f32`: 4 bytes a row is the analyzer's only per-row memory
/// when streaming, and the support decision (a gap against three times the median) does not
/// need more than 7 digits.
#[derive(Debug, Clone)]
pub struct GroupResiduals {
    rows: Vec<usize>,
    sum: Vec<f64>,
    gaps: Option<Vec<Vec<f32>>>,
}

impl GroupResiduals {
    /// Residuals of `groups` groups; `support` keeps each row's gap to decide support.
    pub fn new(groups: usize, support: bool) -> Self {
        Self {
            rows: vec![0; groups],
            sum: vec![0.0; groups],
            gaps: support.then(|| vec![Vec::new(); groups]),
        }
    }

    /// Adds a row of `group`.
    pub fn add(&mut self, group: u32, (residual, gap): (f64, f64)) {
        let g = group as usize;
        self.rows[g] += 1;
        self.sum[g] += residual;
        if let Some(gaps) = self.gaps.as_mut() {
            gaps[g].push(gap as f32);
        }
    }

    /// Sum of all rows' residuals, and their number.
    pub fn total(&self) -> (f64, usize) {
        (self.sum.iter().sum(), self.rows.iter().sum())
    }

    /// Per group: rows, mean residual divided by `norm`, and the fraction of supported rows
    /// (1 when support was not kept).
    pub fn finish(self, norm: f64) -> Vec<(usize, f64, f64)> {
        let supported: Vec<usize> = match &self.gaps {
            None => self.rows.clone(),
            Some(gaps) => {
                let mut finite: Vec<f32> = gaps
                    .iter()
                    .flatten()
                    .copied()
                    .filter(|g| g.is_finite())
                    .collect();
                let median = if finite.is_empty() {
                    0.0
                } else {
                    let mid = finite.len() / 2;
                    f64::from(*finite.select_nth_unstable_by(mid, f32::total_cmp).1)
                };
                drop(finite);
                let limit = SUPPORT_FACTOR * median;
                gaps.iter()
                    .map(|g| g.iter().filter(|&&gap| f64::from(gap) <= limit).count())
                    .collect()
            }
        };
        (0..self.rows.len())
            .map(|g| {
                let n = self.rows[g].max(1) as f64;
                (
                    self.rows[g],
                    self.sum[g] / n / norm,
                    supported[g] as f64 / n,
                )
            })
            .collect()
    }
}

/// The data set's spread of actions: mean distance from the mean action (1 if none), from
/// the sum of those distances over `rows` rows.
pub fn spread_of(sum: f64, rows: usize) -> f64 {
    let spread = sum / rows.max(1) as f64;
    if spread > 0.0 {
        spread
    } else {
        1.0
    }
}
