//! The eight Khepera IR proximity sensors: layout, response curve and noise.
//!
//! Numbering follows Fig. 3 of the paper: sensors 1–6 across the front from left to right,
//! 7–8 at the back (right, left). Index `i` in a [`Readings`] array is sensor `i + 1`.
//!
//! Response curve: Enki's Khepera model (Magnenat et al., the Enki simulator's
//! `IRSensor` for the Khepera) reads `1100·exp(−d/25 mm)`; we keep its exponential fall-off
//! and decay length but shift and scale it so that it reads exactly 1023 against the sensor
//! and falls to 0 at the 50 mm range, as the real sensor does:
//! `r(d) = 1023·(exp(−d/λ) − exp(−R/λ)) / (1 − exp(−R/λ))` for `d ≤ R`, else 0.
//! Each sensor casts several rays over its cone, weighted by a raised-cosine lobe, and the
//! noise is Enki's ±3 % on each ray's distance plus additive Gaussian flicker on the reading,
//! clamped to 0..=1023.

use rand::{Rng, RngExt};
use rand_distr::StandardNormal;

use crate::fan::{Fan, LANES};
use crate::geometry::{Segment, Vec2};
use crate::params::{SensorParams, MAX_RAYS};
use crate::wall::Wall;

/// Number of IR sensors.
pub const SENSOR_COUNT: usize = 8;
/// Highest reading.
pub const MAX_READING: f64 = crate::khepera::MAX_READING;

/// One reading per sensor, 0..=1023, high when close.
pub type Readings = [f64; SENSOR_COUNT];

/// Where each sensor sits on the body (angle from the heading, degrees, counter-clockwise
/// positive) and which way it looks.
#[derive(Debug, Clone, Copy)]
pub struct SensorMount {
    /// Angle of the sensor's position on the body rim, from the heading.
    pub position_deg: f64,
    /// Direction the sensor looks, from the heading.
    pub direction_deg: f64,
}

/// The Khepera layout: 1 at +90° (left), 2 at +45°, 3 at +10°, 4 at −10°, 5 at −45°, 6 at −90°
/// (right), 7 back right and 8 back left, both looking backwards.
pub const MOUNTS: [SensorMount; SENSOR_COUNT] = [
    SensorMount {
        position_deg: 90.0,
        direction_deg: 90.0,
    },
    SensorMount {
        position_deg: 45.0,
        direction_deg: 45.0,
    },
    SensorMount {
        position_deg: 10.0,
        direction_deg: 10.0,
    },
    SensorMount {
        position_deg: -10.0,
        direction_deg: -10.0,
    },
    SensorMount {
        position_deg: -45.0,
        direction_deg: -45.0,
    },
    SensorMount {
        position_deg: -90.0,
        direction_deg: -90.0,
    },
    SensorMount {
        position_deg: -160.0,
        direction_deg: 180.0,
    },
    SensorMount {
        position_deg: 160.0,
        direction_deg: 180.0,
    },
];

/// The noiseless response at distance `d` mm from the sensor.
pub fn response(params: &SensorParams, d: f64) -> f64 {
    Curve::new(params).at(d)
}

/// The response curve with its floor `exp(−R/λ)` computed once, so that a reading costs one
/// exponential per ray instead of two.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Curve {
    range_mm: f64,
    decay_mm: f64,
    floor: f64,
    /// `1 − floor`.
    span: f64,
}

impl Curve {
    fn new(params: &SensorParams) -> Self {
        let floor = (-params.range_mm / params.decay_mm).exp();
        Self {
            range_mm: params.range_mm,
            decay_mm: params.decay_mm,
            floor,
            span: 1.0 - floor,
        }
    }

    fn at(&self, d: f64) -> f64 {
        if !(0.0..=self.range_mm).contains(&d) {
            return 0.0;
        }
        MAX_READING * ((-d / self.decay_mm).exp() - self.floor) / self.span
    }
}

/// Offset (radians) and weight of ray `i` of `n` over a cone of half angle `half` radians.
fn ray(i: u32, n: u32, half: f64) -> (f64, f64) {
    if n <= 1 {
        return (0.0, 1.0);
    }
    let t = i as f64 / (n - 1) as f64 * 2.0 - 1.0; // −1 ..= 1
    let w = (std::f64::consts::FRAC_PI_4 * t).cos().powi(2);
    (t * half, w)
}

/// Sensor positions and ray directions in the body frame (heading along +x), with the ray
/// weights normalised to sum to 1. Computed once per parameter set so that sensing needs one
/// rotation per ray instead of a sine and cosine.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct SensorGeometry {
    rays: u32,
    cone_half_angle_deg: f64,
    body_radius: f64,
    curve: Curve,
    /// Every ray of every sensor, from its sensor's place on the rim.
    body: Fan,
    weights: [f64; MAX_RAYS as usize],
}

