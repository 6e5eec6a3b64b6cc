//! Arena scenes: walls, paths and robots with their sensor rays, all in millimetres.

use crate::bounds::Bounds;

/// A top view of an arena.
#[derive(Debug, Clone, Default)]
pub struct Scene {
    /// Panel title.
    pub title: String,
    /// Wall segments `[(x0, y0), (x1, y1)]`.
    pub walls: Vec<[(f64, f64); 2]>,
    /// Trajectories.
    pub paths: Vec<Path>,
    /// Robots to draw.
    pub robots: Vec<RobotGlyph>,
    /// Short note drawn under the title (e.g. lap time).
    pub note: String,
}

/// A trajectory.
#[derive(Debug, Clone, Default)]
pub struct Path {
    /// Legend label (empty: no legend entry).
    pub label: String,
    /// Points in mm.
    pub points: Vec<(f64, f64)>,
    /// Index into [`crate::PALETTE`].
    pub color: usize,
    /// Points to mark (e.g. where the teacher took over).
    pub marks: Vec<(f64, f64)>,
}

/// A sensor ray: start, end (mm) and the reading in [0, 1] that shades it.
pub type Ray = ((f64, f64), (f64, f64), f64);

/// A robot body with its heading and sensor rays.
#[derive(Debug, Clone, Default)]
pub struct RobotGlyph {
    /// Centre x in mm.
    pub x: f64,
    /// Centre y in mm.
    pub y: f64,
    /// Heading in radians.
    pub heading: f64,
    /// Body radius in mm.
    pub radius: f64,
    /// Sensor rays.
    pub rays: Vec<Ray>,
    /// Labels drawn at each ray's end (e.g. sensor numbers).
    pub ray_labels: Vec<String>,
}

impl Scene {
    /// Bounds `(xmin, xmax, ymin, ymax)` of everything drawn, with a margin.
    pub(crate) fn bounds(&self) -> (f64, f64, f64, f64) {
        let mut b = Bounds::EMPTY;
        let mut grow = |x: f64, y: f64| b.grow(x, y);
        for w in &self.walls {
            grow(w[0].0, w[0].1);
            grow(w[1].0, w[1].1);
        }
        for p in &self.paths {
            p.points.iter().for_each(|q| grow(q.0, q.1));
        }
        for r in &self.robots {
            grow(r.x - r.radius, r.y - r.radius);
            grow(r.x + r.radius, r.y + r.radius);
        }
        if !b.0 .0.is_finite() {
            return b.or_unit();
        }
        let b = b.0;
        let m = 0.04 * (b.1 - b.0).max(b.3 - b.2);
        (b.0 - m, b.1 + m, b.2 - m, b.3 + m)
    }
}
