//! Per-dimension diagnosis: which sensor dimensions of an episode or operator read unlike the
//! same dimension elsewhere (drifting, stuck, decoupled from the rest of the robot's senses).
//!
//! For every row and sensor dimension `d`, the **masked state** is the sensor map's node
//! nearest the row when `d` is left out: what the *other* dimensions say the situation is.
//! What a sound sensor `d` reads there is what the *others* read there: the mean of `d` over
//! the rows of other operators (other episodes without an operator column) whose masked node
//! is the same — the same [`NodeSums`] and [`References`] as
//! the incoherence score, with `d` in the place of the action. Other operators, not other
//! episodes: a decoupled sensor pulls the map toward its own operator's nodes, where that
//! operator's other episodes (broken the same way) would vouch for it. A row's term is its
//! reading's distance from that reference in units of how much the others' readings spread
//! there, and an episode's (or operator's) **dimension score** is the precision-weighted
//! estimate of its readings' extra variance ([`GroupResiduals`]): about 1 or below for a sound
//! sensor (below where few rows per node leave the variance shrunk toward the data set's, or
//! where a broken sensor elsewhere inflates the others' variance).
//!
//! A dimension is **flagged** for a group when its score is an outlier among all groups'
//! scores for that dimension — more than [`OUTLIER_Z`] robust standard deviations (1.4826 ×
//! the median absolute deviation) above their median (3.5 is Iglewicz and Hoaglin's usual
//! cutoff, fixed before any diagnosis was measured) — and at least [`MIN_SCORE`]. A broken
//! sensor drags the masked states of its robot's sound ones: in `tests/dimensions.rs` a
//! drifting s3 scores 5.4–6.1 and pulls the same episodes' other sensors to 0.46–1.34, against
//! 0.05–0.35 elsewhere, outliers by the MAD among the sound episodes' near-identical values;
//! the floor leaves them alone. (The sound episodes' s3 scores −3.0 to −2.0: the others'
//! readings there include the drifting ones, so their variance is large.) On the
//! benchmark's tuning seeds 101–105 (`coherence bench score --first-seed 101 --seeds 5`),
//! decoupled / clean (episode, sensor) pairs flagged, with that RMS score: no floor 86 % /
//! 6.9 %, floor 1.2 86 % / 4.8 %, 1.5 80 % / 3.5 %, 2 71 % / 1.4 %; each score over its
//! group's median score instead (so a group off in every dimension is not flagged) 50 % /
//! 2.8 %; 1.5 kept the false flags within the 5 % with a margin. With the
//! precision-weighted excess variance of [`super::incoherence`] (the episodes' estimator,
//! a reading in place of an action), as √(1 + excess) clipped at 0: floor 1.2 97 % / 2.5 %,
//! 1.5 96 % / 2.3 %, 2 92 % / 1.9 %. Unclipped, 1 + excess (a variance ratio, so 1.5 spreads
//! is 2.25): floor 1.5 98 % / 2.9 %, 2.25 97 % / 2.5 % (kept: the old floor's meaning), 3
//! 97 % / 2.1 %. The clipped form tied many sound sensors at 0, which made each dimension's
//! column bimodal and its MAD large: a drifting sensor scoring 3.08 stayed under a limit of
//! 3.16 (benchmark seed 1).

use coherence_som::Som;
use serde::Serialize;

use super::incoherence::{GroupResiduals, NodeSums, References};
use super::rank::median;

/// A dimension score this many robust standard deviations above the median is flagged.
pub const OUTLIER_Z: f64 = 3.5;

/// A flagged dimension also scores at least this much (its readings' variance about the
/// others' 2.25 = 1.5² times as large as theirs among themselves): an outlier by the MAD
/// among near-identical groups can be a small difference, and a sensor unrelated to the rest
/// of its robot's senses is no small difference. Chosen on the benchmark's tuning seeds as
/// 1.5 spreads when the score was in spreads (see the module docs), and kept in that sense
/// now that it is in variances.
pub const MIN_SCORE: f64 = 2.25;

/// The sensor map's nearest node to `s` with each dimension left out in turn, into `out`
/// (ties to the lower index), and its nearest node with every dimension, as
/// [`Som::bmu`] finds it (index and distance, to the bit: the same squares added in the same
/// order, the same rule for ties), so the scoring passes search the map once a row for
/// both. One sweep over the nodes: a node's squared differences give its full distance and,
/// less one of them, each masked one. `scratch` holds a node's squared differences and the
/// best masked distances so far.
pub fn masked_bmus(som: &Som, s: &[f64], scratch: &mut Vec<f64>, out: &mut [u32]) -> (usize, f64) {
    let ds = s.len();
    scratch.clear();
    scratch.resize(ds, 0.0);
    scratch.resize(2 * ds, f64::INFINITY);
    let (e, nearest) = scratch.split_at_mut(ds);
    out.fill(0);
    let (mut best, mut best_sq) = ((0, f64::INFINITY), f64::INFINITY);
    for n in 0..som.nodes() {
        let mut sq = 0.0;
        for ((e, w), x) in e.iter_mut().zip(som.node(n)).zip(s) {
            *e = (w - x) * (w - x);
            sq += *e;
        }
        if sq < best_sq {
            let d = sq.sqrt();
            if d < best.1 {
                best = (n, d);
                best_sq = sq;
            }
        }
        for ((o, near), &e) in out.iter_mut().zip(nearest.iter_mut()).zip(e.iter()) {
            let masked = sq - e;
            if masked < *near {
                *near = masked;
                *o = n as u32;
            }
        }
    }
    best
}

