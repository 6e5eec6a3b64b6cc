//! Every constant of the synthetic teachers, in one place, each named after the human trait
//! it models.
//!
//! A trait that varies with skill is a [`Span`] from a novice's value (expertise 0) to an
//! expert's (expertise 1); [`TeacherParams::style`] interpolates them into the [`Style`] of
//! one teacher. The values come from what is known of people driving a small robot with a
//! joystick, not from the study's results:
//! - people push a stick most of the way: experts near full deflection, novices about half way
//!   (timid, they keep a margin for surprises);
//! - visuomotor reaction time of a trained operator is about 0.2 s, of a novice 0.4–0.5 s, and
//!   trained people predict where the robot will be, compensating most of their delay;
//! - physiological tremor plus the play of a cheap stick is a few percent of full deflection,
//!   much more for an anxious beginner, at 1–2 Hz;
//! - beginners over-steer;
//! - everyone keeps the wall where they can judge it: the band stays inside the 50 mm the IR
//!   sensors see, so what the teacher reacts to is what the learner senses.

use serde::{Deserialize, Serialize};

/// A trait's value for a novice (expertise 0) and an expert (expertise 1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Span {
    /// Value at expertise 0.
    pub novice: f64,
    /// Value at expertise 1.
    pub expert: f64,
}

impl Span {
    /// The value at expertise `e` in [0, 1], linear between the ends.
    pub fn at(self, e: f64) -> f64 {
        self.novice + (self.expert - self.novice) * e.clamp(0.0, 1.0)
    }
}

const fn span(novice: f64, expert: f64) -> Span {
    Span { novice, expert }
}

