//! The benchmark's demonstration data with known incoherence: a point robot with eight
//! range sensors in a square arena, taught by seven operators, with the difficulties real
//! data has.
//!
//! - **Aliasing.** A sensor reads 0 beyond [`RANGE`]: far from every wall all eight readings
//!   are 0 and the heading cannot be observed, yet the operators (who see the whole arena)
//!   steer by it. The same all-zero state gets very different actions from every operator.
//! - **Two behaviours** in one data set: wall following (the wall on the right, kept at
//!   [`BAND`]) and wandering (roam, turn away from walls). Each operator teaches both, so a
//!   state near a wall is taught two ways.
//! - **Graded smooth noise.** Operators 0–4 add AR(1) noise (correlation [`AR_RHO`] per tick)
//!   of standard deviation [`LEVELS`] to both action values; the robot executes the noisy
//!   action, as a person's shaky hand moves the real robot.
//! - **An operator who ignores the state** (5): clean, smooth, plausible actions that follow
//!   nothing the robot senses.
//! - **Decoupled sensors** (6): acts like the noise-free operator, but its robot's sensors
//!   [`DECOUPLED`] are broken — two drift (a slow random walk unrelated to the walls) and
//!   one is stuck at a constant.
//! - Episodes of different lengths ([`LENGTHS`]) in shuffled order.
//!
//! Lengths are in millimetres, actions (forward, turn) in [−1, 1], sensor readings in
//! [0, 1] (1 = touching). Everything follows from the seed.
//!
//! **Checked against the simulator** (issue 17: is the blindness realistic, or too hard?).
//! The project's own simulated teacher wandering in the paper arena, driving every tick
//! (the teleoperation lap of `coherence teach --behavior wandering`, seeds 1–3, novice and
//! expert), sees nothing (all eight readings under 12 of 1023, three times the sensors'
//! flicker) in 58–69 % of its ticks, and there its turn has a standard deviation of 0.19–0.24
//! (expert) to 0.25–0.29 (novice) in the same units as here (1 = 0.6 rad a tick), its forward
//! 0.09–0.12. Here (seeds 101–105, the sound operators' rows) wandering sees nothing in
//! 61–65 % of the rows and the noise-free operator's blind turn spreads 0.26–0.29, its forward
//! 0.003: the share is the simulator's, the ambiguity of the turn at its novice end, the
//! forward more certain than a simulated hand's. The generator was kept as it is. (When the
//! simulated teacher only takes over, the recorded examples of later laps see nothing in
//! 4–6 % of them: it takes the stick near walls.)

use rand::rngs::SmallRng;
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;
use serde::Serialize;

use crate::input::Table;

/// Side of the square arena, mm.
pub const ARENA: f64 = 400.0;
/// Sensor range, mm: beyond it a sensor reads 0.
pub const RANGE: f64 = 50.0;
/// Wall-following distance, mm.
pub const BAND: f64 = 25.0;
/// Distance per tick at full forward speed, mm (160 mm/s at 10 Hz, a Khepera's top speed).
pub const STEP: f64 = 16.0;
/// Heading change per tick at full turn, rad.
pub const TURN: f64 = 0.6;
/// The robot's radius, mm: it never gets closer to a wall.
pub const RADIUS: f64 = 27.5;
/// Sensor directions from the heading, degrees (1–6 across the front left to right, 7–8 at
/// the back right and left, as the Khepera's).
pub const SENSOR_ANGLES: [f64; 8] = [90.0, 45.0, 10.0, -10.0, -45.0, -90.0, -160.0, 160.0];
/// Noise standard deviation of operators 0–4 (action units; 0 = clean).
pub const LEVELS: [f64; 5] = [0.0, 0.08, 0.16, 0.24, 0.32];
/// AR(1) correlation of the action noise from tick to tick.
pub const AR_RHO: f64 = 0.9;
/// Sensor indices (from 0) decoupled in operator 6's robot: s4 and s5 drift, s6 is stuck.
pub const DECOUPLED: [usize; 3] = [3, 4, 5];
/// Episode lengths, ticks (uniform).
pub const LENGTHS: (usize, usize) = (150, 400);
/// Sensor reading noise (standard deviation, reading units).
pub const SENSOR_NOISE: f64 = 0.01;

