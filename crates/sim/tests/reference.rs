//! The fast simulator against a straightforward one, bit for bit.
//!
//! The oracle below is the simulator written without any of the speed-ups: every ray is cast
//! against every wall with the two divisions, the sensor geometry is recomputed from the mounts
//! at every reading, and every wall is tested for collisions at every push. It performs the
//! same floating-point operations in the same order where a value is kept, so culling walls,
//! reusing numerators, skipping divisions on sure misses and caching wall lists must leave
//! every reading, pose and tick report unchanged to the last bit, over random arenas, poses,
//! sensor parameters and commands. The oracle's ray cast is itself checked against
//! [`Segment::ray_hit`] on single walls, where rounding at the wall's ends decides.

use std::f64::consts::{FRAC_PI_4, TAU};

use coherence_sim::sensors::response;
use coherence_sim::{
    Arena, Pose, Readings, Robot, Segment, SimParams, TickReport, Vec2, WheelCommand,
    BODY_RADIUS_MM, MOUNTS,
};
use proptest::prelude::*;
use rand::rngs::SmallRng;
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;

/// The ray cast by its definition: both divisions, then the range tests.
fn ray_hit(s: &Segment, origin: Vec2, dir: Vec2, max: f64) -> Option<f64> {
    let e = s.b.minus(s.a);
    let denom = dir.cross(e);
    if denom.abs() < 1e-12 {
        return None;
    }
    let ao = s.a.minus(origin);
    let t = ao.cross(e) / denom;
    let u = ao.cross(dir) / denom;
    ((0.0..=max).contains(&t) && (0.0..=1.0).contains(&u)).then_some(t)
}

fn point() -> impl Strategy<Value = Vec2> {
    (-1000.0..1000.0f64, -1000.0..1000.0f64).prop_map(|(x, y)| Vec2::new(x, y))
}

proptest! {
    // Rays from points near a wall, including ones through its ends, where rounding decides.
    #[test]
    fn ray_hit_equals_the_divisions(a in point(), b in point(), o in point(),
                                    angle in -4.0..4.0f64, end in 0usize..3, max in 0.0..2000.0f64) {
        let s = Segment::new(a, b);
        let dir = match end {
            0 => Vec2::from_angle(angle),
            // Aimed exactly at an end of the wall.
            1 => a.minus(o).scale(1.0 / a.minus(o).length()),
            _ => b.minus(o).scale(1.0 / b.minus(o).length()),
        };
        prop_assume!(dir.x.is_finite() && dir.y.is_finite());
        let want = ray_hit(&s, o, dir, max);
        prop_assert_eq!(s.ray_hit(o, dir, max).map(f64::to_bits), want.map(f64::to_bits));
    }
}

/// Offset (radians) and raw weight of ray `i` of `n` over a cone of half angle `half`.
fn ray(i: u32, n: u32, half: f64) -> (f64, f64) {
    if n <= 1 {
        return (0.0, 1.0);
    }
    let t = i as f64 / (n - 1) as f64 * 2.0 - 1.0;
    (t * half, (FRAC_PI_4 * t).cos().powi(2))
}

/// The eight readings at `pose`, every ray against every wall.
fn sense(arena: &Arena, p: &SimParams, pose: Pose, rng: &mut SmallRng) -> Readings {
    let s = &p.sensor;
    let (n, half) = (s.rays, s.cone_half_angle_deg.to_radians());
    let total_weight: f64 = (0..n).map(|i| ray(i, n, half).1).sum();
    let (sin, cos) = pose.heading.sin_cos();
    let rotate = |v: Vec2| Vec2::new(v.x * cos - v.y * sin, v.x * sin + v.y * cos);
    let mut out = [0.0; 8];
    for (slot, mount) in out.iter_mut().zip(MOUNTS.iter()) {
        let rim = Vec2::from_angle(mount.position_deg.to_radians()).scale(BODY_RADIUS_MM);
        let origin = pose.position().plus(rotate(rim));
        let mut total = 0.0;
        for i in 0..n {
            let (offset, weight) = ray(i, n, half);
            let dir = rotate(Vec2::from_angle(mount.direction_deg.to_radians() + offset));
            let nearest = arena
                .walls()
                .iter()
                .filter_map(|w| ray_hit(w, origin, dir, s.range_mm))
                .fold(f64::INFINITY, f64::min);
            if nearest.is_finite() {
                let d = if s.distance_noise > 0.0 {
                    nearest * (1.0 + s.distance_noise * (2.0 * rng.random::<f64>() - 1.0))
                } else {
                    nearest
                };
                total += weight / total_weight * response(s, d);
            }
        }
        if s.reading_noise_sd > 0.0 {
            total += s.reading_noise_sd * rng.sample::<f64, _>(StandardNormal);
        }
        *slot = total.clamp(0.0, 1023.0);
    }
    out
}