/// The teacher model's parameters. `Default` holds the values the study uses.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TeacherParams {
    /// **Push**: stick deflection forward while cruising along a wall (novice 0.55, expert
    /// 0.97).
    pub cruise: Span,
    /// **Slowing in turns**: forward deflection given up per unit of turn deflection
    /// (novice 0.8, expert 0.4: experts keep their speed through corners).
    pub turn_slowdown: Span,
    /// **Care at outside corners**: most forward deflection while rounding the end of a wall
    /// (novice 0.4, expert 0.6): people slow where the wall they follow disappears.
    pub corner_push: Span,
    /// **Reaction time**, s (novice 0.45, expert 0.2).
    pub reaction_s: Span,
    /// **Anticipation**: fraction of their own reaction time a person predicts ahead
    /// (novice 0.3, expert 1.0).
    pub anticipation: Span,
    /// **Tremor**: standard deviation of the low-pass stick noise per axis (novice 0.10,
    /// expert 0.02).
    pub tremor_sd: Span,
    /// **Tremor bandwidth**: memory of the tremor per 0.1 s tick (0.7: a 1–2 Hz wobble).
    pub tremor_memory: f64,
    /// **Over-steering**: steering gain relative to a well-tuned one (novice 1.6, expert 1.0).
    pub oversteer: Span,
    /// **Preferred clearance**, body edge to wall, mm (novice 22, expert 16): inside the
    /// 50 mm sensor range with room for the tolerance on top.
    pub target_mm: Span,
    /// **Tolerance**: clearance error a person accepts before taking over, mm (novice 16,
    /// expert 11): what they watch for is the robot about to touch the wall or about to
    /// lose it, not a few millimetres of wobble they could barely see on the screen.
    pub tolerance_mm: Span,
    /// **Letting go**: they release the stick once the error is under this fraction of their
    /// tolerance and the robot runs roughly parallel (0.7: a little inside, so they do not
    /// grab again at once).
    pub release_fraction: f64,
    /// **Inconsistency**: standard deviation of the slow drift of the aimed clearance, mm
    /// (novice 6, expert 2).
    pub drift_mm: Span,
    /// Memory of that drift per tick (0.98: it wanders over several seconds).
    pub drift_memory: f64,
    /// **Keeping moving**: least forward deflection while steering along a wall (0.25).
    pub min_forward: f64,
    /// **Parallel judgement**: heading error to the wall under which the robot looks
    /// parallel, degrees (novice 15, expert 8).
    pub parallel_deg: Span,
    /// **Minimum stroke**: shortest time a person holds the stick once they grab it, s
    /// (novice 0.8, expert 0.4).
    pub min_hold_s: Span,
    /// **Approach angle**: steepest angle at which they steer back towards the aimed
    /// clearance, degrees (25).
    pub approach_deg: f64,
    /// **Approach length**: clearance error at which they steer at the full approach angle,
    /// mm (30).
    pub approach_mm: f64,
    /// **Steering time**: time in which they aim to remove a heading error, s (novice 0.7,
    /// expert 0.3): a person steers no faster than a few times their reaction time allows.
    pub steer_s: Span,
    /// **Look-ahead**: how far ahead a wall in front makes them turn, in seconds of travel
    /// at their speed (0.6), never less than [`Self::front_min_mm`].
    pub look_ahead_s: f64,
    /// Nearest front wall clearance that starts a turn away from it, mm (30).
    pub front_min_mm: f64,
    /// **Lost**: a wall further than this on the right is out of what the sensors see and the
    /// teacher steers to find it, mm (55: the 50 mm range plus what the eye cannot tell
    /// apart).
    pub lost_mm: f64,
    /// **Sight**: how far they judge distances on the screen, mm (300).
    pub sight_mm: f64,
    /// **Trust build-up**: seconds of the robot driving itself to go from no trust to full
    /// trust (20 s, under a lap: "the user and the robot simultaneously adapted", §IV-C).
    pub trust_build_s: f64,
    /// **Trust loss**: trust lost at every takeover (0.1: one slip dents trust, it does not
    /// erase it).
    pub trust_loss: f64,
    /// **Trust widening**: how much full trust widens the tolerance (0.3 = 30 %, so that the
    /// band's far edge stays inside the sensor range).
    pub trust_widening: f64,
    /// **Stuck**: seconds with the robot barely moving before they take over (0.3).
    pub stuck_s: f64,
    /// Movement per tick under which the robot counts as barely moving, mm (0.5).
    pub stuck_mm: f64,
    /// **Wandering danger**: clearance ahead under which a wanderer takes over, mm (novice
    /// 45, expert 32).
    pub wander_danger_mm: Span,
    /// How much full trust narrows that danger distance (0.3 = 30 %).
    pub wander_trust_narrowing: f64,
    /// Turn deflection a wanderer steers away from a wall with, before over-steering (0.8).
    pub wander_turn: f64,
    /// Clearance ahead under which a wanderer steers away, mm (70).
    pub wander_avoid_mm: f64,
    /// Clearance ahead over which a wanderer lets go, mm (90).
    pub wander_clear_mm: f64,
    /// **Wandering push**: forward deflection when roaming free (novice 0.45, expert 0.8).
    pub wander_cruise: Span,
    /// **Whim**: standard deviation and memory of the slow random turn of a wanderer (0.05,
    /// 0.95), and its bound (0.3).
    pub whim_sd: f64,
    /// Memory of the whim per tick.
    pub whim_memory: f64,
    /// Bound of the whim.
    pub whim_max: f64,
}

impl Default for TeacherParams {
    fn default() -> Self {
        Self {
            cruise: span(0.55, 0.97),
            turn_slowdown: span(0.8, 0.4),
            corner_push: span(0.4, 0.6),
            reaction_s: span(0.45, 0.2),
            anticipation: span(0.3, 1.0),
            tremor_sd: span(0.10, 0.02),
            tremor_memory: 0.7,
            oversteer: span(1.6, 1.0),
            target_mm: span(22.0, 16.0),
            tolerance_mm: span(16.0, 11.0),
            release_fraction: 0.7,
            drift_mm: span(6.0, 2.0),
            drift_memory: 0.98,
            min_forward: 0.25,
            parallel_deg: span(15.0, 8.0),
            min_hold_s: span(0.8, 0.4),
            approach_deg: 25.0,
            approach_mm: 30.0,
            steer_s: span(0.7, 0.3),
            look_ahead_s: 0.6,
            front_min_mm: 30.0,
            lost_mm: 55.0,
            sight_mm: 300.0,
            trust_build_s: 20.0,
            trust_loss: 0.1,
            trust_widening: 0.3,
            stuck_s: 0.3,
            stuck_mm: 0.5,
            wander_danger_mm: span(45.0, 32.0),
            wander_trust_narrowing: 0.3,
            wander_turn: 0.8,
            wander_avoid_mm: 70.0,
            wander_clear_mm: 90.0,
            wander_cruise: span(0.45, 0.8),
            whim_sd: 0.05,
            whim_memory: 0.95,
            whim_max: 0.3,
        }
    }
}