/// What an operator does wrong.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum Kind {
    /// Follows the behaviour with smooth action noise of this standard deviation.
    Graded(f64),
    /// Acts without regard to the state.
    IgnoresState,
    /// Acts well, but the robot's sensors [`DECOUPLED`] are broken.
    Decoupled,
}

impl Kind {
    /// Whether the benchmark counts it as a bad operator (not graded).
    pub fn is_bad(self) -> bool {
        !matches!(self, Kind::Graded(_))
    }
}

/// The behaviours taught.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Behaviour {
    /// The wall on the right at [`BAND`].
    WallFollowing,
    /// Roam and keep clear of walls.
    Wandering,
}

/// How big a data set to make.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Size {
    /// Episodes per operator (half of them of each behaviour, rounded up for wall following).
    pub episodes_per_operator: usize,
    /// Episode lengths, ticks (uniform between the two, inclusive).
    pub lengths: (usize, usize),
}

impl Default for Size {
    fn default() -> Self {
        Self {
            episodes_per_operator: 6,
            lengths: LENGTHS,
        }
    }
}

/// The truth about one episode.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Truth {
    /// Operator (0–6).
    pub operator: usize,
    /// What the operator does.
    pub kind: Kind,
    /// What it teaches.
    pub behaviour: Behaviour,
}

/// The operators' kinds, by index.
pub fn operators() -> Vec<Kind> {
    let mut k: Vec<Kind> = LEVELS.iter().map(|&l| Kind::Graded(l)).collect();
    k.push(Kind::IgnoresState);
    k.push(Kind::Decoupled);
    k
}

/// A robot's pose: position (mm) and heading (rad).
#[derive(Debug, Clone, Copy)]
struct Pose {
    x: f64,
    y: f64,
    h: f64,
}

/// Distance along a ray from inside the arena to its wall.
fn ray(x: f64, y: f64, angle: f64) -> f64 {
    let (dx, dy) = (angle.cos(), angle.sin());
    let mut t = f64::INFINITY;
    if dx > 1e-12 {
        t = t.min((ARENA - x) / dx);
    } else if dx < -1e-12 {
        t = t.min(-x / dx);
    }
    if dy > 1e-12 {
        t = t.min((ARENA - y) / dy);
    } else if dy < -1e-12 {
        t = t.min(-y / dy);
    }
    t
}

/// The eight readings at a pose, from the robot's rim: 1 at the rim, falling off
/// exponentially, 0 beyond [`RANGE`].
fn readings(p: Pose, rng: &mut SmallRng, out: &mut [f64]) {
    for (o, a) in out.iter_mut().zip(SENSOR_ANGLES) {
        let d = ray(p.x, p.y, p.h + a.to_radians()) - RADIUS;
        *o = if d < RANGE {
            let v = (-d / 20.0).exp() + SENSOR_NOISE * gauss(rng);
            v.clamp(0.0, 1.0)
        } else {
            0.0
        };
    }
}

fn gauss(rng: &mut SmallRng) -> f64 {
    rng.sample::<f64, _>(StandardNormal)
}

/// Angle wrapped into (−π, π].
fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let r = a.rem_euclid(t);
    if r > std::f64::consts::PI {
        r - t
    } else {
        r
    }
}

/// The nearest wall: its distance from the centre and the direction pointing into it.
fn nearest_wall(p: Pose) -> (f64, f64) {
    use std::f64::consts::{FRAC_PI_2, PI};
    [
        (p.x, PI),
        (ARENA - p.x, 0.0),
        (p.y, -FRAC_PI_2),
        (ARENA - p.y, FRAC_PI_2),
    ]
    .into_iter()
    .min_by(|a, b| a.0.total_cmp(&b.0))
    .unwrap_or((ARENA, 0.0))
}

