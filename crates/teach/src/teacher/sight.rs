//! By-sight teachers: people who follow the wall by what the map shows, not by what the
//! robot's sensors can see.
//!
//! A band teacher keeps the wall inside the 50 mm the IR sensors see, as if they knew that
//! range ([`TeacherParams::target_mm`], [`TeacherParams::lost_mm`]). A person at the teaching
//! page does not: they see the arena on a map and drive a line at the distance they choose.
//! They steer towards the point of that line a look-ahead in front of the robot (pure
//! pursuit, the way anyone drives a path), so at an outside corner they aim across it and cut
//! it. They take over when the robot is clearly off their line and let go once it is back
//! on it. Nothing in their judgement knows the sensor range: a line further out than it, or a
//! cut corner, is where the robot is blind while they teach.
//!
//! The traits of the line are in [`SightParams`] (a [`Span`] from novice to expert where
//! they vary with skill); reaction, tremor, steering, trust and strokes are the band
//! teacher's ([`TeacherParams`]). Wandering is judged by sight already, so a by-sight
//! wanderer is the band wanderer.
//!
//! **What their own driving scores.** `coherence study --behavior wall-following --teacher
//! by-sight --subjects 30 --seed S --heldout --memory odometry --association nearest-medoid
//! --takeover backfill` (the best by-sight learner measured) also lets each teacher drive the
//! five evaluation laps alone (`teacher.csv`, [`crate::Driver::Teacher`]). Case 1, medians over
//! the 30 subjects, seeds 1 / 2 / 3 (2026-12-25; the learner's nearest medoid of 5, and in
//! brackets of 25, its value before):
//!
//! | teachers | teacher alone | learner after lap 10 | learner − teacher (sign test) | learners with every lap finished |
//! |---|---|---|---|---|
//! | by-sight | 2.76 / 2.68 / 2.53 | 2.95 / 2.90 / 2.88 (3.25 / 2.89 / 3.05) | +0.25 / +0.29 / +0.28 (p = 0.20, < 0.001, 0.016); (+0.14 / +0.10 / +0.10, p = 0.86 each) | 23 / 24 / 23 of 30 (22 / 22 / 23) |
//! | band | 2.43 / 2.40 / 2.34 | 2.08 / 2.16 / 2.14 (2.22 / 2.13 / 2.15) | −0.30 / −0.28 / −0.22 (p < 0.001, 0.005, 0.099); (−0.30 / −0.29 / −0.23, p < 0.001, < 0.001, 0.016) | 30 / 27 / 28 (29 / 29 / 29) |
//!
//! Their lines (22–40 mm from the wall) lie further out than a band teacher's target (16–22
//! mm), so their own eq. 4 is higher, and on seeds 1 and 2 above issue 19's 2.6 for the learner.
//! A band learner beats its teacher (it acts without the reaction delay and the tremor); a
//! by-sight learner whose laps all finish beats its teacher a little with the 25 nearest
//! (median −0.17 / −0.10 / −0.05) and not with the 5 nearest (+0.00 / +0.21 / +0.23), and 6–8
//! of the 30 leave evaluation laps unfinished (0–3 with band teachers), which takes the
//! by-sight median above the teachers'. So 2.6 asks a learner both
//! to stop failing where the teacher's line is out of sight and to beat teachers whose own
//! median is 2.5–2.8.

use coherence_sim::geometry::{wrap_angle, Vec2};
use coherence_sim::{khepera, Arena, Pose, BODY_RADIUS_MM};
use rand::rngs::SmallRng;
use rand::RngExt;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use super::{turn_rate_per_unit, SyntheticTeacher};
use crate::error::TeachError;
use crate::joystick::Joystick;
use crate::params::{Span, TeacherParams};
use crate::percept::Percept;

/// The two kinds of synthetic teacher.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TeacherKind {
    /// Keeps the wall in a band inside the sensor range (the study's teachers).
    #[default]
    Band,
    /// Drives a line seen on the map, with no knowledge of the sensor range.
    BySight,
}

impl TeacherKind {
    /// Every kind, in the order they are offered.
    pub const ALL: [TeacherKind; 2] = [TeacherKind::Band, TeacherKind::BySight];

