//! The two scoring passes over the rows, a chunk at a time, with one thread per map: the
//! sums of [`incoherence`](super::incoherence) and [`dimensions`](super::dimensions) in the
//! first, every row's residuals in the second. They run through the same [`Pass`] for a
//! table in memory and a streamed data set, so both give the same scores bit for bit.
//!
//! The reported sensor map's task was a streamed run's longest (its every row is searched
//! once per dimension masked, and the diagnosis sums a term per dimension), and the other
//! maps' threads finished and waited for it: so it takes the rows a window at a time
//! (`WINDOW` rows), shares the window's searches over the cores, then sums on one thread per
//! sensor dimension and one for the rest. Every sum still adds its rows in row order, so
//! the outputs do not change.

use coherence_learn::{Region, RegionStats};
use coherence_som::Som;

use super::dimensions::{masked_bmus, DimensionSums, Dimensions};
use super::incoherence::{spread_of, GroupResiduals, GroupScore, NodeSums};
use super::passes::{finish_chunk, run_all, Groups, Pass, Scaling, Task, REGION_ROWS};
use crate::error::AnalyzeError;
use crate::input::Chunk;

/// The group whose rows do not count as evidence for row `r`: its operator, or its episode
/// without an operator column.
fn reference_group(c: &Chunk<'_>, r: usize) -> u32 {
    c.operator.map_or(c.episode[r], |o| o[r])
}

/// Rows searched at a time within a chunk: the window's masked nodes (4 bytes per row and
/// sensor dimension) are all the searches hold, so a window keeps that small (under 0.4 MiB
/// at 8 dimensions) while its threads still start rarely (every 8 192 rows).
const WINDOW: usize = 8_192;

/// The `(start, end)` rows of each window of a chunk of `rows` rows.
fn windows(rows: usize) -> impl Iterator<Item = (usize, usize)> {
    (0..rows)
        .step_by(WINDOW)
        .map(move |lo| (lo, (lo + WINDOW).min(rows)))
}

/// A window's sensor-map searches: every row's node, its distance, and its node with each
/// dimension masked ([`masked_bmus`]).
#[derive(Debug, Default)]
struct Searched {
    node: Vec<u32>,
    distance: Vec<f64>,
    masked: Vec<u32>,
}

impl Searched {
    /// Searches the rows of row-major `sensors` (the map's dimension each), split over as
    /// many threads as there are cores: the searches are the sensor map's largest cost and
    /// each row's is on its own, so sharing them out gives the same nodes and distances.
    fn search(&mut self, som: &Som, sensors: &[f64]) -> Result<(), AnalyzeError> {
        let ds = som.dim();
        let rows = sensors.len() / ds;
        self.node.resize(rows, 0);
        self.distance.resize(rows, 0.0);
        self.masked.resize(rows * ds, 0);
        if rows == 0 {
            return Ok(());
        }
        let threads = std::thread::available_parallelism().map_or(2, |n| n.get());
        let per = rows.div_ceil(threads);
        let tasks: Vec<Task<'_>> = sensors
            .chunks(per * ds)
            .zip(self.node.chunks_mut(per))
            .zip(self.distance.chunks_mut(per))
            .zip(self.masked.chunks_mut(per * ds))
            .map(|(((xs, nodes), distances), masked)| -> Task<'_> {
                (
                    "sensor map's search",
                    Box::new(move || {
                        let mut scratch = Vec::new();
                        let rows = xs.chunks_exact(ds).zip(masked.chunks_exact_mut(ds));
                        for (((x, out), n), d) in rows.zip(nodes).zip(distances) {
                            let (b, dist) = masked_bmus(som, x, &mut scratch, out);
                            (*n, *d) = (b as u32, dist);
                        }
                        Ok(())
                    }),
                )
            })
            .collect();
        run_all(tasks)
    }
}

/// What the scoring passes find.
#[derive(Debug, Clone)]
pub struct Scored {
    /// Per episode.
    pub episodes: Vec<GroupScore>,
    /// Per operator (against the other operators).
    pub operators: Vec<GroupScore>,
    /// The operator of each episode's first row.
    pub episode_operator: Vec<Option<u32>>,
    /// Per extra sensor map (the stability seeds), every episode's incoherence under it.
    pub stability: Vec<Vec<f64>>,
    /// The sensor regions (scaled actions; members are data-row numbers).
    pub regions: Vec<Region>,
    /// Mean incoherence over all rows.
    pub overall: f64,
    /// The final MQE (eq. 2) of the sensor map and of the action map.
    pub mqe: (f64, f64),
    /// The per-dimension diagnosis.
    pub dimensions: Dimensions,
}

