//! Plane geometry in millimetres: points, wall segments, ray casts and distances.

use serde::{Deserialize, Serialize};

use crate::wall::Wall;

/// A point or vector in the arena plane, in millimetres.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Vec2 {
    /// x in mm.
    pub x: f64,
    /// y in mm.
    pub y: f64,
}

impl Vec2 {
    /// A point from its coordinates.
    pub const fn new(x: f64, y: f64) -> Self {
        Self { x, y }
    }
    /// The unit vector at `angle` radians from the x axis.
    pub fn from_angle(angle: f64) -> Self {
        let (s, c) = angle.sin_cos();
        Self { x: c, y: s }
    }
    /// Component-wise sum.
    pub fn plus(self, o: Self) -> Self {
        Self::new(self.x + o.x, self.y + o.y)
    }
    /// Component-wise difference.
    pub fn minus(self, o: Self) -> Self {
        Self::new(self.x - o.x, self.y - o.y)
    }
    /// Scaled by `k`.
    pub fn scale(self, k: f64) -> Self {
        Self::new(self.x * k, self.y * k)
    }
    /// Dot product.
    pub fn dot(self, o: Self) -> f64 {
        self.x * o.x + self.y * o.y
    }
    /// z component of the cross product.
    pub fn cross(self, o: Self) -> f64 {
        self.x * o.y - self.y * o.x
    }
    /// Euclidean length. (Arena coordinates are far from overflow, so the plain square root
    /// replaces `hypot`, which costs several times more on the hot path.)
    pub fn length(self) -> f64 {
        (self.x * self.x + self.y * self.y).sqrt()
    }
}

/// A straight wall from `a` to `b`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Segment {
    /// First end.
    pub a: Vec2,
    /// Second end.
    pub b: Vec2,
}

impl Segment {
    /// The segment between two points.
    pub const fn new(a: Vec2, b: Vec2) -> Self {
        Self { a, b }
    }

    /// Length in mm.
    pub fn length(&self) -> f64 {
        self.b.minus(self.a).length()
    }

    /// The point of the segment nearest to `p`.
    pub fn closest_point(&self, p: Vec2) -> Vec2 {
        Wall::of(self).closest_point(p)
    }

    /// Distance from `p` to the segment.
    pub fn distance(&self, p: Vec2) -> f64 {
        Wall::of(self).distance(p)
    }

    /// Whether `p` is certainly more than `r` from the segment ([`Segment::distance`] `> r`),
    /// decided without a division or a root: outside the segment's box grown by `r`, or
    /// farther than `r` from its line. The margins leave every case rounding could tip to
    /// the exact distance.
    #[inline]
    pub fn surely_farther(&self, p: Vec2, r: f64) -> bool {
        Wall::of(self).surely_farther(p, r)
    }

    /// Whether the segment's *line* is certainly more than `r` from `p`: then no ray from `p`
    /// meets the segment within `r` either ([`Segment::ray_hit`] with `max = r` is `None`).
    #[inline]
    pub fn line_surely_farther(&self, p: Vec2, r: f64) -> bool {
        let w = Wall::of(self);
        w.line_surely_farther(p, r, w.a.minus(p).cross(w.e))
    }

    /// Distance along the ray `origin + t·dir` (`dir` a unit vector) to this segment, if the
    /// ray meets it within `max` mm. Misses are mostly decided without the divisions, always
    /// as the divisions would (see the crate's wall module).
    pub fn ray_hit(&self, origin: Vec2, dir: Vec2, max: f64) -> Option<f64> {
        Wall::of(self).ray_hit(origin, dir, max)
    }

    /// Whether two segments share at least one point.
    pub fn intersects(&self, o: &Segment) -> bool {
        fn orient(a: Vec2, b: Vec2, c: Vec2) -> f64 {
            b.minus(a).cross(c.minus(a))
        }
        fn on_segment(s: &Segment, p: Vec2) -> bool {
            p.x >= s.a.x.min(s.b.x)
                && p.x <= s.a.x.max(s.b.x)
                && p.y >= s.a.y.min(s.b.y)
                && p.y <= s.a.y.max(s.b.y)
        }
        let d1 = orient(o.a, o.b, self.a);
        let d2 = orient(o.a, o.b, self.b);
        let d3 = orient(self.a, self.b, o.a);
        let d4 = orient(self.a, self.b, o.b);
        if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
            && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
        {
            return true;
        }
        (d1 == 0.0 && on_segment(o, self.a))
            || (d2 == 0.0 && on_segment(o, self.b))
            || (d3 == 0.0 && on_segment(self, o.a))
            || (d4 == 0.0 && on_segment(self, o.b))
    }
}

