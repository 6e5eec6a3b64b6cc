//! Every ray of the eight sensors cast at once: one lane per ray, each wall tested against
//! all lanes in one loop without a branch, so that the compiler turns the loop into vector
//! instructions instead of a chain of hard-to-predict jumps.
//!
//! A lane computes exactly what [`crate::Segment::ray_hit`] defines, the same floating-point
//! operations in the same order (`denom = dir × e`, `t = ((a − o) × e) / denom`,
//! `u = ((a − o) × dir) / denom`, a hit when `|denom| ≥ 1e-12`, `0 ≤ t ≤ max` and
//! `0 ≤ u ≤ 1`), so each lane's nearest hit is the one a scan of the walls finds. Walls
//! that cannot be within range cost a wasted lane test instead of a mispredicted jump: a
//! wall missed by every ray only ever yields "no hit".

use crate::geometry::Vec2;
use crate::params::MAX_RAYS;
use crate::sensors::SENSOR_COUNT;
use crate::wall::Wall;

/// Lanes for the most rays all sensors can cast together.
pub(crate) const LANES: usize = SENSOR_COUNT * MAX_RAYS as usize;

/// Ray origins and unit directions, one lane per ray (sensor-major: the rays of sensor `s`
/// are lanes `s·n .. (s+1)·n` for `n` rays per sensor), as separate coordinate arrays so
/// that a loop over lanes loads whole vectors.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Fan {
    len: usize,
    ox: [f64; LANES],
    oy: [f64; LANES],
    dx: [f64; LANES],
    dy: [f64; LANES],
}

impl Default for Fan {
    /// No rays.
    fn default() -> Self {
        Self {
            len: 0,
            ox: [0.0; LANES],
            oy: [0.0; LANES],
            dx: [0.0; LANES],
            dy: [0.0; LANES],
        }
    }
}

impl Fan {
    /// The fan of `origins[s]` and `dirs[s][..n]` for every sensor `s`, in the body frame.
    pub(crate) fn from_body(
        origins: &[Vec2; SENSOR_COUNT],
        dirs: &[[Vec2; MAX_RAYS as usize]; SENSOR_COUNT],
        n: usize,
    ) -> Self {
        let mut fan = Self {
            len: SENSOR_COUNT * n,
            ..Self::default()
        };
        let lanes = origins
            .iter()
            .zip(dirs)
            .flat_map(|(&o, ds)| ds[..n].iter().map(move |&d| (o, d)));
        for (j, (o, d)) in lanes.enumerate() {
            (fan.ox[j], fan.oy[j]) = (o.x, o.y);
            (fan.dx[j], fan.dy[j]) = (d.x, d.y);
        }
        fan
    }

    /// Writes into `out` this body-frame fan rotated by the heading whose sine and cosine are
    /// given and moved to `pos`: each origin `pos + R·o`, each direction `R·d`, computed as
    /// `(x·cos − y·sin, x·sin + y·cos)` like every other rotation of the crate. `out` is
    /// scratch kept by the robot, so no lane is cleared that is not written.
    pub(crate) fn place(&self, pos: Vec2, sin: f64, cos: f64, out: &mut Fan) {
        let n = self.len;
        out.len = n;
        for j in 0..n {
            let (x, y) = (self.ox[j], self.oy[j]);
            out.ox[j] = pos.x + (x * cos - y * sin);
            out.oy[j] = pos.y + (x * sin + y * cos);
            let (x, y) = (self.dx[j], self.dy[j]);
            out.dx[j] = x * cos - y * sin;
            out.dy[j] = x * sin + y * cos;
        }
    }

