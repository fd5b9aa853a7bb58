//! Static structure removal: points that are walls, pillars or furniture are not people.
//!
//! Two complementary filters: [`StaticMap`] (with `/map`: points within a margin of an
//! occupied cell, O(1) per point after a distance transform computed when the map arrives) and
//! [`straight_segment_mask`] (without a map, or for what the map does not know: long straight
//! runs of ordered scan points, found by split-and-merge).

mod map_mask;
mod straight_segments;

pub use map_mask::StaticMap;
pub use straight_segments::{
    collinear_fragment_walls, straight_segment_mask, Fragment, SegmentFilter, WallLine,
    FRAGMENT_MAX_GAP, FRAGMENT_MIN_LENGTH, FRAGMENT_MIN_POINTS,
};
