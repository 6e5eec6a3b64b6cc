//! What a synthetic teacher perceives from the overhead view, one glance per tick.
//!
//! One notion of "the wall" for teacher and learner: the wall the teacher follows is the
//! nearest wall on the robot's right side — any wall, obstacle or boundary, exactly what the
//! right-hand IR sensors would see — and the task is to follow the arena's boundary, so a
//! right-hand wall that belongs to an obstacle is the wrong wall. Distances are clearances
//! from the body's edge, as the sensors measure from the rim.

use coherence_sim::geometry::{wrap_angle, Vec2};
use coherence_sim::{Pose, Segment, BODY_RADIUS_MM};

use crate::teacher::View;

/// A wall point the teacher attends to, relative to the robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct WallRef {
    /// Body-edge clearance to the point, mm.
    pub clearance: f64,
    /// Heading relative to the wall's direction of travel (wall on the right), radians;
    /// positive when heading away from the wall.
    pub angle: f64,
    /// Bearing of the point from the heading, radians.
    pub bearing: f64,
    /// Whether the point is a wall's end: the wall bends away there (an outside corner), so
    /// keeping the clearance means turning round it.
    pub corner: bool,
}

/// Everything judged in one glance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Percept {
    /// The nearest wall on the right side (what the right sensors see), if any within sight.
    pub right: Option<WallRef>,
    /// Whether that wall is the arena's boundary (the wall to follow).
    pub right_is_boundary: bool,
    /// The nearest boundary point, wherever it is: what a lost teacher heads for.
    pub boundary: Option<WallRef>,
    /// Clearance straight ahead (±15°), mm, capped at sight.
    pub front: f64,
    /// The wall those glances ahead meet first, if any.
    pub ahead: Option<WallRef>,
    /// Whether that wall is part of the boundary.
    pub ahead_is_boundary: bool,
    /// Clearance at +40° (front left), mm.
    pub front_left: f64,
    /// Clearance at −40° (front right), mm.
    pub front_right: f64,
    /// Whether the robot touched a wall in the last tick.
    pub collided: bool,
    /// Distance moved in the last tick, mm.
    pub travelled_mm: f64,
    /// The robot's pose (its heading gives the turn rate; a by-sight teacher steers from it).
    pub pose: Pose,
}

/// Bearings counted as "on the right": from behind to slightly left of ahead, so that a wall
/// coming up in front at a concave corner is the one to turn along.
const RIGHT_SIDE: (f64, f64) = (-std::f64::consts::PI, 0.35);

fn clearance(walls: &[Segment], pose: Pose, angle: f64, sight: f64) -> f64 {
    let dir = Vec2::from_angle(pose.heading + angle);
    walls
        .iter()
        .filter_map(|w| w.ray_hit(pose.position(), dir, sight))
        .fold(sight, f64::min)
        - BODY_RADIUS_MM
}

fn wall_ref(pose: Pose, w: &Segment) -> WallRef {
    let q = w.closest_point(pose.position());
    let corner = q.minus(w.a).length() < 1e-6 || q.minus(w.b).length() < 1e-6;
    let p = pose.position();
    let away = p.minus(q);
    let dist = away.length().max(1e-9);
    let n = away.scale(1.0 / dist);
    // Travel direction along a wall kept on the right: the outward normal turned clockwise.
    let tangent = n.y.atan2(n.x) - std::f64::consts::FRAC_PI_2;
    let to = q.minus(p);
    WallRef {
        clearance: dist - BODY_RADIUS_MM,
        angle: wrap_angle(pose.heading - tangent),
        bearing: wrap_angle(to.y.atan2(to.x) - pose.heading),
        corner,
    }
}