    /// The name used on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            TeacherKind::Band => "band",
            TeacherKind::BySight => "by-sight",
        }
    }

    /// The kind called `name` ([`TeacherKind::name`]).
    pub fn from_name(name: &str) -> Option<TeacherKind> {
        TeacherKind::ALL.into_iter().find(|k| k.name() == name)
    }

    /// Whether this is the study's default kind (files that record it leave it out then).
    pub fn is_band(&self) -> bool {
        *self == TeacherKind::Band
    }
}

/// The traits of a by-sight teacher's line. `Default` holds the values the study uses; they
/// come from how people drive a path they see, not from the study's results.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SightParams {
    /// **Chosen line**: body edge to the boundary, mm (novice 40, expert 22): the scripted
    /// person of issue 19 keeps about 22 mm; a beginner keeps more room from a wall they are
    /// afraid to touch.
    pub line_mm: Span,
    /// **Off the line**: error off their line a person accepts before taking over, mm
    /// (novice 25, expert 15): about one body radius for a beginner judging a line on a map,
    /// half of it for a practised eye.
    pub tolerance_mm: Span,
    /// **Look-ahead**: how far along the line they aim, in seconds of travel at the robot's
    /// speed (novice 0.5, expert 0.9): drivers steer towards a point about a second ahead,
    /// beginners look nearer.
    pub look_ahead_s: Span,
    /// Shortest aim, mm (30): a slow robot is still steered towards the line, not sideways.
    pub look_ahead_min_mm: f64,
}

impl Default for SightParams {
    fn default() -> Self {
        Self {
            line_mm: Span {
                novice: 40.0,
                expert: 22.0,
            },
            tolerance_mm: Span {
                novice: 25.0,
                expert: 15.0,
            },
            look_ahead_s: Span {
                novice: 0.5,
                expert: 0.9,
            },
            look_ahead_min_mm: 30.0,
        }
    }
}

/// The line of one by-sight teacher, interpolated from [`SightParams`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SightStyle {
    /// Chosen line, body edge to the boundary, mm.
    pub line_mm: f64,
    /// Error off the line tolerated before taking over, mm.
    pub tolerance_mm: f64,
    /// Look-ahead, s of travel.
    pub look_ahead_s: f64,
    /// Shortest aim, mm.
    pub look_ahead_min_mm: f64,
}

impl SightParams {
    /// Checks every trait is a positive, finite number, naming the first that is not.
    pub fn validate(&self) -> Result<(), TeachError> {
        let fields = [
            ("sight.line_mm.novice", self.line_mm.novice),
            ("sight.line_mm.expert", self.line_mm.expert),
            ("sight.tolerance_mm.novice", self.tolerance_mm.novice),
            ("sight.tolerance_mm.expert", self.tolerance_mm.expert),
            ("sight.look_ahead_s.novice", self.look_ahead_s.novice),
            ("sight.look_ahead_s.expert", self.look_ahead_s.expert),
            ("sight.look_ahead_min_mm", self.look_ahead_min_mm),
        ];
        match fields.iter().find(|(_, v)| !(v.is_finite() && *v > 0.0)) {
            Some((field, value)) => Err(TeachError::Config {
                field,
                value: value.to_string(),
                expected: "a positive number".to_string(),
            }),
            None => Ok(()),
        }
    }

    /// The line of a teacher of `expertise` (clamped to [0, 1]).
    pub fn style(&self, expertise: f64) -> SightStyle {
        SightStyle {
            line_mm: self.line_mm.at(expertise),
            tolerance_mm: self.tolerance_mm.at(expertise),
            look_ahead_s: self.look_ahead_s.at(expertise),
            look_ahead_min_mm: self.look_ahead_min_mm,
        }
    }
}

/// Where a by-sight teacher aims from one pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Aim {
    /// Bearing of the aimed point of the line from the heading, radians (positive: left).
    pub bearing: f64,
    /// The robot's error off the line now, mm (positive: further from the boundary).
    pub error_mm: f64,
}