/// Accumulators of the reported sensor map.
struct Main {
    episodes: NodeSums,
    operators: Option<NodeSums>,
    regions: RegionStats,
    first_operator: Vec<Option<u32>>,
    distance: f64,
}

/// Scores every row with the trained maps: `sensor` (the reported map), `action`, and
/// `others` (sensor maps of other seeds, for the ranking's stability). Two passes.
pub fn score(
    pass: Pass<'_>,
    scaling: &Scaling,
    (sensor, action, others): (&Som, &Som, &[Som]),
    groups: &Groups,
    progress: &mut dyn FnMut(usize),
) -> Result<Scored, AnalyzeError> {
    let ne = groups.episodes.len();
    let (u, ds, da) = (sensor.nodes(), sensor.dim(), action.dim());
    let mut main = Main {
        episodes: NodeSums::new(u, ne, da, ds),
        operators: groups
            .operators
            .as_ref()
            .map(|o| NodeSums::new(u, o.len(), da, ds)),
        regions: RegionStats::new(u, da, REGION_ROWS),
        first_operator: vec![None; ne],
        distance: 0.0,
    };
    let mut dim_sums = DimensionSums::new(u, ds, groups.operators.as_ref().map_or(ne, Vec::len));
    let mut action_distance = 0.0;
    // With an operator column an episode is judged against the other operators' rows: its
    // operator's other episodes share its hand (and its robot's broken sensors), so they
    // would vouch for it.
    let ref_groups = groups.operators.as_ref().map_or(ne, Vec::len);
    let mut other_sums: Vec<NodeSums> = others
        .iter()
        .map(|m| NodeSums::new(m.nodes(), ref_groups, da, 0))
        .collect();
    let mut done = 0;
    pass(&mut |c: Chunk<'_>| {
        let (scaled, c) = (&scaling.apply(&c), &c);
        let row = |r: usize| scaled.row(r);
        let mut tasks: Vec<Task<'_>> = Vec::new();
        let (m, dims) = (&mut main, &mut dim_sums);
        tasks.push((
            "sensor map's scoring",
            Box::new(move || {
                let mut found = Searched::default();
                for (lo, hi) in windows(c.len()) {
                    found.search(sensor, &scaled.sensors[lo * ds..hi * ds])?;
                    let found = &found;
                    let mut tasks: Vec<Task<'_>> = Vec::new();
                    for (d, sums) in dims.per_dimension().enumerate() {
                        tasks.push((
                            "diagnosis's sums",
                            Box::new(move || {
                                for (i, r) in (lo..hi).enumerate() {
                                    let (node, x) = (found.masked[i * ds + d], row(r).0[d]);
                                    sums.add(node, reference_group(c, r), &[x], &[]);
                                }
                                Ok(())
                            }),
                        ));
                    }
                    let m = &mut *m;
                    tasks.push((
                        "sensor map's sums",
                        Box::new(move || {
                            for (i, r) in (lo..hi).enumerate() {
                                let (s, a) = row(r);
                                let b = found.node[i];
                                m.distance += found.distance[i];
                                let ep = c.episode[r];
                                m.episodes.add(b, ep, a, s);
                                if let (Some(sums), Some(op)) = (m.operators.as_mut(), c.operator) {
                                    sums.add(b, op[r], a, s);
                                    m.first_operator[ep as usize].get_or_insert(op[r]);
                                }
                                m.regions.count(b as usize, c.source_row[r], a);
                            }
                            Ok(())
                        }),
                    ));
                    run_all(tasks)?;
                }
                Ok(())
            }),
        ));
        let ad = &mut action_distance;
        tasks.push((
            "action map's",
            Box::new(move || {
                for r in 0..c.len() {
                    *ad += action.bmu(row(r).1).1;
                }
                Ok(())
            }),
        ));
        for (som, sums) in others.iter().zip(other_sums.iter_mut()) {
            tasks.push((
                "stability map's",
                Box::new(move || {
                    for r in 0..c.len() {
                        let (s, a) = row(r);
                        sums.add(som.bmu(s).0 as u32, reference_group(c, r), a, &[]);
                    }
                    Ok(())
                }),
            ));
        }
        finish_chunk(tasks, &mut done, c.len(), progress)
    })?;

    let (total, rows) = main.episodes.action_total();
    let mean_action: Vec<f64> = total.iter().map(|t| t / rows.max(1.0)).collect();
    let region_means = main.regions.means();
    let mut ep_refs = main.episodes.references(sensor);
    let mut op_refs = main.operators.map(|s| s.references(sensor));
    let mut other_refs: Vec<_> = other_sums
        .into_iter()
        .zip(others)
        .map(|(s, som)| s.references(som))
        .collect();
    let mut ep_res = GroupResiduals::new(&groups.episodes, da, true);
    let mut op_res = groups
        .operators
        .as_ref()
        .map(|o| GroupResiduals::new(o, da, true));
    let mut other_res: Vec<GroupResiduals> = others
        .iter()
        .map(|_| GroupResiduals::new(&groups.episodes, da, false))
        .collect();
    let mut dim_res = dim_sums.references(sensor, &groups.episodes, groups.operators.as_deref());
    let mut regions = main.regions;
    let mut spread_sum = 0.0;
    let mut done = 0;
    pass(&mut |c: Chunk<'_>| {
        let (scaled, c) = (&scaling.apply(&c), &c);
        let row = |r: usize| scaled.row(r);
        let mut tasks: Vec<Task<'_>> = Vec::new();
        let (refs, res, op_refs, op_res) = (&mut ep_refs, &mut ep_res, &mut op_refs, &mut op_res);
        let (regions, region_means, spread_sum, mean_action) =
            (&mut regions, &region_means, &mut spread_sum, &mean_action);
        let dims = &mut dim_res;
        tasks.push((
            "sensor map's scoring",
            Box::new(move || {
                let mut found = Searched::default();
                for (lo, hi) in windows(c.len()) {
                    found.search(sensor, &scaled.sensors[lo * ds..hi * ds])?;
                    let found = &found;
                    let mut tasks: Vec<Task<'_>> = Vec::new();
                    for (d, mut terms) in dims.per_dimension().into_iter().enumerate() {
                        tasks.push((
                            "diagnosis's terms",
                            Box::new(move || {
                                for (i, r) in (lo..hi).enumerate() {
                                    let (node, x) = (found.masked[i * ds + d], row(r).0[d]);
                                    terms.add(node, c.episode[r], c.operator.map(|o| o[r]), x);
                                }
                                Ok(())
                            }),
                        ));
                    }
                    let (refs, res, op_refs, op_res) =
                        (&mut *refs, &mut *res, &mut *op_refs, &mut *op_res);
                    let (regions, spread_sum) = (&mut *regions, &mut *spread_sum);
                    tasks.push((
                        "sensor map's residuals",
                        Box::new(move || {
                            for (i, r) in (lo..hi).enumerate() {
                                let (s, a) = row(r);
                                let b = found.node[i];
                                if let (Some(op_refs), Some(op_res), Some(op)) =
                                    (op_refs.as_mut(), op_res.as_mut(), c.operator)
                                {
                                    // The same row residual scores the episode and its operator.
                                    let row = op_refs.residual(b, op[r], a, s);
                                    op_res.add(op[r], &row);
                                    res.add(c.episode[r], &row);
                                } else {
                                    res.add(c.episode[r], &refs.residual(b, c.episode[r], a, s));
                                }
                                regions.deviate(b as usize, a, region_means);
                                *spread_sum += coherence_som::distance(a, mean_action);
                            }
                            Ok(())
                        }),
                    ));
                    run_all(tasks)?;
                }
                Ok(())
            }),
        ));
        for (refs, res) in other_refs.iter_mut().zip(other_res.iter_mut()) {
            tasks.push((
                "stability map's",
                Box::new(move || {
                    for r in 0..c.len() {
                        let (s, a) = row(r);
                        let b = refs.som().bmu(s).0 as u32;
                        res.add(c.episode[r], &refs.residual(b, reference_group(c, r), a, s));
                    }
                    Ok(())
                }),
            ));
        }
        finish_chunk(tasks, &mut done, c.len(), progress)
    })?;

    let n = rows as usize;
    let norm = spread_of(spread_sum, n);
    let (residual_sum, _) = ep_res.total();
    // eq. 2: the distances' sum over the map's nodes × dimension.
    let mqe = |sum: f64, m: &Som| sum / (m.nodes() * m.dim()) as f64;
    Ok(Scored {
        episodes: ep_res.finish(),
        operators: op_res.map_or_else(Vec::new, GroupResiduals::finish),
        episode_operator: main.first_operator,
        stability: other_res
            .into_iter()
            .map(|r| r.finish().into_iter().map(|g| g.incoherence).collect())
            .collect(),
        regions: regions.finish(),
        overall: residual_sum / n.max(1) as f64 / norm,
        mqe: (mqe(main.distance, sensor), mqe(action_distance, action)),
        dimensions: dim_res.finish(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::{Sink, Table};
    use crate::score::passes::shape;
    use crate::score::Normalize;

    fn map(seed: u64, dim: usize) -> Som {
        let params = coherence_som::SomParams::with_grid(4, 3).with_seed(seed);
        Som::new(params.validate().unwrap_or_else(|e| panic!("{e}")), dim)
            .unwrap_or_else(|e| panic!("{e}"))
    }

    /// Rows of 3 sensors and 1 action over 5 episodes of 2 operators, from a fixed sequence.
    fn table(rows: usize) -> Table {
        let mut t = Table {
            sensor_names: vec!["s0".into(), "s1".into(), "s2".into()],
            action_names: vec!["a".into()],
            episode_names: (0..5).map(|e| format!("ep{e}")).collect(),
            operator: Some(Vec::new()),
            operator_names: vec!["x".into(), "y".into()],
            ..Table::default()
        };
        for k in 0..rows {
            let u = |m: usize| ((k * m) % 1009) as f64 / 1009.0;
            t.sensors.extend([u(7), u(31), u(7) * u(31)]);
            t.actions.push(u(7) + 0.1 * u(97));
            let ep = (k * 5 / rows) as u32;
            t.episode.push(ep);
            if let Some(o) = t.operator.as_mut() {
                o.push(ep % 2);
            }
            t.source_row.push(k + 1);
        }
        t
    }

    /// The scores of `t` handed on in chunks of `size` rows.
    fn scored(t: &Table, size: usize) -> String {
        let (ds, da) = (t.sensor_dim(), t.action_dim());
        let mut pass = |sink: Sink<'_>| -> Result<Table, AnalyzeError> {
            for lo in (0..t.len()).step_by(size) {
                let hi = (lo + size).min(t.len());
                sink(Chunk::of(t).rows(lo, hi))?;
            }
            Ok(t.meta())
        };
        let shape = shape(&mut pass).unwrap_or_else(|e| panic!("{e}"));
        let scaling = shape
            .scaling(Normalize::Minmax)
            .unwrap_or_else(|e| panic!("{e}"));
        let (sensor, action, others) = (map(1, ds), map(2, da), [map(3, ds)]);
        let s = score(
            &mut pass,
            &scaling,
            (&sensor, &action, &others),
            &shape.groups,
            &mut |_| {},
        )
        .unwrap_or_else(|e| panic!("{e}"));
        // Debug prints every f64 so that it reads back to the same bits.
        format!("{s:?}")
    }

    #[test]
    fn windows_cover_every_row_once_in_order() {
        let rows: Vec<(usize, usize)> = windows(2 * WINDOW + 5).collect();
        assert_eq!(
            rows,
            [
                (0, WINDOW),
                (WINDOW, 2 * WINDOW),
                (2 * WINDOW, 2 * WINDOW + 5)
            ]
        );
        assert_eq!(windows(0).count(), 0);
    }

    #[test]
    fn the_shared_out_searches_are_each_rows_own() {
        let som = map(5, 3);
        let t = table(7);
        let mut found = Searched::default();
        found
            .search(&som, &t.sensors)
            .unwrap_or_else(|e| panic!("{e}"));
        let (mut scratch, mut masked) = (Vec::new(), [0u32; 3]);
        for (r, x) in t.sensors.chunks_exact(3).enumerate() {
            let (b, d) = masked_bmus(&som, x, &mut scratch, &mut masked);
            assert_eq!((found.node[r], found.distance[r]), (b as u32, d));
            assert_eq!(found.masked[r * 3..(r + 1) * 3], masked);
        }
    }

    #[test]
    fn window_and_chunk_boundaries_change_no_score() {
        // One chunk of several windows against chunks smaller than a window, which end
        // the windows elsewhere.
        let t = table(2 * WINDOW + 123);
        assert_eq!(scored(&t, t.len()), scored(&t, 1000));
    }
}