/// The first wall of least clearance within `sight` (and on the right side if
/// `right_only`). The clearance alone decides whether a wall can win, so the angles (two
/// `atan2`, most of a glance's cost) are worked out only for a wall that would: the same
/// choice, to the bit, as judging every wall whole.
fn nearest(walls: &[Segment], pose: Pose, sight: f64, right_only: bool) -> Option<WallRef> {
    let mut best: Option<WallRef> = None;
    for w in walls {
        let clearance = wall_clearance(pose, w);
        let beats = best.is_none_or(|b| clearance.total_cmp(&b.clearance).is_lt());
        if !(clearance + BODY_RADIUS_MM <= sight && beats) {
            continue;
        }
        let r = wall_ref(pose, w);
        if !right_only || (RIGHT_SIDE.0..=RIGHT_SIDE.1).contains(&r.bearing) {
            best = Some(r);
        }
    }
    best
}

/// [`WallRef::clearance`] of `w`, computed as [`wall_ref`] computes it.
fn wall_clearance(pose: Pose, w: &Segment) -> f64 {
    let away = pose.position().minus(w.closest_point(pose.position()));
    away.length().max(1e-9) - BODY_RADIUS_MM
}

/// The wall met first by glances at 0° and ±15°, with its clearance along the glance.
fn ahead(walls: &[Segment], pose: Pose, sight: f64) -> (f64, Option<WallRef>) {
    let mut best = (sight, None);
    for deg in [0.0f64, 15.0, -15.0] {
        let dir = Vec2::from_angle(pose.heading + deg.to_radians());
        for w in walls {
            if let Some(t) = w.ray_hit(pose.position(), dir, best.0) {
                best = (t, Some(w));
            }
        }
    }
    (best.0 - BODY_RADIUS_MM, best.1.map(|w| wall_ref(pose, w)))
}

/// One glance at `view`, judging distances up to `sight` mm.
///
/// Only the walls within sight can be seen, met by a glance or be the nearest on the right,
/// so the glance judges those alone: the same percept, to the bit, as judging every wall
/// ([`glance`] of all of them), since a wall surely farther than `sight` fails every test that
/// could let it count, and the walls kept stay in arena order (which decides ties).
pub(crate) fn perceive(view: &View<'_>, sight: f64) -> Percept {
    let all = view.arena.walls();
    let bounds = view.arena.boundary_walls().len();
    let p = view.pose.position();
    let mut near = Vec::with_capacity(all.len());
    let mut near_bounds = 0;
    for (i, w) in all.iter().enumerate() {
        if !w.surely_farther(p, sight) {
            near.push(*w);
            // The boundary's walls come first, so those kept are the list's first ones.
            near_bounds += usize::from(i < bounds);
        }
    }
    glance(view, sight, &near, near_bounds)
}

