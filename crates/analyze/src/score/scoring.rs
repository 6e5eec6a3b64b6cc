//! The two scoring passes over the rows, a chunk at a time, with one thread per map: the
//! sums of [`incoherence`](super::incoherence) and [`dimensions`](super::dimensions) in the
//! first, every row's residuals in the second. They run through the same [`Pass`] for a
//! table in memory and a streamed data set, so both give the same scores bit for bit.

use coherence_learn::{Region, RegionStats};
use coherence_som::Som;

use super::dimensions::{masked_bmus, DimensionSums, Dimensions};
use super::incoherence::{spread_of, GroupResiduals, GroupScore, NodeSums};
use super::passes::{finish_chunk, Groups, Pass, Scaling, Task, REGION_ROWS};
use crate::error::AnalyzeError;
use crate::input::Chunk;

/// The group whose rows do not count as evidence for row `r`: its operator, or its episode
/// without an operator column.
fn reference_group(c: &Chunk<'_>, r: usize) -> u32 {
    c.operator.map_or(c.episode[r], |o| o[r])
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
                // One search of the map gives the row's node and the diagnosis's masked ones.
                let (mut scratch, mut masked) = (Vec::new(), vec![0u32; sensor.dim()]);
                for r in 0..c.len() {
                    let (s, a) = row(r);
                    let (b, d) = masked_bmus(sensor, s, &mut scratch, &mut masked);
                    dims.add(&masked, reference_group(c, r), s);
                    m.distance += d;
                    let ep = c.episode[r];
                    m.episodes.add(b as u32, ep, a, s);
                    if let (Some(sums), Some(op)) = (m.operators.as_mut(), c.operator) {
                        sums.add(b as u32, op[r], a, s);
                        m.first_operator[ep as usize].get_or_insert(op[r]);
                    }
                    m.regions.count(b, c.source_row[r], a);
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
                let (mut scratch, mut masked) = (Vec::new(), vec![0u32; sensor.dim()]);
                for r in 0..c.len() {
                    let (s, a) = row(r);
                    let b = masked_bmus(sensor, s, &mut scratch, &mut masked).0 as u32;
                    dims.add(&masked, c.episode[r], c.operator.map(|o| o[r]), s);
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