/// A wandering operator picks a new goal when the robot is this close to its goal, mm.
pub const GOAL_REACHED: f64 = 40.0;

/// A goal anywhere the robot can be.
fn random_goal(rng: &mut SmallRng) -> (f64, f64) {
    let m = RADIUS + 5.0;
    (
        rng.random_range(m..ARENA - m),
        rng.random_range(m..ARENA - m),
    )
}

/// What a careful operator who sees the whole arena does: (forward, turn); a wandering one
/// roams toward `goal`.
fn policy(b: Behaviour, p: Pose, goal: (f64, f64)) -> (f64, f64) {
    let (d, into) = nearest_wall(p);
    let gap = d - RADIUS;
    match b {
        Behaviour::WallFollowing => {
            // The wall on the right means heading along it with `into` at −90°.
            let along = wrap(into + std::f64::consts::FRAC_PI_2);
            if gap > RANGE {
                // Out of sight of every wall: head for the nearest one, turning right to meet it.
                let err = wrap(into - 0.6 - p.h);
                (1.0, (1.2 * err).clamp(-1.0, 1.0))
            } else {
                let err = wrap(along - p.h) + 0.03 * (gap - BAND);
                let turn = (1.5 * err).clamp(-1.0, 1.0);
                (1.0 - 0.5 * turn.abs(), turn)
            }
        }
        Behaviour::Wandering => {
            let facing = wrap(into - p.h);
            if gap < RANGE && facing.abs() < 1.9 {
                // A wall ahead or beside: turn away from it, slowing the closer it is.
                let away = if facing >= 0.0 { -1.0 } else { 1.0 };
                let urgency = (1.0 - gap / RANGE).clamp(0.0, 1.0);
                (0.4 + 0.6 * (1.0 - urgency), away * (0.3 + 0.7 * urgency))
            } else {
                // Roam: a gentle curve toward a goal the sensors cannot see, so the same
                // all-zero state gets every turn; a new goal each time one is reached keeps a
                // clean robot crossing the arena (toward a fixed point it would circle it,
                // seeing no wall, unlike any noisy one).
                let bearing = (goal.1 - p.y).atan2(goal.0 - p.x);
                (1.0, (0.5 * wrap(bearing - p.h)).clamp(-0.4, 0.4))
            }
        }
    }
}

/// One step of the robot under (forward, turn); it slides along a wall rather than pass it.
fn advance(p: &mut Pose, (v, w): (f64, f64)) {
    p.h = wrap(p.h + TURN * w);
    let lo = RADIUS;
    let hi = ARENA - RADIUS;
    p.x = (p.x + STEP * v * p.h.cos()).clamp(lo, hi);
    p.y = (p.y + STEP * v * p.h.sin()).clamp(lo, hi);
}

/// AR(1) noise of stationary standard deviation `sigma`.
struct Ar1 {
    value: f64,
    sigma: f64,
}

impl Ar1 {
    fn new(sigma: f64, rng: &mut SmallRng) -> Self {
        Self {
            value: sigma * gauss(rng),
            sigma,
        }
    }
    fn next(&mut self, rng: &mut SmallRng) -> f64 {
        let innovation = (1.0 - AR_RHO * AR_RHO).sqrt() * self.sigma;
        self.value = AR_RHO * self.value + innovation * gauss(rng);
        self.value
    }
}