/// The nearest point of the boundary to `p`.
fn boundary_point(arena: &Arena, p: Vec2) -> Option<Vec2> {
    arena
        .boundary_walls()
        .iter()
        .map(|w| w.closest_point(p))
        .min_by(|a, b| a.minus(p).length().total_cmp(&b.minus(p).length()))
}

/// The aim from `pose` along the line `line` mm off the boundary, `ahead` mm ahead: the line
/// beside the point `ahead` along the heading, or — when a wall ahead is nearer than twice
/// that — beside the point half way to it, moved on along that wall (wall on the right) by
/// the rest of the look-ahead. So a wall coming up is turned along, and past the end of a
/// wall the aim swings round the corner before the robot gets there.
pub(crate) fn aim(arena: &Arena, pose: Pose, ahead: f64, line: f64) -> Option<Aim> {
    let pos = pose.position();
    let dir = Vec2::from_angle(pose.heading);
    let free = arena
        .walls()
        .iter()
        .filter_map(|w| w.ray_hit(pos, dir, 2.0 * ahead))
        .fold(2.0 * ahead, f64::min);
    let reach = ahead.min(0.5 * free);
    let p = pos.plus(dir.scale(reach));
    let q = boundary_point(arena, p)?;
    let away = p.minus(q);
    let d = away.length();
    if d < 1e-9 {
        return None;
    }
    let n = away.scale(1.0 / d);
    // Travel direction along the wall kept on the right: the inward normal turned clockwise.
    let along = Vec2 { x: n.y, y: -n.x };
    let target = q
        .plus(n.scale(BODY_RADIUS_MM + line))
        .plus(along.scale(ahead - reach));
    let to = target.minus(pos);
    let bearing = if to.length() < 1e-9 {
        0.0
    } else {
        wrap_angle(to.y.atan2(to.x) - pose.heading)
    };
    let now = boundary_point(arena, pos)?;
    Some(Aim {
        bearing,
        error_mm: now.minus(pos).length() - BODY_RADIUS_MM - line,
    })
}