/// The skill-dependent traits of one teacher, interpolated from [`TeacherParams`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Style {
    /// Expertise in [0, 1].
    pub expertise: f64,
    /// Forward deflection when cruising.
    pub cruise: f64,
    /// Forward deflection given up per unit of turn.
    pub turn_slowdown: f64,
    /// Most forward deflection at an outside corner.
    pub corner_push: f64,
    /// Perception-to-action delay, ticks.
    pub delay_ticks: usize,
    /// Fraction of the delay predicted ahead.
    pub anticipation: f64,
    /// Tremor standard deviation per axis.
    pub motor_sd: f64,
    /// Steering gain relative to a well-tuned one.
    pub gain: f64,
    /// Time to remove a heading error, s.
    pub steer_s: f64,
    /// Aimed clearance, mm.
    pub target_mm: f64,
    /// Error tolerated before taking over, mm.
    pub tolerance_mm: f64,
    /// Standard deviation of the drifting aimed clearance, mm.
    pub drift_mm: f64,
    /// Heading error that still looks parallel, radians.
    pub parallel_rad: f64,
    /// Minimum ticks of control once taken.
    pub hold_ticks: u32,
    /// Clearance ahead under which a wanderer takes over, mm.
    pub wander_danger_mm: f64,
    /// Forward deflection of a wanderer.
    pub wander_cruise: f64,
}

impl TeacherParams {
    /// The style of a teacher of `expertise` (clamped to [0, 1]) at control tick `dt_s`.
    pub fn style(&self, expertise: f64, dt_s: f64) -> Style {
        let e = expertise.clamp(0.0, 1.0);
        let ticks = |s: f64| (s / dt_s).round().max(0.0);
        Style {
            expertise: e,
            cruise: self.cruise.at(e),
            turn_slowdown: self.turn_slowdown.at(e),
            corner_push: self.corner_push.at(e),
            delay_ticks: ticks(self.reaction_s.at(e)) as usize,
            anticipation: self.anticipation.at(e),
            motor_sd: self.tremor_sd.at(e),
            gain: self.oversteer.at(e),
            steer_s: self.steer_s.at(e),
            target_mm: self.target_mm.at(e),
            tolerance_mm: self.tolerance_mm.at(e),
            drift_mm: self.drift_mm.at(e),
            parallel_rad: self.parallel_deg.at(e).to_radians(),
            hold_ticks: ticks(self.min_hold_s.at(e)) as u32,
            wander_danger_mm: self.wander_danger_mm.at(e),
            wander_cruise: self.wander_cruise.at(e),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn styles_scale_with_expertise() {
        let p = TeacherParams::default();
        let (novice, expert) = (p.style(0.2, 0.1), p.style(0.9, 0.1));
        assert!(novice.delay_ticks > expert.delay_ticks);
        assert!(novice.motor_sd > expert.motor_sd);
        assert!(novice.tolerance_mm > expert.tolerance_mm);
        assert!(novice.hold_ticks > expert.hold_ticks);
        assert!(novice.cruise < expert.cruise);
        assert_eq!(p.style(7.0, 0.1), p.style(1.0, 0.1));
    }

    #[test]
    fn the_band_stays_inside_the_sensor_range() {
        // Aimed clearance + drift + tolerance widened by full trust stays under the 50 mm the
        // sensors see, for every expertise.
        let p = TeacherParams::default();
        for e in [0.0, 0.5, 1.0] {
            let s = p.style(e, 0.1);
            let edge = s.target_mm + s.drift_mm + s.tolerance_mm * (1.0 + p.trust_widening);
            assert!(edge < 50.0, "expertise {e}: band edge {edge} mm");
        }
    }
}