/// One episode's rows: sensors (8 per row) and actions (2 per row).
pub(crate) fn episode(
    kind: Kind,
    b: Behaviour,
    len: usize,
    rng: &mut SmallRng,
) -> (Vec<f64>, Vec<f64>) {
    let margin = RADIUS + 5.0;
    let mut p = Pose {
        x: rng.random_range(margin..ARENA - margin),
        y: rng.random_range(margin..ARENA - margin),
        h: rng.random_range(-std::f64::consts::PI..std::f64::consts::PI),
    };
    let sigma = match kind {
        Kind::Graded(s) => s,
        _ => 0.0,
    };
    let mut noise = [Ar1::new(sigma, rng), Ar1::new(sigma, rng)];
    // The careless operator's own smooth, state-free actions.
    let mut wander = [Ar1::new(0.35, rng), Ar1::new(0.6, rng)];
    let mut drift = [rng.random_range(0.0..1.0), rng.random_range(0.0..1.0)];
    let stuck = rng.random_range(0.2..0.9);
    let mut goal = random_goal(rng);
    let (mut sensors, mut actions) = (Vec::with_capacity(len * 8), Vec::with_capacity(len * 2));
    let mut s = [0.0; 8];
    for _ in 0..len {
        readings(p, rng, &mut s);
        if kind == Kind::Decoupled {
            for d in drift.iter_mut() {
                *d = (*d + 0.04 * gauss(rng)).clamp(0.0, 1.0);
            }
            s[DECOUPLED[0]] = drift[0];
            s[DECOUPLED[1]] = drift[1];
            s[DECOUPLED[2]] = stuck;
        }
        if (p.x - goal.0).hypot(p.y - goal.1) < GOAL_REACHED {
            goal = random_goal(rng);
        }
        let (v, w) = match kind {
            Kind::IgnoresState => (0.6 + wander[0].next(rng), wander[1].next(rng)),
            _ => {
                let (v, w) = policy(b, p, goal);
                (v + noise[0].next(rng), w + noise[1].next(rng))
            }
        };
        let a = (v.clamp(-1.0, 1.0), w.clamp(-1.0, 1.0));
        sensors.extend_from_slice(&s);
        actions.extend_from_slice(&[a.0, a.1]);
        advance(&mut p, a);
    }
    (sensors, actions)
}

