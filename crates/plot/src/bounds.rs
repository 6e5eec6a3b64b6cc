//! The box around what a panel draws, grown one point at a time.

/// `(xmin, xmax, ymin, ymax)` of the points taken in; empty until the first.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Bounds(pub(crate) (f64, f64, f64, f64));

impl Bounds {
    /// No point yet.
    pub(crate) const EMPTY: Self = Self((
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ));

    /// Takes in `(x, y)`; a point with a coordinate that is not finite has no place to be
    /// drawn and is left out.
    pub(crate) fn grow(&mut self, x: f64, y: f64) {
        if x.is_finite() && y.is_finite() {
            let b = &mut self.0;
            *b = (b.0.min(x), b.1.max(x), b.2.min(y), b.3.max(y));
        }
    }

    /// The box, or the unit box when no point was taken in.
    pub(crate) fn or_unit(self) -> (f64, f64, f64, f64) {
        if self.0 .0.is_finite() {
            self.0
        } else {
            (0.0, 1.0, 0.0, 1.0)
        }
    }
}
