//! Arenas: closed rings of walls loaded from TOML, checked once, plus the built-in tracks.
//!
//! # File format (units: mm, degrees)
//!
//! ```toml
//! name = "my-track"              # optional; defaults to the file name
//! center = [500.0, 300.0]        # optional; the point laps wind around (default: centre of the
//!                                # outer boundary's bounding box)
//! direction = "counter-clockwise" # optional; the way laps are driven around the centre
//!                                # ("counter-clockwise", the default, or "clockwise")
//! outer = [[0, 0], [1000, 0], [1000, 700], [0, 700], [0, 0]]   # the boundary
//!
//! [[obstacle]]                   # any number of inner obstacles
//! points = [[250, 200], [750, 200], [750, 420], [250, 420], [250, 200]]
//!
//! [[start]]                      # one or more start poses; the first is the default
//! x = 500.0
//! y = 55.0
//! heading_deg = 0.0              # 0 = +x, counter-clockwise positive
//! ```
//!
//! Every ring lists its corners in order and repeats the first corner at the end, so that a
//! ring left open by mistake is caught rather than silently closed. The checks: at least three
//! corners, closed, finite coordinates, no zero-length wall, no two walls crossing or touching
//! (other than neighbours in one ring), obstacles inside the boundary, and every start pose
//! with the whole robot body in free space, not facing against the arena's direction (only
//! laps driven in that direction count, see [`LapCounter`]).

use std::path::Path;

use serde::Deserialize;
use toml::Spanned;

use crate::error::ArenaError;
use crate::geometry::{point_in_polygon, Segment, Vec2};
use crate::laps::{Direction, LapCounter};
use crate::robot::{Pose, BODY_RADIUS_MM};
use crate::wall::Wall;

/// The built-in arenas, by name, as TOML.
const BUILTIN: &[(&str, &str)] = &[
    ("paper", include_str!("arenas/paper.toml")),
    ("square", include_str!("arenas/square.toml")),
    ("maze", include_str!("arenas/maze.toml")),
];

/// Names of the built-in arenas.
pub fn builtin_names() -> Vec<&'static str> {
    BUILTIN.iter().map(|(n, _)| *n).collect()
}