/// The first pass's sums: per dimension, the readings per (masked node, reference group).
#[derive(Debug, Clone)]
pub struct DimensionSums {
    sums: Vec<NodeSums>,
    groups: usize,
}

impl DimensionSums {
    /// Sums for `ds` dimensions under a map of `nodes` nodes, rows referenced by `groups`
    /// groups (operators, or episodes without them).
    pub fn new(nodes: usize, ds: usize, groups: usize) -> Self {
        Self {
            sums: (0..ds)
                .map(|_| NodeSums::new(nodes, groups, 1, 0))
                .collect(),
            groups,
        }
    }

    /// Each dimension's sums, apart, so that the dimensions are summed on threads of their
    /// own: dimension `d`'s get each row's reading of `d` under the row's reference group
    /// (its operator, or its episode without them) at the row's `d`-masked node, in row
    /// order.
    pub fn per_dimension(&mut self) -> std::slice::IterMut<'_, NodeSums> {
        self.sums.iter_mut()
    }

    /// The second pass's accumulators, for `episodes` (their rows) and, with an operator
    /// column, `operators`.
    pub fn references<'a>(
        self,
        som: &'a Som,
        episodes: &[usize],
        operators: Option<&[usize]>,
    ) -> DimensionResiduals<'a> {
        let ds = self.sums.len();
        DimensionResiduals {
            refs: self.sums.into_iter().map(|s| s.references(som)).collect(),
            episodes: (0..ds)
                .map(|_| GroupResiduals::new(episodes, 1, false))
                .collect(),
            operators: operators
                .map(|o| (0..ds).map(|_| GroupResiduals::new(o, 1, false)).collect()),
            groups: self.groups,
        }
    }
}

/// The second pass: every row's term per dimension, summed per episode and operator.
#[derive(Debug, Clone)]
pub struct DimensionResiduals<'a> {
    refs: Vec<References<'a>>,
    episodes: Vec<GroupResiduals>,
    operators: Option<Vec<GroupResiduals>>,
    groups: usize,
}

/// One dimension's share of [`DimensionResiduals`], so that the dimensions' terms are summed
/// on threads of their own.
pub struct DimensionTerms<'r, 'a> {
    refs: &'r mut References<'a>,
    episodes: &'r mut GroupResiduals,
    operators: Option<&'r mut GroupResiduals>,
    groups: usize,
}

impl DimensionTerms<'_, '_> {
    /// Adds a row of `episode` (and `operator`, its reference group when there are operators)
    /// whose node with this dimension masked is `node` and whose reading of it is `x`.
    pub fn add(&mut self, node: u32, episode: u32, operator: Option<u32>, x: f64) {
        let group = operator.unwrap_or(episode);
        debug_assert!((group as usize) < self.groups);
        let row = self.refs.residual(node, group, &[x], &[]);
        self.episodes.add(episode, &row);
        if let (Some(ops), Some(o)) = (self.operators.as_deref_mut(), operator) {
            ops.add(o, &row);
        }
    }
}

impl<'a> DimensionResiduals<'a> {
    /// Each dimension's share, in dimension order.
    pub fn per_dimension(&mut self) -> Vec<DimensionTerms<'_, 'a>> {
        let groups = self.groups;
        let mut operators = self.operators.as_mut().map(|o| o.iter_mut());
        self.refs
            .iter_mut()
            .zip(self.episodes.iter_mut())
            .map(|(refs, episodes)| DimensionTerms {
                refs,
                episodes,
                operators: operators.as_mut().and_then(Iterator::next),
                groups,
            })
            .collect()
    }

    /// The diagnosis.
    pub fn finish(self) -> Dimensions {
        let scores = |per_dim: Vec<GroupResiduals>| -> Vec<Vec<f64>> {
            let per_dim: Vec<Vec<f64>> = per_dim
                .into_iter()
                .map(|r| r.finish().into_iter().map(|g| g.incoherence).collect())
                .collect();
            let groups = per_dim.first().map_or(0, Vec::len);
            (0..groups)
                .map(|g| per_dim.iter().map(|d| d[g]).collect())
                .collect()
        };
        let episodes = Flagged::of(scores(self.episodes));
        let operators = self.operators.map(|o| Flagged::of(scores(o)));
        Dimensions {
            episodes,
            operators,
        }
    }
}

