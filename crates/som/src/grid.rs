//! Node grids: rectangular or hexagonal, with grid distances and adjacency.

use serde::{Deserialize, Serialize};

/// How nodes are laid out.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Topology {
    /// Square lattice: 4 neighbours at grid distance 1.
    #[default]
    Rectangular,
    /// Hexagonal lattice (odd rows shifted by half a node): 6 neighbours at distance 1.
    Hexagonal,
}

/// Node positions on the map lattice, in lattice units.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    width: usize,
    height: usize,
    topology: Topology,
    positions: Vec<(f64, f64)>,
}

impl Grid {
    /// A `width × height` grid; node `i` sits at column `i % width`, row `i / width`.
    pub fn new(width: usize, height: usize, topology: Topology) -> Self {
        let positions = (0..width * height)
            .map(|i| {
                let (c, r) = ((i % width) as f64, (i / width) as f64);
                match topology {
                    Topology::Rectangular => (c, r),
                    Topology::Hexagonal => {
                        (c + 0.5 * ((i / width) % 2) as f64, r * 3f64.sqrt() / 2.0)
                    }
                }
            })
            .collect();
        Self {
            width,
            height,
            topology,
            positions,
        }
    }
    /// Columns.
    pub fn width(&self) -> usize {
        self.width
    }
    /// Rows.
    pub fn height(&self) -> usize {
        self.height
    }
    /// Layout.
    pub fn topology(&self) -> Topology {
        self.topology
    }
    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.positions.len()
    }
    /// Whether the grid has no nodes.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }
    /// Position of node `i` in lattice units.
    pub fn position(&self, i: usize) -> (f64, f64) {
        self.positions[i]
    }
    /// Lattice distance between nodes `a` and `b`.
    pub fn distance(&self, a: usize, b: usize) -> f64 {
        // Lattice coordinates are small: no overflow for `hypot` to guard against.
        self.squared_distance(a, b).sqrt()
    }
    /// The square of [`Grid::distance`], before its root.
    pub(crate) fn squared_distance(&self, a: usize, b: usize) -> f64 {
        let (pa, pb) = (self.positions[a], self.positions[b]);
        (pa.0 - pb.0) * (pa.0 - pb.0) + (pa.1 - pb.1) * (pa.1 - pb.1)
    }
    /// Whether `a` and `b` are lattice neighbours (distance 1).
    pub fn adjacent(&self, a: usize, b: usize) -> bool {
        a != b && self.distance(a, b) < 1.0 + 1e-9
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inner_nodes_have_4_or_6_neighbours() {
        let r = Grid::new(5, 5, Topology::Rectangular);
        assert_eq!((0..25).filter(|&j| r.adjacent(12, j)).count(), 4);
        let h = Grid::new(5, 5, Topology::Hexagonal);
        assert_eq!((0..25).filter(|&j| h.adjacent(12, j)).count(), 6);
    }
}