/// Whether `p` lies inside the closed polygon `ring` (even–odd rule).
pub fn point_in_polygon(p: Vec2, ring: &[Vec2]) -> bool {
    let mut inside = false;
    let n = ring.len();
    for i in 0..n {
        let a = ring[i];
        let b = ring[(i + 1) % n];
        if (a.y > p.y) != (b.y > p.y) {
            let x = a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x);
            if p.x < x {
                inside = !inside;
            }
        }
    }
    inside
}

/// `angle` wrapped into (−π, π].
pub fn wrap_angle(angle: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    // `%` is a libm call; below one turn it returns its operand exactly, so skip it there.
    let mut a = if angle.abs() < two_pi {
        angle
    } else {
        angle % two_pi
    };
    if a <= -std::f64::consts::PI {
        a += two_pi;
    } else if a > std::f64::consts::PI {
        a -= two_pi;
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn ray_hits_wall_in_front_and_misses_behind() {
        let wall = Segment::new(Vec2::new(10.0, -5.0), Vec2::new(10.0, 5.0));
        let hit = wall.ray_hit(Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0), 50.0);
        assert!((hit.unwrap_or(f64::NAN) - 10.0).abs() < 1e-12);
        assert_eq!(
            wall.ray_hit(Vec2::new(0.0, 0.0), Vec2::new(-1.0, 0.0), 50.0),
            None
        );
        assert_eq!(
            wall.ray_hit(Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0), 5.0),
            None
        );
    }

    #[test]
    fn distance_to_segment_uses_the_nearest_end_beyond_it() {
        let wall = Segment::new(Vec2::new(0.0, 0.0), Vec2::new(10.0, 0.0));
        assert!((wall.distance(Vec2::new(5.0, 3.0)) - 3.0).abs() < 1e-12);
        assert!((wall.distance(Vec2::new(13.0, 4.0)) - 5.0).abs() < 1e-12);
    }

    #[test]
    fn crossing_and_touching_segments_intersect() {
        let s = Segment::new(Vec2::new(0.0, 0.0), Vec2::new(10.0, 10.0));
        assert!(s.intersects(&Segment::new(Vec2::new(0.0, 10.0), Vec2::new(10.0, 0.0))));
        assert!(s.intersects(&Segment::new(Vec2::new(5.0, 5.0), Vec2::new(20.0, 0.0))));
        assert!(!s.intersects(&Segment::new(Vec2::new(1.0, 0.0), Vec2::new(11.0, 10.0))));
    }

    fn point() -> impl Strategy<Value = Vec2> {
        (-1000.0..1000.0f64, -1000.0..1000.0f64).prop_map(|(x, y)| Vec2::new(x, y))
    }

    proptest! {
        #[test]
        fn surely_farther_is_never_wrong(a in point(), b in point(), p in point(), r in 0.0..500.0f64) {
            let s = Segment::new(a, b);
            if s.surely_farther(p, r) {
                prop_assert!(s.distance(p) > r);
            }
            // At exactly the distance it must leave the decision to the exact test.
            prop_assert!(!s.surely_farther(p, s.distance(p)));
        }

        #[test]
        fn a_line_surely_farther_is_never_hit(a in point(), b in point(), p in point(),
                                              r in 0.0..500.0f64, angle in -4.0..4.0f64) {
            let s = Segment::new(a, b);
            if s.line_surely_farther(p, r) {
                prop_assert_eq!(s.ray_hit(p, Vec2::from_angle(angle), r), None);
                // Aimed straight at the nearest point of the wall.
                let to = s.closest_point(p).minus(p);
                if to.length() > 0.0 {
                    prop_assert_eq!(s.ray_hit(p, to.scale(1.0 / to.length()), r), None);
                }
            }
        }
    }

    #[test]
    fn point_in_square() {
        let sq = [
            Vec2::new(0.0, 0.0),
            Vec2::new(10.0, 0.0),
            Vec2::new(10.0, 10.0),
            Vec2::new(0.0, 10.0),
        ];
        assert!(point_in_polygon(Vec2::new(5.0, 5.0), &sq));
        assert!(!point_in_polygon(Vec2::new(15.0, 5.0), &sq));
    }

    #[test]
    fn wrap_angle_stays_in_range() {
        for k in -20..20 {
            let a = wrap_angle(k as f64 * 1.3);
            assert!(a > -std::f64::consts::PI && a <= std::f64::consts::PI);
        }
    }
}