/// Every group's dimension scores and flags.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Flagged {
    /// Per group, per dimension: the precision-weighted excess-variance score of its readings (about 1 or below if sound).
    pub scores: Vec<Vec<f64>>,
    /// Per dimension, the median of the groups' scores.
    pub typical: Vec<f64>,
    /// Per group, per dimension: an outlier above the others (see the module docs).
    pub flags: Vec<Vec<bool>>,
}

impl Flagged {
    /// Flags the outliers of `scores` (per group, per dimension).
    pub fn of(scores: Vec<Vec<f64>>) -> Self {
        let ds = scores.first().map_or(0, Vec::len);
        let column = |v: &[Vec<f64>], d: usize| v.iter().map(|g| g[d]).collect::<Vec<f64>>();
        let mut typical = Vec::with_capacity(ds);
        let mut limit = Vec::with_capacity(ds);
        for d in 0..ds {
            let m = median(&mut column(&scores, d));
            let mad = median(
                &mut column(&scores, d)
                    .iter()
                    .map(|x| (x - m).abs())
                    .collect::<Vec<f64>>(),
            );
            typical.push(m);
            limit.push(m + OUTLIER_Z * 1.4826 * mad);
        }
        let flags = scores
            .iter()
            .map(|g| {
                g.iter()
                    .zip(&limit)
                    .zip(&typical)
                    .map(|((x, l), m)| x > l && x > m && *x >= MIN_SCORE)
                    .collect()
            })
            .collect();
        Self {
            scores,
            typical,
            flags,
        }
    }
}

/// The per-dimension diagnosis of an analysis.
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct Dimensions {
    /// Per episode.
    pub episodes: Flagged,
    /// Per operator (none without an operator column).
    pub operators: Option<Flagged>,
}

impl Default for Flagged {
    fn default() -> Self {
        Self::of(Vec::new())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn masked_nodes_are_the_nearest_over_the_other_dimensions() {
        // An untrained map's random weights, against a direct search leaving each dimension out.
        let params = coherence_som::SomParams::with_grid(4, 3).with_seed(9);
        let som = Som::new(params.validate().unwrap_or_else(|e| panic!("{e}")), 3)
            .unwrap_or_else(|e| panic!("{e}"));
        let (mut dist, mut out) = (Vec::new(), [0u32; 3]);
        for s in [[0.1, 0.9, 0.4], [0.5, 0.5, 0.5], [1.0, 0.0, 0.2]] {
            assert_eq!(masked_bmus(&som, &s, &mut dist, &mut out), som.bmu(&s));
            for (d, &got) in out.iter().enumerate() {
                let masked = |n: usize| -> f64 {
                    (0..3)
                        .filter(|&j| j != d)
                        .map(|j| (som.node(n)[j] - s[j]).powi(2))
                        .sum()
                };
                let best = (0..som.nodes())
                    .min_by(|&a, &b| masked(a).total_cmp(&masked(b)))
                    .unwrap_or(0);
                assert!(
                    (masked(got as usize) - masked(best)).abs() < 1e-12,
                    "{s:?} {d}"
                );
            }
        }
    }

    #[test]
    fn an_outlier_is_flagged_and_the_ordinary_spread_is_not() {
        let mut scores: Vec<Vec<f64>> = (0..20)
            .map(|g| vec![1.0 + 0.01 * g as f64, 1.0, 1.0])
            .collect();
        scores.push(vec![3.0, 1.0, 1.0]);
        // An outlier by the MAD, but below the floor.
        scores.push(vec![1.4, 1.0, 1.0]);
        let f = Flagged::of(scores);
        assert_eq!(f.flags[20], [true, false, false]);
        assert!(f.flags[..20].iter().all(|g| g.iter().all(|&x| !x)));
        assert!(f.flags[21..].iter().all(|g| g.iter().all(|&x| !x)));
        assert_eq!(f.typical[1], 1.0);
    }

    proptest::proptest! {
        #[test]
        fn the_full_nearest_node_is_the_maps_own_to_the_bit(
            seed in 0u64..1000,
            x in proptest::collection::vec(0.0f64..1.0, 5),
        ) {
            let params = coherence_som::SomParams::with_grid(3, 4).with_seed(seed);
            let mut som = Som::new(params.validate().unwrap_or_else(|e| panic!("{e}")), 5)
                .unwrap_or_else(|e| panic!("{e}"));
            // A few steps of training, so that the nodes are not all near the centre.
            let mut moved = Vec::new();
            for k in 0..30 {
                let y: Vec<f64> = x.iter().map(|v| (v + 0.37 * k as f64) % 1.0).collect();
                som.train(&y, &mut moved).unwrap_or_else(|e| panic!("{e}"));
            }
            let (mut scratch, mut out) = (Vec::new(), [0u32; 5]);
            proptest::prop_assert_eq!(masked_bmus(&som, &x, &mut scratch, &mut out), som.bmu(&x));
        }
    }
}
