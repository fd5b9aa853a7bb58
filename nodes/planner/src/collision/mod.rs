//! Collision geometry: the static map inflated by the wheelchair radius, the pedestrians'
//! shapes, and the plane geometry they are built from.
//!
//! - [`segment`]: distances and intersections of points and segments;
//! - [`capsule`]: a disc swept along a segment and the part of an edge inside it
//!   ([`PreparedCapsule`], computed once per pedestrian and update);
//! - [`pedestrian`]: a pedestrian as the planner sees it ([`PedestrianShape`]): the current
//!   enlarged virtual box, which blocks edges, and the predicted area, which inflates them
//!   (eq. 3.9, in [`crate::edge_cost`]);
//! - [`static_map`]: [`StaticMap`], one interface ("is a point free, is a straight edge free")
//!   over two backends: [`inflated_grid`] ([`InflatedGrid`], from a `/map` occupancy grid: an
//!   O(1) point test from a distance transform, edges sampled at most half a cell apart) and
//!   [`inflated_world`] ([`InflatedWorld`], headless, exact tests on a scenario's walls and
//!   polygons).

pub mod capsule;
pub mod inflated_grid;
pub mod inflated_world;
pub mod pedestrian;
pub mod segment;
pub mod static_map;

pub use capsule::{Capsule, PreparedCapsule};
pub use inflated_grid::InflatedGrid;
pub use inflated_world::InflatedWorld;
pub use pedestrian::PedestrianShape;
pub use segment::{distance_point_segment, distance_segment_segment, segments_intersect};
pub use static_map::StaticMap;

/// Allowance for rounding of the conservative pre-tests ([`PreparedCapsule::misses`],
/// [`PedestrianShape::blocks`]'s shortcuts), m. A pre-test answers only when its case clears
/// the boundary by more than this, and otherwise leaves the answer to the exact test, so the
/// answers are those of the exact tests: this is orders of magnitude above their rounding
/// error (≈ 1e-15 of the coordinates, 1e-11 m even 10 km from the origin).
pub const ROUNDING_ALLOWANCE: f64 = 1e-6;