impl SensorGeometry {
    /// The geometry for `params` on a body of radius `body_radius`.
    /// `params` have passed [`crate::SimParams::validate`], so `rays` is within 1..=MAX_RAYS.
    pub(crate) fn new(params: &SensorParams, body_radius: f64) -> Self {
        let n = params.rays;
        let half = params.cone_half_angle_deg.to_radians();
        let mut weights = [0.0; MAX_RAYS as usize];
        let mut dirs = [[Vec2::default(); MAX_RAYS as usize]; SENSOR_COUNT];
        let mut origins = [Vec2::default(); SENSOR_COUNT];
        let total: f64 = (0..n).map(|i| ray(i, n, half).1).sum();
        for i in 0..n {
            weights[i as usize] = ray(i, n, half).1 / total;
        }
        for (s, mount) in MOUNTS.iter().enumerate() {
            origins[s] = Vec2::from_angle(mount.position_deg.to_radians()).scale(body_radius);
            for i in 0..n {
                dirs[s][i as usize] =
                    Vec2::from_angle(mount.direction_deg.to_radians() + ray(i, n, half).0);
            }
        }
        Self {
            rays: n,
            cone_half_angle_deg: params.cone_half_angle_deg,
            body_radius,
            curve: Curve::new(params),
            body: Fan::from_body(&origins, &dirs, n as usize),
            weights,
        }
    }

    /// Whether this geometry was built for `params` and `body_radius`.
    pub(crate) fn matches(&self, params: &SensorParams, body_radius: f64) -> bool {
        self.rays == params.rays
            && self.cone_half_angle_deg == params.cone_half_angle_deg
            && self.body_radius == body_radius
            && self.curve.range_mm == params.range_mm
            && self.curve.decay_mm == params.decay_mm
    }
}

/// Reads all sensors of a robot at `(pos, heading)` against the walls `near` (indices into
/// `walls`, a superset of those that can be within range), using `fan` as scratch for the
/// rays placed at the pose. Allocates nothing.
///
/// The geometry comes first, every ray against every wall at once ([`Fan::cast`]); then the
/// noise, drawn sensor by sensor and ray by ray in the same order as a ray-by-ray scan would
/// draw it: one uniform for each ray that meets a wall, then one normal for the sensor.
/// With no wall near, no ray can hit and the heading's sine and cosine are not needed.
#[allow(clippy::too_many_arguments)]
pub(crate) fn read<R: Rng + ?Sized>(
    params: &SensorParams,
    geom: &SensorGeometry,
    walls: &[Wall],
    near: &[u32],
    pos: Vec2,
    heading: f64,
    rng: &mut R,
    fan: &mut Fan,
    out: &mut Readings,
) {
    let range = params.range_mm;
    let n = geom.rays as usize;
    // Only the lanes in use are cleared: clearing all of them cost 3 % of a robot-step.
    let mut nearest = [0.0; LANES];
    let nearest = &mut nearest[..SENSOR_COUNT * n];
    nearest.fill(f64::INFINITY);
    if !near.is_empty() {
        let (sin, cos) = heading.sin_cos();
        geom.body.place(pos, sin, cos, fan);
        for &k in near {
            fan.cast(&walls[k as usize], range, nearest);
        }
    }
    for (slot, hits) in out.iter_mut().zip(nearest.chunks_exact(n)) {
        let mut total = 0.0;
        for (&t, &weight) in hits.iter().zip(&geom.weights) {
            if t.is_finite() {
                let d = if params.distance_noise > 0.0 {
                    t * (1.0 + params.distance_noise * (2.0 * rng.random::<f64>() - 1.0))
                } else {
                    t
                };
                total += weight * geom.curve.at(d);
            }
        }
        if params.reading_noise_sd > 0.0 {
            total += params.reading_noise_sd * rng.sample::<f64, _>(StandardNormal);
        }
        *slot = total.clamp(0.0, MAX_READING);
    }
}

/// The central ray of each sensor for drawing: from the sensor on the body rim to where it
/// meets a wall, or to the end of its range.
pub fn central_rays(
    walls: &[Segment],
    pos: Vec2,
    heading: f64,
    body_radius: f64,
    range: f64,
) -> [(Vec2, Vec2); SENSOR_COUNT] {
    let mut out = [(Vec2::default(), Vec2::default()); SENSOR_COUNT];
    for (s, mount) in MOUNTS.iter().enumerate() {
        let origin = pos
            .plus(Vec2::from_angle(heading + mount.position_deg.to_radians()).scale(body_radius));
        let dir = Vec2::from_angle(heading + mount.direction_deg.to_radians());
        let t = walls
            .iter()
            .filter_map(|w| w.ray_hit(origin, dir, range))
            .fold(range, f64::min);
        out[s] = (origin, origin.plus(dir.scale(t)));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn response_is_full_at_contact_and_zero_at_range() {
        let p = SensorParams::default();
        assert!((response(&p, 0.0) - MAX_READING).abs() < 1e-9);
        assert!(response(&p, p.range_mm).abs() < 1e-9);
        assert_eq!(response(&p, p.range_mm + 1.0), 0.0);
    }

    #[test]
    fn response_falls_monotonically() {
        let p = SensorParams::default();
        let mut last = f64::INFINITY;
        for i in 0..=50 {
            let r = response(&p, i as f64);
            assert!(r < last);
            last = r;
        }
    }

    #[test]
    fn ray_weights_peak_at_the_axis() {
        let (o0, w0) = ray(0, 3, 0.2);
        let (o1, w1) = ray(1, 3, 0.2);
        assert!((o0 + 0.2).abs() < 1e-12 && o1.abs() < 1e-12);
        assert!(w1 > w0);
    }
}