/// One control tick from `pose`, every wall tested at every push.
fn step(arena: &Arena, p: &SimParams, pose: Pose, cmd: WheelCommand) -> (Pose, TickReport) {
    let max = p.max_speed_units;
    let left = cmd.left.clamp(-max, max) * p.speed_unit_mm_s;
    let right = cmd.right.clamp(-max, max) * p.speed_unit_mm_s;
    let (v, omega) = (0.5 * (left + right), (right - left) / p.wheel_base_mm);
    let h = p.dt_s / p.substeps as f64;
    let mut report = TickReport::default();
    let mut pos = pose.position();
    let mut dir = Vec2::from_angle(pose.heading + 0.5 * omega * h);
    let (turn_sin, turn_cos) = (omega * h).sin_cos();
    for _ in 0..p.substeps {
        let start = pos;
        let mut next = pos.plus(dir.scale(v * h));
        let mut clear = false;
        for _ in 0..4 {
            let mut pushed = false;
            for w in arena.walls() {
                let c = w.closest_point(next);
                let away = next.minus(c);
                let d = away.length();
                if d < BODY_RADIUS_MM {
                    report.collided = true;
                    pushed = true;
                    if d > 0.0 {
                        next = c.plus(away.scale((BODY_RADIUS_MM + 1e-7) / d));
                    }
                }
            }
            if !pushed {
                clear = true;
                break;
            }
        }
        if !clear {
            next = start;
        }
        report.travelled_mm += next.minus(start).length();
        pos = next;
        dir = Vec2::new(
            dir.x * turn_cos - dir.y * turn_sin,
            dir.x * turn_sin + dir.y * turn_cos,
        );
    }
    let end = Pose::new(pos.x, pos.y, pose.heading + omega * p.dt_s);
    (end, report)
}

/// A ring of `radii.len()` corners around `(cx, cy)` at evenly spread, jittered angles.
fn ring(cx: f64, cy: f64, radii: &[f64], jitter: &[f64], turn: f64) -> String {
    let n = radii.len();
    let mut corners: Vec<String> = (0..n)
        .map(|k| {
            let a = turn + TAU * (k as f64 + 0.3 * jitter[k]) / n as f64;
            format!("[{}, {}]", cx + radii[k] * a.cos(), cy + radii[k] * a.sin())
        })
        .collect();
    corners.push(corners[0].clone());
    corners.join(", ")
}

/// A random arena: a jittered convex boundary of radius about `r` with a small obstacle in
/// the middle, one start between them. The obstacle stays within 0.3 r of the centre and the
/// boundary beyond 0.54 r, so the rings never touch and the start has room.
fn random_arena() -> impl Strategy<Value = Arena> {
    (
        300.0..1500.0f64,
        (-2000.0..2000.0f64, -2000.0..2000.0f64),
        prop::collection::vec((0.8..1.2f64, -1.0..1.0f64), 5..10),
        prop::collection::vec((0.1..0.3f64, -1.0..1.0f64), 3..7),
        -3.2..3.2f64,
    )
        .prop_map(|(r, (cx, cy), outer, inner, turn)| {
            let (o_r, o_j): (Vec<f64>, Vec<f64>) = outer.iter().map(|&(a, b)| (a * r, b)).unzip();
            let (i_r, i_j): (Vec<f64>, Vec<f64>) = inner.iter().map(|&(a, b)| (a * r, b)).unzip();
            let text = format!(
                "name = \"random\"\ncenter = [{cx}, {cy}]\nouter = [{}]\n\n[[obstacle]]\npoints = [{}]\n\n[[start]]\nx = {}\ny = {cy}\nheading_deg = 90.0\n",
                ring(cx, cy, &o_r, &o_j, 0.0),
                ring(cx, cy, &i_r, &i_j, turn),
                cx + 0.42 * r,
            );
            Arena::from_toml_str(&text, "random arena").expect("the rings are kept apart")
        })
}