/// A checked arena: the wall segments, the rings they came from, start poses and the lap centre.
#[derive(Debug, Clone)]
pub struct Arena {
    name: String,
    outer: Vec<Vec2>,
    obstacles: Vec<Vec<Vec2>>,
    walls: Vec<Segment>,
    /// The walls with their precomputed constants, in the same order.
    consts: Vec<Wall>,
    /// The largest `|x| + |y|` of any wall end: the scale of the coordinates' rounding.
    extent: f64,
    starts: Vec<Pose>,
    center: Vec2,
    direction: Direction,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawArena {
    name: Option<String>,
    center: Option<Spanned<[f64; 2]>>,
    #[serde(default)]
    direction: Direction,
    outer: Spanned<Vec<[f64; 2]>>,
    #[serde(default)]
    obstacle: Vec<Spanned<RawObstacle>>,
    #[serde(default)]
    start: Vec<Spanned<RawStart>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawObstacle {
    points: Vec<[f64; 2]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawStart {
    x: f64,
    y: f64,
    heading_deg: f64,
}

/// One ring of the description being checked, with where it stands in the text.
struct RingSource {
    label: String,
    line: usize,
    corners: Vec<Vec2>,
}

impl Arena {
    /// A built-in arena by name (`paper`, `square`, `maze`).
    pub fn builtin(name: &str) -> Option<Arena> {
        BUILTIN
            .iter()
            .find(|(n, _)| *n == name)
            .and_then(|(n, text)| Arena::from_toml_str(text, n).ok())
    }

    /// A built-in name, or else a path to a TOML arena file.
    pub fn by_name_or_path(spec: &str) -> Result<Arena, ArenaError> {
        if let Some(a) = Arena::builtin(spec) {
            return Ok(a);
        }
        let path = Path::new(spec);
        if path.exists() {
            return Arena::from_file(path);
        }
        Err(ArenaError::Unknown(
            spec.to_string(),
            builtin_names().join(", "),
        ))
    }

    /// Reads and checks an arena file.
    pub fn from_file(path: &Path) -> Result<Arena, ArenaError> {
        let text = std::fs::read_to_string(path).map_err(|source| ArenaError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let mut arena = Arena::from_toml_str(&text, &path.display().to_string())?;
        if arena.name.is_empty() {
            arena.name = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
        }
        Ok(arena)
    }

    /// Parses and checks an arena from TOML text; `origin` names it in errors.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Arena, ArenaError> {
        let raw: RawArena = toml::from_str(text).map_err(|e| ArenaError::Syntax {
            origin: origin.to_string(),
            message: syntax_message(text, &e),
        })?;
        let line_of = |offset: usize| line_at(text, offset);
        let mut rings = vec![RingSource {
            label: "outer".to_string(),
            line: line_of(raw.outer.span().start),
            corners: raw
                .outer
                .get_ref()
                .iter()
                .map(|p| Vec2::new(p[0], p[1]))
                .collect(),
        }];
        for (i, ob) in raw.obstacle.iter().enumerate() {
            rings.push(RingSource {
                label: format!("obstacle {}", i + 1),
                line: line_of(ob.span().start),
                corners: ob
                    .get_ref()
                    .points
                    .iter()
                    .map(|p| Vec2::new(p[0], p[1]))
                    .collect(),
            });
        }
        let mut closed: Vec<Vec<Vec2>> = Vec::with_capacity(rings.len());
        for ring in &rings {
            closed.push(check_ring(ring, origin)?);
        }
        let walls_of = |ring: &[Vec2]| -> Vec<Segment> {
            (0..ring.len())
                .map(|i| Segment::new(ring[i], ring[(i + 1) % ring.len()]))
                .collect()
        };
        check_crossings(&rings, &closed, origin, &walls_of)?;
        for (ring, corners) in rings.iter().zip(&closed).skip(1) {
            if !point_in_polygon(corners[0], &closed[0]) {
                return Err(ArenaError::ObstacleOutside {
                    origin: origin.to_string(),
                    line: ring.line,
                    polygon: ring.label.clone(),
                });
            }
        }
        let walls: Vec<Segment> = closed.iter().flat_map(|r| walls_of(r)).collect();
        let outer = closed[0].clone();
        let obstacles = closed[1..].to_vec();
        let center = match &raw.center {
            Some(c) => {
                let [x, y] = *c.get_ref();
                let p = Vec2::new(x, y);
                // Laps are counted by winding around the centre: a NaN centre or one outside
                // the boundary never completes a lap, and every run would end at its limit.
                if !(x.is_finite() && y.is_finite() && point_in_polygon(p, &outer)) {
                    return Err(ArenaError::BadCenter {
                        origin: origin.to_string(),
                        line: line_of(c.span().start),
                        x,
                        y,
                    });
                }
                p
            }
            None => bbox_center(&outer),
        };
        let mut arena = Arena {
            name: raw.name.unwrap_or_default(),
            outer,
            obstacles,
            consts: walls.iter().map(Wall::of).collect(),
            extent: walls
                .iter()
                .flat_map(|w| [w.a, w.b])
                .map(|p| p.x.abs() + p.y.abs())
                .fold(0.0, f64::max),
            walls,
            starts: Vec::new(),
            center,
            direction: raw.direction,
        };
        if raw.start.is_empty() {
            return Err(ArenaError::NoStart {
                origin: origin.to_string(),
            });
        }
        for (i, s) in raw.start.iter().enumerate() {
            let r = s.get_ref();
            let bad = |what: &str| ArenaError::BadStart {
                origin: origin.to_string(),
                line: line_of(s.span().start),
                index: i + 1,
                x: r.x,
                y: r.y,
                what: what.to_string(),
            };
            if !(r.x.is_finite() && r.y.is_finite() && r.heading_deg.is_finite()) {
                return Err(bad("at a coordinate that is not a finite number"));
            }
            let p = Vec2::new(r.x, r.y);
            if !arena.contains(p) {
                return Err(bad(
                    "outside the free space (outside the boundary or inside an obstacle)",
                ));
            }
            let clearance = arena.nearest_wall_distance(p);
            if clearance < BODY_RADIUS_MM {
                return Err(bad(&format!(
                    "inside a wall: its body (radius {BODY_RADIUS_MM} mm) is only {clearance:.1} mm from the nearest wall's centre line"
                )));
            }
            let pose = Pose::new(r.x, r.y, r.heading_deg.to_radians());
            // Its motion around the centre: positive counter-clockwise. A start facing the
            // centre or straight away from it (zero) is left to the teacher.
            let around = p
                .minus(arena.center)
                .cross(Vec2::new(pose.heading.cos(), pose.heading.sin()));
            if around * arena.direction.sign() < -1e-9 * p.minus(arena.center).length() {
                return Err(bad(&format!(
                    "facing against the arena's laps: they are driven {} around the centre \
                     (turn the start round, or set direction = \"{}\")",
                    arena.direction.name(),
                    match arena.direction {
                        Direction::CounterClockwise => Direction::Clockwise,
                        Direction::Clockwise => Direction::CounterClockwise,
                    }
                    .name()
                )));
            }
            arena.starts.push(pose);
        }
        Ok(arena)
    }

    /// The arena's name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Every wall segment.
    pub fn walls(&self) -> &[Segment] {
        &self.walls
    }
    /// The walls with their precomputed constants, in the order of [`Arena::walls`].
    pub(crate) fn wall_consts(&self) -> &[Wall] {
        &self.consts
    }

    /// The largest `|x| + |y|` of any wall end.
    pub(crate) fn extent(&self) -> f64 {
        self.extent
    }

    /// The walls of the outer boundary alone (the first walls of [`Arena::walls`]).
    pub fn boundary_walls(&self) -> &[Segment] {
        &self.walls[..self.outer.len()]
    }
    /// Corners of the outer boundary (not repeated at the end).
    pub fn outer(&self) -> &[Vec2] {
        &self.outer
    }
    /// Corners of each obstacle (not repeated at the end).
    pub fn obstacles(&self) -> &[Vec<Vec2>] {
        &self.obstacles
    }
    /// Start poses; the first is the default.
    pub fn starts(&self) -> &[Pose] {
        &self.starts
    }
    /// The point laps wind around.
    pub fn center(&self) -> Vec2 {
        self.center
    }
    /// The way laps are driven around [`Arena::center`].
    pub fn direction(&self) -> Direction {
        self.direction
    }
    /// A lap counter around this arena's centre in its direction, starting at `start`.
    pub fn lap_counter(&self, start: Vec2) -> LapCounter {
        LapCounter::new(self.center, start, self.direction)
    }

    /// Whether `p` is inside the boundary and outside every obstacle.
    pub fn contains(&self, p: Vec2) -> bool {
        point_in_polygon(p, &self.outer) && !self.obstacles.iter().any(|o| point_in_polygon(p, o))
    }

    /// Distance from `p` to the nearest wall's centre line, in mm.
    pub fn nearest_wall_distance(&self, p: Vec2) -> f64 {
        self.consts
            .iter()
            .map(|w| w.distance(p))
            .fold(f64::INFINITY, f64::min)
    }

    /// Axis-aligned bounds `(min, max)` of the outer boundary.
    pub fn bounds(&self) -> (Vec2, Vec2) {
        let mut lo = Vec2::new(f64::INFINITY, f64::INFINITY);
        let mut hi = Vec2::new(f64::NEG_INFINITY, f64::NEG_INFINITY);
        for p in &self.outer {
            lo = Vec2::new(lo.x.min(p.x), lo.y.min(p.y));
            hi = Vec2::new(hi.x.max(p.x), hi.y.max(p.y));
        }
        (lo, hi)
    }
}

fn syntax_message(text: &str, e: &toml::de::Error) -> String {
    match e.span() {
        Some(span) => {
            let line = line_at(text, span.start);
            format!("line {line}: {}", e.message())
        }
        None => e.message().to_string(),
    }
}

/// The 1-based line of byte `offset` in `text`.
fn line_at(text: &str, offset: usize) -> usize {
    text.as_bytes()[..offset.min(text.len())]
        .iter()
        .filter(|b| **b == b'\n')
        .count()
        + 1
}

fn bbox_center(ring: &[Vec2]) -> Vec2 {
    let (mut lo, mut hi) = (ring[0], ring[0]);
    for p in ring {
        lo = Vec2::new(lo.x.min(p.x), lo.y.min(p.y));
        hi = Vec2::new(hi.x.max(p.x), hi.y.max(p.y));
    }
    lo.plus(hi).scale(0.5)
}

/// Checks one ring and returns its corners without the repeated closing corner.
fn check_ring(ring: &RingSource, origin: &str) -> Result<Vec<Vec2>, ArenaError> {
    let c = &ring.corners;
    if c.iter().any(|p| !(p.x.is_finite() && p.y.is_finite())) {
        return Err(ArenaError::NotFinite {
            origin: origin.to_string(),
            line: ring.line,
            polygon: ring.label.clone(),
        });
    }
    if c.len() < 4 {
        return Err(ArenaError::TooFewCorners {
            origin: origin.to_string(),
            line: ring.line,
            polygon: ring.label.clone(),
            corners: c.len().saturating_sub(1),
        });
    }
    let (first, last) = (c[0], c[c.len() - 1]);
    if first != last {
        return Err(ArenaError::OpenPolygon {
            origin: origin.to_string(),
            line: ring.line,
            polygon: ring.label.clone(),
            fx: first.x,
            fy: first.y,
            lx: last.x,
            ly: last.y,
        });
    }
    for (i, pair) in c.windows(2).enumerate() {
        if pair[0] == pair[1] {
            return Err(ArenaError::ZeroLengthWall {
                origin: origin.to_string(),
                line: ring.line,
                polygon: ring.label.clone(),
                wall: i + 1,
                x: pair[0].x,
                y: pair[0].y,
            });
        }
    }
    Ok(c[..c.len() - 1].to_vec())
}

/// Fails on any two walls that meet other than at the shared corner of ring neighbours.
fn check_crossings(
    rings: &[RingSource],
    closed: &[Vec<Vec2>],
    origin: &str,
    walls_of: &dyn Fn(&[Vec2]) -> Vec<Segment>,
) -> Result<(), ArenaError> {
    let all: Vec<(usize, usize, Segment)> = closed
        .iter()
        .enumerate()
        .flat_map(|(r, ring)| {
            walls_of(ring)
                .into_iter()
                .enumerate()
                .map(move |(w, s)| (r, w, s))
        })
        .collect();
    for (i, &(ra, wa, sa)) in all.iter().enumerate() {
        for &(rb, wb, sb) in &all[i + 1..] {
            let n = closed[ra].len();
            let neighbours = ra == rb && (wb == wa + 1 || (wa == 0 && wb == n - 1));
            let crosses = if neighbours {
                // Neighbours share one corner; they are wrong only if they fold back over each other.
                let shared = if wb == wa + 1 { sa.b } else { sa.a };
                let (pa, pb) = (
                    if sa.a == shared { sa.b } else { sa.a },
                    if sb.a == shared { sb.b } else { sb.a },
                );
                let (da, db) = (pa.minus(shared), pb.minus(shared));
                da.cross(db).abs() < 1e-12 && da.dot(db) > 0.0
            } else {
                sa.intersects(&sb)
            };
            if crosses {
                return Err(ArenaError::SelfIntersection {
                    origin: origin.to_string(),
                    polygon_a: rings[ra].label.clone(),
                    wall_a: wa + 1,
                    line_a: rings[ra].line,
                    polygon_b: rings[rb].label.clone(),
                    wall_b: wb + 1,
                    line_b: rings[rb].line,
                });
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtins_load_and_have_starts() {
        for name in builtin_names() {
            let a = Arena::builtin(name);
            assert!(a.is_some(), "built-in {name} fails its own checks");
            let a = a.unwrap_or_else(|| unreachable!());
            assert!(!a.starts().is_empty());
            assert!(a.walls().len() >= 4);
            assert_eq!(a.name(), name);
        }
    }

    #[test]
    fn paper_arena_has_an_obstacle_around_the_centre() {
        let a = Arena::builtin("paper").unwrap_or_else(|| unreachable!());
        assert_eq!(a.obstacles().len(), 1);
        assert!(
            !a.contains(a.center()),
            "laps must wind around the obstacle"
        );
    }
}
