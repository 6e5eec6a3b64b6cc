//! A wall with the constants every query reuses (`b − a`, its squared length, its box and the
//! size term of the rounding margin) computed once per arena instead of once per query.
//!
//! These are the only implementations of the segment queries: [`Segment`]'s methods build a
//! [`Wall`] and call them, so the hot loops (which keep a `Wall` per arena wall) and every other
//! caller compute the same floating-point operations in the same order and get the same bits.

use crate::geometry::{Segment, Vec2};

/// A wall segment and its precomputed constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Wall {
    /// First end.
    pub(crate) a: Vec2,
    /// `b − a`.
    pub(crate) e: Vec2,
    /// `e · e`.
    ee: f64,
    /// `1 + |e.x| + |e.y|`, the wall's part of the rounding margin.
    size: f64,
    /// Corner of the bounding box with the smaller coordinates.
    lo: Vec2,
    /// Corner of the bounding box with the larger coordinates.
    hi: Vec2,
}

impl Wall {
    /// The constants of `s`.
    #[inline]
    pub(crate) fn of(s: &Segment) -> Self {
        let e = s.b.minus(s.a);
        Self {
            a: s.a,
            e,
            ee: e.dot(e),
            size: 1.0 + e.x.abs() + e.y.abs(),
            lo: Vec2::new(s.a.x.min(s.b.x), s.a.y.min(s.b.y)),
            hi: Vec2::new(s.a.x.max(s.b.x), s.a.y.max(s.b.y)),
        }
    }

    /// The point of the segment nearest to `p`.
    #[inline]
    pub(crate) fn closest_point(&self, p: Vec2) -> Vec2 {
        if self.ee == 0.0 {
            return self.a;
        }
        let t = (p.minus(self.a).dot(self.e) / self.ee).clamp(0.0, 1.0);
        self.a.plus(self.e.scale(t))
    }

    /// Distance from `p` to the segment.
    #[inline]
    pub(crate) fn distance(&self, p: Vec2) -> f64 {
        p.minus(self.closest_point(p)).length()
    }

    /// See [`Segment::surely_farther`].
    #[inline]
    pub(crate) fn surely_farther(&self, p: Vec2, r: f64) -> bool {
        let m = self.margin(p, r);
        p.x < self.lo.x - m
            || p.x > self.hi.x + m
            || p.y < self.lo.y - m
            || p.y > self.hi.y + m
            || self.line_beyond(p.minus(self.a).cross(self.e), m)
    }

    /// See [`Segment::line_surely_farther`]. `tn` is `(a − p) × e`, the numerator that
    /// [`Wall::hit_from`] needs too: it is exactly the negated cross product of the line test
    /// (round-to-nearest is symmetric in sign), so its square is the same.
    #[inline]
    pub(crate) fn line_surely_farther(&self, p: Vec2, r: f64, tn: f64) -> bool {
        self.line_beyond(tn, self.margin(p, r))
    }

    /// `r` grown by more than the rounding of the tests can lose.
    #[inline]
    fn margin(&self, p: Vec2, r: f64) -> f64 {
        let size = self.size + 1e-3 * (p.x.abs() + p.y.abs());
        r * (1.0 + 1e-9) + 1e-9 * size
    }

    /// Whether the line is farther than `m` from the point whose cross product with the wall
    /// is `c`, on squares.
    #[inline]
    fn line_beyond(&self, c: f64, m: f64) -> bool {
        c * c > m * m * self.ee
    }

    /// See [`Segment::ray_hit`].
    #[inline]
    pub(crate) fn ray_hit(&self, origin: Vec2, dir: Vec2, max: f64) -> Option<f64> {
        let ao = self.a.minus(origin);
        self.hit_from(ao, ao.cross(self.e), dir, max)
    }

    /// The ray cast from `ao = a − origin` and `tn = ao × e`, which depend on the origin
    /// alone, so that the rays of one sensor share them.
    ///
    /// Most rays miss most walls; those misses are decided from the numerators' signs and
    /// sizes without the two divisions. The test leaves every case that rounding could tip
    /// to the divisions, so the answer is always theirs.
    #[inline]
    pub(crate) fn hit_from(&self, ao: Vec2, tn: f64, dir: Vec2, max: f64) -> Option<f64> {
        let denom = dir.cross(self.e);
        if denom.abs() < 1e-12 {
            return None; // parallel: a grazing ray reflects nothing back to an IR receiver
        }
        let un = ao.cross(dir);
        if surely_outside(tn, denom, max) || surely_outside(un, denom, 1.0) {
            return None;
        }
        let t = tn / denom;
        if (0.0..=max).contains(&t) && within_unit(un, denom) {
            Some(t)
        } else {
            None
        }
    }
}

/// Whether `num / den`, rounded, lies in `[0, 1]`, dividing only when the numerator does not
/// settle it: a sign-corrected numerator in `[0, |den|]` (−0 included) makes the exact quotient
/// lie in `[0, 1]`, and rounding, being monotone with both ends representable, keeps it there.
#[inline]
fn within_unit(num: f64, den: f64) -> bool {
    let signed = if den < 0.0 { -num } else { num };
    (0.0..=den.abs()).contains(&signed) || (0.0..=1.0).contains(&(num / den))
}

/// Whether `num / den` (with `|den| ≥ 1e-12`) is certainly outside `[0, hi]` once rounded:
/// negative by more than any quotient that could round to −0, or above `hi` by more than the
/// rounding of the product. Bounded magnitudes keep both margins meaningful; anything else is
/// left to the division.
#[inline]
fn surely_outside(num: f64, den: f64, hi: f64) -> bool {
    let ad = den.abs();
    let signed = if den < 0.0 { -num } else { num };
    ad < 1e100 && (signed < -1e-200 || signed > ad * hi * (1.0 + 1e-14) + 1e-200)
}