    /// Lowers `nearest[j]` to the distance at which ray `j` meets `wall`, if it meets it within
    /// `max`; `nearest` has one entry per ray.
    #[inline]
    // The range tests are spelt out so that each is joined by `&`, not by `contains`' `&&`.
    #[allow(clippy::manual_range_contains)]
    pub(crate) fn cast(&self, wall: &Wall, max: f64, nearest: &mut [f64]) {
        let (ax, ay, ex, ey) = (wall.a.x, wall.a.y, wall.e.x, wall.e.y);
        let n = self.len;
        assert_eq!(nearest.len(), n, "one distance per ray");
        let lanes = self.ox[..n]
            .iter()
            .zip(&self.oy[..n])
            .zip(self.dx[..n].iter().zip(&self.dy[..n]))
            .zip(nearest.iter_mut());
        for (((&ox, &oy), (&dx, &dy)), best) in lanes {
            let (aox, aoy) = (ax - ox, ay - oy);
            let denom = dx * ey - dy * ex;
            let t = (aox * ey - aoy * ex) / denom;
            let u = (aox * dy - aoy * dx) / denom;
            // `&` rather than `&&`: every lane evaluates every test, so no test is a jump.
            let hit = (denom.abs() >= 1e-12)
                & (t >= 0.0)
                & (t <= max)
                & (u >= 0.0)
                & (u <= 1.0)
                & (t < *best);
            *best = if hit { t } else { *best };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Segment;
    use proptest::prelude::*;

    fn point() -> impl Strategy<Value = Vec2> {
        (-500.0..500.0f64, -500.0..500.0f64).prop_map(|(x, y)| Vec2::new(x, y))
    }

    proptest! {
        /// Each lane's nearest hit is the minimum of `Segment::ray_hit` over the walls, bit for
        /// bit, wherever the rays start and whichever way they point, ends of walls included.
        #[test]
        fn lanes_find_the_nearest_hit_of_a_scan(
            walls in prop::collection::vec((point(), point()), 1..6),
            rays in 1..=MAX_RAYS as usize,
            body in prop::collection::vec((point(), -4.0..4.0f64, any::<bool>()), SENSOR_COUNT),
            (pos, heading, max) in (point(), -4.0..4.0f64, 0.0..400.0f64),
        ) {
            let segs: Vec<Segment> = walls.iter().map(|&(a, b)| Segment::new(a, b)).collect();
            let mut origins = [Vec2::default(); SENSOR_COUNT];
            let mut dirs = [[Vec2::default(); MAX_RAYS as usize]; SENSOR_COUNT];
            for (s, &(o, angle, _)) in body.iter().enumerate() {
                origins[s] = o.scale(0.1);
                for (i, d) in dirs[s].iter_mut().enumerate() {
                    *d = Vec2::from_angle(angle + 0.1 * i as f64);
                }
            }
            let (sin, cos) = heading.sin_cos();
            let mut fan = Fan::default();
            Fan::from_body(&origins, &dirs, rays).place(pos, sin, cos, &mut fan);
            for (s, &(_, _, at_end)) in body.iter().enumerate() {
                // One ray aimed exactly at a wall's end, where rounding decides the hit.
                let j = s * rays;
                let to = segs[s % segs.len()].a.minus(Vec2::new(fan.ox[j], fan.oy[j]));
                if at_end && to.length() > 0.0 {
                    (fan.dx[j], fan.dy[j]) = (to.x / to.length(), to.y / to.length());
                }
            }
            let mut nearest = vec![f64::INFINITY; fan.len];
            for s in &segs {
                fan.cast(&Wall::of(s), max, &mut nearest);
            }
            for (j, got) in nearest.iter().enumerate() {
                let o = Vec2::new(fan.ox[j], fan.oy[j]);
                let d = Vec2::new(fan.dx[j], fan.dy[j]);
                let want = segs
                    .iter()
                    .filter_map(|w| w.ray_hit(o, d, max))
                    .fold(f64::INFINITY, f64::min);
                // Up to the sign of a zero distance, which the order of the walls may pick and
                // no reading tells apart.
                prop_assert_eq!(got.abs().to_bits(), want.abs().to_bits(), "lane {}", j);
            }
        }
    }
}
