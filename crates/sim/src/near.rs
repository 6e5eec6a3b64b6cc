//! The walls near a robot: the exact list that sensing and stepping loop over, and the wider
//! candidate list it is filtered from, so that a tick tests a few walls instead of the arena's.
//!
//! The list at a pose `p` for a radius `r` holds, in arena order, every wall with
//! `!surely_farther(p, r) && distance(p) <= r`, exactly as a scan of all walls would. The
//! candidates are the walls not surely farther than `r + SLACK` (plus a rounding allowance)
//! from the point `c` where they were gathered. While the computed `|p − c| ≤ SLACK`, a wall
//! left out is truly farther than `r + SLACK` from `c`, hence farther than `r` from `p` by far
//! more than the computed distance can err, so the exact test would have dropped it too:
//! filtering the candidates in order gives the same list, and culling never changes which
//! wall is nearest or the order in which collisions are resolved.

use crate::arena::Arena;
use crate::geometry::Vec2;
use crate::robot::Pose;

/// How far (mm) a robot may move from where the candidates were gathered before they are
/// gathered again: about three ticks at the top speed, so the arena is scanned every few ticks
/// while the candidates stay close to the exact list.
const SLACK_MM: f64 = 40.0;

/// Walls within a radius of a robot, reused between ticks. Allocates only when created.
#[derive(Debug, Clone)]
pub(crate) struct NearWalls {
    /// Indices into the arena's walls, in arena order.
    list: Vec<u32>,
    /// The pose and radius `list` was gathered for.
    at: Option<(Pose, f64)>,
    /// Walls that can be in the list anywhere within `SLACK_MM` of `cand_at`, in arena order.
    candidates: Vec<u32>,
    /// Where and for which radius the candidates were gathered.
    cand_at: Option<(Vec2, f64)>,
}

impl NearWalls {
    /// Empty lists with room for every wall of `arena`.
    pub(crate) fn new(arena: &Arena) -> Self {
        let n = arena.walls().len();
        Self {
            list: Vec::with_capacity(n),
            at: None,
            candidates: Vec::with_capacity(n),
            cand_at: None,
        }
    }

    /// The walls within `radius` of `pose`'s position, gathered unless the list already
    /// covers that radius at this pose.
    pub(crate) fn gather(&mut self, arena: &Arena, pose: Pose, radius: f64) -> &[u32] {
        if let Some((p, r)) = self.at {
            if p == pose && radius <= r {
                return &self.list;
            }
        }
        let p = pose.position();
        let walls = arena.wall_consts();
        let valid = self
            .cand_at
            .is_some_and(|(c, r)| radius <= r && p.minus(c).length() <= SLACK_MM);
        if !valid {
            let reach = radius + SLACK_MM;
            // Covers the rounding of both distances (|p − c| and the wall's) with a wide margin.
            let allowance = 1e-6 * (1.0 + arena.extent() + p.x.abs() + p.y.abs() + reach);
            self.candidates.clear();
            for (i, w) in walls.iter().enumerate() {
                if !w.surely_farther(p, reach + allowance) {
                    self.candidates.push(i as u32);
                }
            }
            self.cand_at = Some((p, radius));
        }
        self.list.clear();
        for &k in &self.candidates {
            let w = &walls[k as usize];
            if !w.surely_farther(p, radius) && w.distance(p) <= radius {
                self.list.push(k);
            }
        }
        self.at = Some((pose, radius));
        &self.list
    }

    /// The list last gathered.
    pub(crate) fn list(&self) -> &[u32] {
        &self.list
    }

    /// The distance from `pose`'s position to the nearest wall, if the list was last gathered
    /// at `pose` and holds a wall. The list is every wall within its radius, so the nearest
    /// wall of the arena is in it, and the least of the same distances is the same bits
    /// whichever walls beyond the radius are left out (`min` does not depend on order).
    pub(crate) fn nearest_distance(&self, arena: &Arena, pose: Pose) -> Option<f64> {
        if self.at.is_none_or(|(p, _)| p != pose) || self.list.is_empty() {
            return None;
        }
        let walls = arena.wall_consts();
        let p = pose.position();
        Some(
            self.list
                .iter()
                .map(|&k| walls[k as usize].distance(p))
                .fold(f64::INFINITY, f64::min),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// Along a random walk through a built-in arena, with radii that grow and shrink (so
        /// that the candidates are now reused, now gathered again), the list is exactly what a
        /// scan of every wall gives: culling never misses a wall within the radius; and the
        /// nearest wall's distance it answers is the whole arena's, at that pose only.
        #[test]
        fn the_list_is_a_scan_of_every_wall(
            name in prop::sample::select(vec!["paper", "square", "maze"]),
            walk in prop::collection::vec((-30.0..30.0f64, -30.0..30.0f64, 0.0..200.0f64), 1..40),
            start in 0usize..5,
        ) {
            let arena = Arena::builtin(name).expect("built-in");
            let s = arena.starts()[start % arena.starts().len()];
            let mut near = NearWalls::new(&arena);
            let (mut x, mut y) = (s.x, s.y);
            for &(dx, dy, radius) in &walk {
                (x, y) = (x + dx, y + dy);
                let pose = Pose::new(x, y, 0.0);
                let p = pose.position();
                let got = near.gather(&arena, pose, radius).to_vec();
                let scan: Vec<u32> = (0..arena.walls().len() as u32)
                    .filter(|&k| arena.walls()[k as usize].distance(p) <= radius)
                    .collect();
                // Where the list holds a wall, its nearest is the arena's nearest, to the bit.
                let nearest = near.nearest_distance(&arena, pose);
                prop_assert_eq!(nearest.is_some(), !scan.is_empty());
                if let Some(d) = nearest {
                    prop_assert_eq!(d.to_bits(), arena.nearest_wall_distance(p).to_bits());
                }
                prop_assert_eq!(near.nearest_distance(&arena, Pose::new(x + 1.0, y, 0.0)), None);
                prop_assert_eq!(got, scan);
            }
        }
    }
}
