//! An occupancy grid in the layout of `nav_msgs/OccupancyGrid`: row-major from the origin
//! cell, 0 free, 100 occupied, −1 unknown.

pub mod edt;

use crate::{Vec2, World};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Value of an occupied cell.
pub const OCCUPIED: i8 = 100;
/// Value of a free cell.
pub const FREE: i8 = 0;

/// Why a grid is unusable (what a malformed `/map` can get wrong).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum GridError {
    #[error("map resolution {0} m/cell is not a positive finite number")]
    BadResolution(f64),
    #[error("map data has {got} cells but width × height = {width} × {height} = {expected}")]
    SizeMismatch {
        got: usize,
        width: u32,
        height: u32,
        expected: usize,
    },
    #[error("map origin is not finite")]
    BadOrigin,
    #[error("map has zero width or height")]
    Empty,
}

/// A validated occupancy grid. `origin` is the map-frame position of the lower-left corner of
/// cell (0, 0); the grid is axis-aligned (an origin rotation is not supported and is refused
/// where messages are converted).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GridMap {
    resolution: f64,
    width: u32,
    height: u32,
    origin: Vec2,
    data: Vec<i8>,
}

impl GridMap {
    pub fn new(
        resolution: f64,
        width: u32,
        height: u32,
        origin: Vec2,
        data: Vec<i8>,
    ) -> Result<Self, GridError> {
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(GridError::BadResolution(resolution));
        }
        if !(origin.x.is_finite() && origin.y.is_finite()) {
            return Err(GridError::BadOrigin);
        }
        if width == 0 || height == 0 {
            return Err(GridError::Empty);
        }
        let expected = width as usize * height as usize;
        if data.len() != expected {
            return Err(GridError::SizeMismatch {
                got: data.len(),
                width,
                height,
                expected,
            });
        }
        Ok(Self {
            resolution,
            width,
            height,
            origin,
            data,
        })
    }

    /// Renders a world: a cell is occupied when its centre lies inside a static polygon, outside
    /// the bounds, or within half a cell diagonal of a wall. The grid covers the bounds plus one
    /// cell on every side, so border walls appear as occupied cells.
    pub fn from_world(world: &World, resolution: f64) -> Result<Self, GridError> {
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(GridError::BadResolution(resolution));
        }
        let [x0, y0, x1, y1] = world.bounds;
        let origin = Vec2::new(x0 - resolution, y0 - resolution);
        let width = ((x1 - x0) / resolution).ceil() as u32 + 2;
        let height = ((y1 - y0) / resolution).ceil() as u32 + 2;
        let half_diag = resolution * std::f64::consts::FRAC_1_SQRT_2;
        let segments = world.segments();
        let mut data = vec![FREE; width as usize * height as usize];
        for row in 0..height {
            for col in 0..width {
                let c = origin + Vec2::new(col as f64 + 0.5, row as f64 + 0.5) * resolution;
                let occupied = !world.in_bounds(c)
                    || world.obstacles.iter().any(|o| o.contains(c))
                    || segments.iter().any(|s| s.distance_to(c) <= half_diag);
                if occupied {
                    data[(row * width + col) as usize] = OCCUPIED;
                }
            }
        }
        Self::new(resolution, width, height, origin, data)
    }

    pub fn resolution(&self) -> f64 {
        self.resolution
    }
    pub fn width(&self) -> u32 {
        self.width
    }
    pub fn height(&self) -> u32 {
        self.height
    }
    pub fn origin(&self) -> Vec2 {
        self.origin
    }
    pub fn data(&self) -> &[i8] {
        &self.data
    }

    /// The (col, row) cell holding `p`, or None outside the grid.
    pub fn cell_of(&self, p: Vec2) -> Option<(u32, u32)> {
        let q = (p - self.origin) / self.resolution;
        if !(q.x.is_finite() && q.y.is_finite()) || q.x < 0.0 || q.y < 0.0 {
            return None;
        }
        let (col, row) = (q.x.floor() as u64, q.y.floor() as u64);
        (col < self.width as u64 && row < self.height as u64).then_some((col as u32, row as u32))
    }

    /// Map-frame centre of cell (col, row).
    pub fn cell_center(&self, col: u32, row: u32) -> Vec2 {
        self.origin + Vec2::new(col as f64 + 0.5, row as f64 + 0.5) * self.resolution
    }

    /// Cell value (−1 unknown, 0..=100 occupancy probability in percent).
    pub fn value(&self, col: u32, row: u32) -> i8 {
        self.data[(row * self.width + col) as usize]
    }

    /// Occupied (value ≥ `threshold`) at `p`; outside the grid counts as occupied.
    pub fn is_occupied_at(&self, p: Vec2, threshold: i8) -> bool {
        self.cell_of(p)
            .is_none_or(|(c, r)| self.value(c, r) >= threshold)
    }

    /// Squared distance, in cells², from each cell centre to the centre of the nearest cell
    /// whose value `is_site` accepts (infinite when none does), row-major like the data:
    /// [`edt::squared_distance_transform`] of that mask.
    pub fn squared_distance_transform(&self, is_site: impl Fn(i8) -> bool) -> Vec<f64> {
        let sites: Vec<bool> = self.data.iter().map(|&v| is_site(v)).collect();
        edt::squared_distance_transform(&sites, self.width as usize, self.height as usize)
    }

    /// Centres of all cells with value ≥ `threshold`, row by row.
    pub fn occupied_centers(&self, threshold: i8) -> Vec<Vec2> {
        let mut out = Vec::new();
        for row in 0..self.height {
            for col in 0..self.width {
                if self.value(col, row) >= threshold {
                    out.push(self.cell_center(col, row));
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Polygon;

    #[test]
    fn rejects_bad_shapes() {
        let o = Vec2::zeros();
        assert_eq!(
            GridMap::new(0.0, 2, 2, o, vec![0; 4]),
            Err(GridError::BadResolution(0.0))
        );
        assert!(matches!(
            GridMap::new(0.1, 2, 2, o, vec![0; 3]),
            Err(GridError::SizeMismatch {
                got: 3,
                expected: 4,
                ..
            })
        ));
        assert_eq!(GridMap::new(0.1, 0, 2, o, vec![]), Err(GridError::Empty));
    }

    #[test]
    fn renders_walls_and_polygons() {
        let pillar = Polygon::new(vec![
            Vec2::new(2.0, 2.0),
            Vec2::new(3.0, 2.0),
            Vec2::new(3.0, 3.0),
            Vec2::new(2.0, 3.0),
        ]);
        let world = World::new([0.0, 0.0, 5.0, 5.0], vec![pillar]).unwrap();
        let g = GridMap::from_world(&world, 0.1).unwrap();
        assert_eq!((g.width(), g.height()), (52, 52));
        assert!(g.is_occupied_at(Vec2::new(2.5, 2.5), 50));
        assert!(g.is_occupied_at(Vec2::new(0.01, 1.0), 50));
        assert!(!g.is_occupied_at(Vec2::new(1.0, 1.0), 50));
        assert!(g.is_occupied_at(Vec2::new(-5.0, 1.0), 50));
    }

    #[test]
    fn distance_transform_of_the_occupied_cells() {
        // 3 × 2 cells, one occupied and one unknown: the unknown one is a site only when
        // the predicate says so.
        let g = GridMap::new(0.1, 3, 2, Vec2::zeros(), vec![100, 0, 0, 0, 0, -1]).unwrap();
        let occupied = g.squared_distance_transform(|v| v >= 50);
        assert_eq!(occupied, vec![0.0, 1.0, 4.0, 1.0, 2.0, 5.0]);
        let not_free = g.squared_distance_transform(|v| v != 0);
        assert_eq!(not_free, vec![0.0, 1.0, 1.0, 1.0, 1.0, 0.0]);
    }
}
