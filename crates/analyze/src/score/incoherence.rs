//! The incoherence score and its evidence.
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

use coherence_som::{distance, Som};

/// A row is supported when its state gap is at most this many times the median gap. Three
/// times the typical distance to the others' states is well outside the cell they share
/// with it (a row inside a shared cell is about one median away), yet it tolerates the
/// coarse cells of a small map; it was fixed before the test data was generated.
pub const SUPPORT_FACTOR: f64 = 3.0;

/// A group needs at least this fraction of supported rows to be ranked: a majority of its
/// rows must have evidence from others.
pub const MIN_SUPPORT: f64 = 0.5;

/// Per-row residuals against the other groups.
#[derive(Debug, Clone, PartialEq)]
pub struct Residuals {
    /// Distance of each row's action from the reference action (normalized units).
    pub action: Vec<f64>,
    /// Whether each row's state is supported by the other groups' states.
    pub supported: Vec<bool>,
}

/// Residuals of the rows (`xs` sensors of dimension `ds`, `xa` actions of dimension `da`,
/// `bmus` under `som`) against the rows of other groups (`group[r]` < `groups`). With a
/// single group there is no one else: each row is compared with its own node.
pub fn residuals(
    som: &Som,
    bmus: &[u32],
    (xs, ds): (&[f64], usize),
    (xa, da): (&[f64], usize),
    group: &[u32],
    groups: usize,
) -> Residuals {
    let u = som.nodes();
    let n = bmus.len();
    let width = 1 + da + ds;
    // Per node: count, action sum, sensor sum; and the same per (node, group) pair.
    let mut node = vec![0.0; u * width];
    let mut keyed: Vec<(u32, u32, usize)> = (0..n).map(|r| (bmus[r], group[r], r)).collect();
    keyed.sort_unstable();
    let mut part: std::collections::HashMap<(u32, u32), Vec<f64>> =
        std::collections::HashMap::new();
    let add = |acc: &mut [f64], r: usize| {
        acc[0] += 1.0;
        acc[1..1 + da]
            .iter_mut()
            .zip(&xa[r * da..(r + 1) * da])
            .for_each(|(s, v)| *s += v);
        acc[1 + da..]
            .iter_mut()
            .zip(&xs[r * ds..(r + 1) * ds])
            .for_each(|(s, v)| *s += v);
    };
    for &(b, g, r) in &keyed {
        add(&mut node[b as usize * width..(b as usize + 1) * width], r);
        add(part.entry((b, g)).or_insert_with(|| vec![0.0; width]), r);
    }
    // Nodes by weight distance from each node, for the fallback.
    let neighbours: Vec<Vec<usize>> = (0..u)
        .map(|i| {
            let mut o: Vec<usize> = (0..u).collect();
            o.sort_by(|&a, &b| {
                distance(som.node(i), som.node(a))
                    .total_cmp(&distance(som.node(i), som.node(b)))
                    .then(a.cmp(&b))
            });
            o
        })
        .collect();
    let others = |b: usize, g: u32| -> Option<Vec<f64>> {
        let all = &node[b * width..(b + 1) * width];
        let own = if groups > 1 {
            part.get(&(b as u32, g))
        } else {
            None
        };
        let sums: Vec<f64> = (0..width)
            .map(|c| all[c] - own.map_or(0.0, |p| p[c]))
            .collect();
        (sums[0] > 0.0).then(|| sums.iter().map(|s| s / sums[0]).collect())
    };
    let (action, gap): (Vec<f64>, Vec<f64>) = (0..n)
        .map(|r| {
            let b = bmus[r] as usize;
            match neighbours[b].iter().find_map(|&c| others(c, group[r])) {
                Some(mean) => (
                    distance(&xa[r * da..(r + 1) * da], &mean[1..1 + da]),
                    distance(&xs[r * ds..(r + 1) * ds], &mean[1 + da..]),
                ),
                None => (0.0, f64::INFINITY),
            }
        })
        .unzip();
    let mut sorted: Vec<f64> = gap.iter().copied().filter(|g| g.is_finite()).collect();
    sorted.sort_by(f64::total_cmp);
    let median = sorted.get(sorted.len() / 2).copied().unwrap_or(0.0);
    let limit = SUPPORT_FACTOR * median;
    Residuals {
        action,
        supported: gap.iter().map(|&g| g <= limit).collect(),
    }
}

/// Per group: rows, mean residual divided by `norm`, and the fraction of supported rows.
pub fn by_group(
    res: &Residuals,
    group: &[u32],
    groups: usize,
    norm: f64,
) -> Vec<(usize, f64, f64)> {
    let mut rows = vec![0usize; groups];
    let mut sum = vec![0.0; groups];
    let mut supported = vec![0usize; groups];
    for (r, &g) in group.iter().enumerate() {
        let g = g as usize;
        rows[g] += 1;
        sum[g] += res.action[r];
        supported[g] += usize::from(res.supported[r]);
    }
    (0..groups)
        .map(|g| {
            let n = rows[g].max(1) as f64;
            (rows[g], sum[g] / n / norm, supported[g] as f64 / n)
        })
        .collect()
}

/// The data set's spread of actions: mean distance from the mean action (1 if none).
pub fn action_spread(xa: &[f64], da: usize) -> f64 {
    let n = xa.len() / da;
    let mut mean = vec![0.0; da];
    for r in 0..n {
        mean.iter_mut()
            .zip(&xa[r * da..(r + 1) * da])
            .for_each(|(m, v)| *m += v / n as f64);
    }
    let spread = (0..n)
        .map(|r| distance(&xa[r * da..(r + 1) * da], &mean))
        .sum::<f64>()
        / n.max(1) as f64;
    if spread > 0.0 {
        spread
    } else {
        1.0
    }
}