/// A built-in arena or a random one.
fn any_arena() -> impl Strategy<Value = Arena> {
    prop_oneof![
        1 => Just(Arena::builtin("paper").expect("built-in")),
        1 => Just(Arena::builtin("maze").expect("built-in")),
        3 => random_arena(),
    ]
}

/// Sensor cones from one ray to the most, ranges shorter and longer than the default, with and
/// without noise.
fn any_params() -> impl Strategy<Value = SimParams> {
    (
        1..=9u32,
        1.0..40.0f64,
        10.0..150.0f64,
        any::<bool>(),
        1..8u32,
    )
        .prop_map(|(rays, cone, range, noise, substeps)| {
            let mut p = SimParams {
                substeps,
                ..SimParams::default()
            };
            p.sensor.rays = rays;
            p.sensor.cone_half_angle_deg = cone;
            p.sensor.range_mm = range;
            if !noise {
                p.sensor = p.sensor.noiseless();
            }
            p
        })
}

/// Compares a fast robot with the oracle over `ticks` ticks of random commands.
fn agree(arena: &Arena, p: &SimParams, start: Pose, seed: u64, ticks: usize) {
    let config = p.validate().expect("the strategies keep parameters valid");
    let mut commands = SmallRng::seed_from_u64(seed ^ 0x5eed);
    let (mut fast_rng, mut ref_rng) =
        (SmallRng::seed_from_u64(seed), SmallRng::seed_from_u64(seed));
    let mut robot = Robot::new(start, arena);
    let mut pose = start;
    let mut readings = [0.0; 8];
    for tick in 0..ticks {
        // Sensing is skipped now and then, so that a tick also gathers walls on its own.
        if commands.random::<f64>() < 0.9 {
            robot.sense(arena, &config, &mut fast_rng, &mut readings);
            let want = sense(arena, p, pose, &mut ref_rng);
            let bits = |r: &Readings| r.map(f64::to_bits);
            assert_eq!(
                bits(&readings),
                bits(&want),
                "readings at tick {tick}, {pose:?}"
            );
        }
        let cmd = WheelCommand::new(
            commands.random_range(-25.0..25.0),
            commands.random_range(-25.0..25.0),
        );
        let got = robot.step(arena, &config, cmd);
        let (next, want) = step(arena, p, pose, cmd);
        pose = next;
        let seen = robot.pose();
        assert_eq!(
            [seen.x, seen.y, seen.heading].map(f64::to_bits),
            [pose.x, pose.y, pose.heading].map(f64::to_bits),
            "pose after tick {tick}"
        );
        assert_eq!(got.collided, want.collided, "collision at tick {tick}");
        assert_eq!(got.travelled_mm.to_bits(), want.travelled_mm.to_bits());
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// From the arena's start and from random poses anywhere in its bounds (touching or
    /// overlapping walls included), the fast simulator and the oracle agree bit for bit.
    #[test]
    fn fast_path_matches_the_oracle_bit_for_bit(
        arena in any_arena(),
        params in any_params(),
        (fx, fy, heading) in (0.0..1.0f64, 0.0..1.0f64, -4.0..4.0f64),
        seed in any::<u64>(),
    ) {
        agree(&arena, &params, arena.starts()[0], seed, 60);
        let (lo, hi) = arena.bounds();
        let at = Pose::new(lo.x + fx * (hi.x - lo.x), lo.y + fy * (hi.y - lo.y), heading);
        if arena.contains(at.position()) {
            agree(&arena, &params, at, seed.wrapping_add(1), 60);
        }
    }
}