/// [`perceive`] from `walls` (the arena's or those within sight), whose first `bounds` are
/// the boundary's.
fn glance(view: &View<'_>, sight: f64, walls: &[Segment], bounds: usize) -> Percept {
    let boundary_walls = &walls[..bounds];
    let a = |deg: f64| clearance(walls, view.pose, deg.to_radians(), sight);
    let right = nearest(walls, view.pose, sight, true);
    let right_boundary = nearest(boundary_walls, view.pose, sight, true);
    let (front, ahead) = ahead(walls, view.pose, sight);
    let (front_boundary, _) = self::ahead(boundary_walls, view.pose, sight);
    Percept {
        right,
        right_is_boundary: match (right, right_boundary) {
            (Some(r), Some(b)) => b.clearance <= r.clearance + 1e-9,
            _ => false,
        },
        // The nearest boundary point at any distance: every boundary wall, not those in sight.
        boundary: nearest(view.arena.boundary_walls(), view.pose, f64::INFINITY, false),
        front,
        ahead,
        ahead_is_boundary: front_boundary <= front + 1e-9,
        front_left: a(40.0),
        front_right: a(-40.0),
        collided: view.collided,
        travelled_mm: view.travelled_mm,
        pose: view.pose,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use coherence_sim::Arena;

    /// An arena whose boundary and obstacle have walls at many angles.
    fn slanted() -> Arena {
        let text = "outer = [[0, 0], [800, 40], [1100, 500], [450, 900], [20, 620], [0, 0]]\n\
                    [[obstacle]]\npoints = [[380, 300], [610, 360], [430, 520], [380, 300]]\n\
                    [[start]]\nx = 400.0\ny = 120.0\nheading_deg = 3.0\n";
        Arena::from_toml_str(text, "slanted.toml").unwrap_or_else(|e| panic!("{e}"))
    }

    fn view(arena: &Arena, pose: Pose) -> View<'_> {
        View {
            arena,
            pose,
            collided: false,
            travelled_mm: 5.0,
            teleop: false,
        }
    }

    #[test]
    fn sees_the_boundary_on_the_right_parallel() {
        let arena = Arena::builtin("paper").unwrap_or_else(|| unreachable!());
        let p = perceive(&view(&arena, Pose::new(500.0, 55.0, 0.0)), 300.0);
        let r = p
            .right
            .unwrap_or_else(|| unreachable!("the floor wall is 27.5 mm away"));
        assert!((r.clearance - 27.5).abs() < 1e-6, "{r:?}");
        assert!(r.angle.abs() < 1e-9, "parallel: {r:?}");
        assert!(p.right_is_boundary);
        // Turned 20° to the left, the robot heads away from the wall.
        let p = perceive(&view(&arena, Pose::new(500.0, 55.0, 0.35)), 300.0);
        assert!(p.right.is_some_and(|r| (r.angle - 0.35).abs() < 1e-9));
    }

    #[test]
    fn the_obstacle_on_the_right_is_the_wrong_wall() {
        let arena = Arena::builtin("paper").unwrap_or_else(|| unreachable!());
        // Heading −x just under the obstacle's floor edge (y = 200): obstacle on the right.
        let p = perceive(
            &view(&arena, Pose::new(500.0, 170.0, std::f64::consts::PI)),
            300.0,
        );
        assert!(!p.right_is_boundary, "{p:?}");
    }

    proptest::proptest! {
        /// A glance at the walls within sight is a glance at every wall, to the bit, in
        /// each built-in arena and in one of slanted walls (where the box test of a wall
        /// beyond sight is not its line's), near walls and far from them, over each arena's
        /// whole extent and past it.
        #[test]
        fn the_walls_in_sight_see_what_every_wall_sees(
            name in proptest::sample::select(vec!["paper", "square", "maze", "slanted"]),
            x in -100.0f64..1300.0,
            y in -100.0f64..1000.0,
            heading in -4.0f64..4.0,
            sight in 30.0f64..400.0,
        ) {
            let arena = Arena::builtin(name).unwrap_or_else(slanted);
            let v = view(&arena, Pose::new(x, y, heading));
            let whole = glance(&v, sight, arena.walls(), arena.boundary_walls().len());
            // Debug prints every f64 so that it reads back to the same bits.
            proptest::prop_assert_eq!(format!("{:?}", perceive(&v, sight)), format!("{whole:?}"));
        }

        /// The angles worked out only for a wall that can win choose what judging every
        /// wall whole chooses, to the bit.
        #[test]
        fn nearest_is_the_whole_judgement(
            x in 0.0f64..1000.0,
            y in 0.0f64..700.0,
            heading in -4.0f64..4.0,
            sight in 30.0f64..400.0,
            right_only: bool,
        ) {
            let arena = Arena::builtin("paper").unwrap_or_else(|| unreachable!());
            let pose = Pose::new(x, y, heading);
            for (walls, sight) in [(arena.walls(), sight), (arena.boundary_walls(), f64::INFINITY)] {
                let whole = walls
                    .iter()
                    .map(|w| wall_ref(pose, w))
                    .filter(|r| r.clearance + BODY_RADIUS_MM <= sight)
                    .filter(|r| !right_only || (RIGHT_SIDE.0..=RIGHT_SIDE.1).contains(&r.bearing))
                    .min_by(|a, b| a.clearance.total_cmp(&b.clearance));
                proptest::prop_assert_eq!(nearest(walls, pose, sight, right_only), whole);
            }
        }
    }
}