/// A data set of seven operators' episodes, in shuffled order, and the truth about each
/// episode (by episode index).
pub fn generate(seed: u64, size: Size) -> (Table, Vec<Truth>) {
    let mut rng = SmallRng::seed_from_u64(seed);
    let mut plan: Vec<Truth> = Vec::new();
    for (operator, kind) in operators().into_iter().enumerate() {
        for e in 0..size.episodes_per_operator {
            let behaviour = if e % 2 == 0 {
                Behaviour::WallFollowing
            } else {
                Behaviour::Wandering
            };
            plan.push(Truth {
                operator,
                kind,
                behaviour,
            });
        }
    }
    // Fisher–Yates: the episodes' order says nothing about who made them.
    for i in (1..plan.len()).rev() {
        let j = rng.random_range(0..=i);
        plan.swap(i, j);
    }
    let mut t = Table {
        sensor_names: (1..=8).map(|i| format!("s{i}")).collect(),
        action_names: vec!["forward".into(), "turn".into()],
        operator: Some(Vec::new()),
        operator_names: (0..operators().len())
            .map(|o| char::from(b'A' + o as u8).to_string())
            .collect(),
        ..Table::default()
    };
    for (e, truth) in plan.iter().enumerate() {
        let len = rng.random_range(size.lengths.0..=size.lengths.1);
        let (s, a) = episode(truth.kind, truth.behaviour, len, &mut rng);
        t.episode_names.push(format!("ep{e:03}"));
        t.sensors.extend(s);
        t.actions.extend(a);
        let first = t.source_row.len();
        for k in 0..len {
            t.episode.push(e as u32);
            t.source_row.push(first + k + 1);
        }
        if let Some(ops) = t.operator.as_mut() {
            ops.extend(std::iter::repeat_n(truth.operator as u32, len));
        }
    }
    (t, plan)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small() -> Size {
        Size {
            episodes_per_operator: 2,
            lengths: (60, 120),
        }
    }

    #[test]
    fn the_same_seed_gives_the_same_data_and_another_seed_other_data() {
        let (a, ta) = generate(5, small());
        let (b, tb) = generate(5, small());
        assert_eq!((&a, &ta), (&b, &tb));
        let (c, _) = generate(6, small());
        assert_ne!(a.sensors, c.sensors);
    }

    #[test]
    fn episodes_vary_in_length_are_shuffled_and_every_operator_teaches_both_behaviours() {
        let (t, truth) = generate(3, Size::default());
        assert_eq!(truth.len(), 42);
        let mut len = vec![0usize; truth.len()];
        for &e in &t.episode {
            len[e as usize] += 1;
        }
        assert!(len.iter().all(|&n| (LENGTHS.0..=LENGTHS.1).contains(&n)));
        assert!(len.iter().max() > len.iter().min());
        let ops: Vec<usize> = truth.iter().map(|x| x.operator).collect();
        let mut sorted = ops.clone();
        sorted.sort_unstable();
        assert_ne!(ops, sorted, "episodes in operator order");
        for o in 0..7 {
            for b in [Behaviour::WallFollowing, Behaviour::Wandering] {
                assert!(truth.iter().any(|x| x.operator == o && x.behaviour == b));
            }
        }
        assert_eq!(t.operator.as_ref().map(Vec::len), Some(t.len()));
    }

    #[test]
    fn far_from_walls_every_reading_is_zero() {
        // Aliasing is the point: a good share of the rows sees nothing at all.
        let (t, _) = generate(4, Size::default());
        let blind = t
            .sensors
            .chunks_exact(8)
            .filter(|s| s.iter().all(|&v| v == 0.0))
            .count();
        let share = blind as f64 / t.len() as f64;
        assert!((0.05..0.8).contains(&share), "{share}");
    }

    #[test]
    fn the_decoupled_operators_stuck_sensor_never_moves() {
        let (t, truth) = generate(8, small());
        let mut moving = 0;
        for (e, x) in truth.iter().enumerate() {
            let s6: Vec<f64> = t
                .sensors
                .chunks_exact(8)
                .zip(&t.episode)
                .filter(|(_, &ep)| ep as usize == e)
                .map(|(s, _)| s[DECOUPLED[2]])
                .collect();
            let constant = s6.iter().all(|&v| v == s6[0]);
            if x.kind == Kind::Decoupled {
                assert!(constant && (0.2..0.9).contains(&s6[0]), "{x:?}");
            } else {
                moving += usize::from(!constant);
            }
        }
        assert!(moving > 0, "no healthy s6 ever moved");
    }

    #[test]
    fn ar1_noise_is_smooth_and_of_the_stated_size() {
        let mut rng = SmallRng::seed_from_u64(1);
        let mut n = Ar1::new(0.2, &mut rng);
        let v: Vec<f64> = (0..40_000).map(|_| n.next(&mut rng)).collect();
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / v.len() as f64;
        let lag: f64 = v
            .windows(2)
            .map(|w| (w[0] - mean) * (w[1] - mean))
            .sum::<f64>()
            / (v.len() - 1) as f64;
        assert!((var.sqrt() - 0.2).abs() < 0.02, "{}", var.sqrt());
        assert!((lag / var - AR_RHO).abs() < 0.02, "{}", lag / var);
    }

    #[test]
    fn rays_meet_the_walls_where_geometry_says() {
        assert!((ray(100.0, 200.0, 0.0) - 300.0).abs() < 1e-9);
        assert!((ray(100.0, 200.0, std::f64::consts::PI) - 100.0).abs() < 1e-9);
        let diagonal = ray(200.0, 200.0, std::f64::consts::FRAC_PI_4);
        assert!((diagonal - 200.0 * 2f64.sqrt()).abs() < 1e-9);
    }
}