impl SyntheticTeacher {
    /// (unhappy, desired stick, settled) for a by-sight teacher of line `v`, judging the
    /// situation `p` (with `prev` the glance before it) in `arena`.
    pub(super) fn judge_sight(
        &mut self,
        v: SightStyle,
        p: &Percept,
        prev: &Percept,
        arena: &Arena,
        rng: &mut SmallRng,
    ) -> (bool, Joystick, bool) {
        let (s, k): (_, TeacherParams) = (self.style, self.params);
        let dt = khepera::TICK_S;
        let m = k.drift_memory;
        self.target_offset = m * self.target_offset
            + (1.0 - m * m).sqrt() * s.drift_mm * rng.sample::<f64, _>(StandardNormal);
        let line = (v.line_mm + self.target_offset).max(0.0);
        let tolerance = v.tolerance_mm * (1.0 + k.trust_widening * self.trust);
        // Predict ahead by part of the reaction time, from the motion seen.
        let t = s.anticipation * s.delay_ticks as f64 * dt;
        let speed = p.travelled_mm / dt;
        let omega = wrap_angle(p.pose.heading - prev.pose.heading) / dt;
        let h = p.pose.heading;
        let predicted = Pose::new(
            p.pose.x + speed * t * h.cos(),
            p.pose.y + speed * t * h.sin(),
            h + omega * t,
        );
        let look = (speed * v.look_ahead_s).max(v.look_ahead_min_mm);
        let Some(aim) = aim(arena, predicted, look, line) else {
            return (true, Joystick::new(k.min_forward, 0.0), false);
        };
        let turn = (s.gain * aim.bearing / (turn_rate_per_unit() * s.steer_s)).clamp(-1.0, 1.0);
        let forward = (s.cruise - s.turn_slowdown * turn.abs()).max(k.min_forward);
        let unhappy = aim.error_mm.abs() > tolerance
            || p.front < k.front_min_mm
            || p.collided
            || f64::from(self.slow_ticks) * dt > k.stuck_s;
        let settled = aim.error_mm.abs() < k.release_fraction * v.tolerance_mm
            && aim.bearing.abs() < s.parallel_rad
            && p.front >= k.front_min_mm
            && !p.collided;
        (unhappy, Joystick::new(forward, turn), settled)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::behavior::Behavior;
    use crate::teacher::{preset, Teacher, View};
    use rand::SeedableRng;

    fn paper() -> Arena {
        Arena::builtin("paper").unwrap_or_else(|| unreachable!())
    }

    #[test]
    fn names_parse_back_and_bad_traits_are_named() {
        for k in TeacherKind::ALL {
            assert_eq!(TeacherKind::from_name(k.name()), Some(k));
        }
        assert!(TeacherKind::Band.is_band() && !TeacherKind::BySight.is_band());
        assert!(SightParams::default().validate().is_ok());
        let mut p = SightParams::default();
        p.tolerance_mm.expert = f64::NAN;
        assert!(matches!(
            p.validate(),
            Err(TeachError::Config {
                field: "sight.tolerance_mm.expert",
                ..
            })
        ));
    }

    #[test]
    fn on_the_line_it_aims_straight_and_off_it_back_towards_it() {
        let arena = paper();
        // Heading +x along the floor wall (y = 0), the body edge 22 mm off it.
        let on = aim(&arena, Pose::new(500.0, 27.5 + 22.0, 0.0), 100.0, 22.0)
            .unwrap_or_else(|| unreachable!());
        assert!(
            on.bearing.abs() < 1e-9 && on.error_mm.abs() < 1e-9,
            "{on:?}"
        );
        let far = aim(&arena, Pose::new(500.0, 27.5 + 80.0, 0.0), 100.0, 22.0)
            .unwrap_or_else(|| unreachable!());
        assert!(
            far.bearing < -0.3 && (far.error_mm - 58.0).abs() < 1e-9,
            "{far:?}"
        );
    }

    #[test]
    fn it_cuts_an_outside_corner_out_of_sensor_range() {
        // Along the notch's floor (y = 560, heading −x) towards its corner at (380, 560),
        // where the wall turns up (+y) on the robot's right: the aimed point already lies on
        // the next wall's line, so the teacher turns right before the corner.
        let arena = paper();
        let pose = Pose::new(420.0, 560.0 - 27.5 - 22.0, std::f64::consts::PI);
        let a = aim(&arena, pose, 100.0, 22.0).unwrap_or_else(|| unreachable!());
        assert!(a.bearing < -0.2, "turns right early: {a:?}");
    }

    #[test]
    fn a_wall_coming_up_ahead_is_turned_along() {
        // Heading +x on the floor's line towards the right wall (x = 1000), and pressed into
        // the floor at that corner: both times the aim is to the left, along the right wall.
        let arena = paper();
        let a = aim(&arena, Pose::new(930.0, 27.5 + 22.0, 0.0), 120.0, 22.0)
            .unwrap_or_else(|| unreachable!());
        assert!(a.bearing > 0.2, "turns left into the corner: {a:?}");
        let a = aim(&arena, Pose::new(972.5, 27.5, -0.42), 120.0, 22.0)
            .unwrap_or_else(|| unreachable!());
        assert!(a.bearing > 0.2, "turns out of the corner: {a:?}");
    }

    #[test]
    fn a_by_sight_teacher_drives_a_line_the_sensors_cannot_see() {
        // 50 mm out, at the edge of the sensor range: a novice's line (36 mm) with its
        // tolerance (23 mm) lets the robot be, where a band teacher takes over at once.
        let arena = paper();
        let mut t = SyntheticTeacher::of_kind(
            TeacherKind::BySight,
            Behavior::WallFollowing,
            preset::NOVICE,
            TeacherParams::default(),
        );
        let mut rng = SmallRng::seed_from_u64(3);
        let view = View {
            arena: &arena,
            pose: Pose::new(500.0, 27.5 + 50.0, 0.0),
            collided: false,
            travelled_mm: 8.0,
            teleop: false,
        };
        for _ in 0..10 {
            assert_eq!(t.decide(&view, &mut rng), None);
        }
        let mut band = SyntheticTeacher::new(Behavior::WallFollowing, preset::NOVICE);
        let held = (0..10).filter_map(|_| band.decide(&view, &mut rng)).count();
        assert!(held > 0, "a band teacher takes over out of sensor range");
    }
}
