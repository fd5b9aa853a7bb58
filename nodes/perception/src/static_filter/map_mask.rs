//! Points near occupied cells of an occupancy grid: an inflated occupancy mask from the
//! grid's exact Euclidean distance transform ([`GridMap::squared_distance_transform`]),
//! computed once per map, O(cells).

use folla_types::{GridMap, Vec2};

/// An occupancy grid inflated by a margin: `is_static(p)` is one cell lookup.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticMap {
    origin: Vec2,
    resolution: f64,
    inv_resolution: f64,
    width: usize,
    height: usize,
    margin: f64,
    /// Row-major like the grid, one bit per cell (64 cells a word, so a 200 × 200 map's
    /// mask is 5 KB and stays in L1 across a scan's lookups): set where the cell centre lies
    /// within `margin` of an occupied cell centre.
    near_occupied: Vec<u64>,
    /// Squared distance (cells²) of each cell to the nearest occupied cell, f32 to halve memory.
    dist2_cells: Vec<f32>,
}

impl StaticMap {
    /// Inflates `map`: cells with value ≥ `occupied_threshold` are occupied (unknown, −1, never
    /// is); a point is static when its cell centre lies within `margin` m of an occupied cell
    /// centre, or when it is outside the grid by less than `margin` (border walls drawn on the
    /// grid's edge, seen with noise).
    pub fn new(map: &GridMap, margin: f64, occupied_threshold: i8) -> Self {
        let (w, h) = (map.width() as usize, map.height() as usize);
        let f = map.squared_distance_transform(|v| v >= occupied_threshold);
        let res = map.resolution();
        let limit = (margin / res).powi(2) + 1e-9;
        Self {
            origin: map.origin(),
            resolution: res,
            inv_resolution: 1.0 / res,
            width: w,
            height: h,
            margin,
            near_occupied: bits(f.iter().map(|&d| d <= limit)),
            dist2_cells: f.iter().map(|&d| d as f32).collect(),
        }
    }

    /// The margin this map was inflated by, m.
    pub fn margin(&self) -> f64 {
        self.margin
    }

    /// Distance from the centre of `p`'s cell to the nearest occupied cell centre, m; `None`
    /// outside the grid; infinite when the map has no occupied cell.
    pub fn distance(&self, p: Vec2) -> Option<f64> {
        self.index_of(p)
            .map(|i| f64::from(self.dist2_cells[i]).sqrt() * self.resolution)
    }

    /// Static structure at `p`?
    #[inline]
    pub fn is_static(&self, p: Vec2) -> bool {
        match self.index_of(p) {
            Some(i) => self.near_occupied[i / 64] >> (i % 64) & 1 == 1,
            None => self.outside_distance(p) < self.margin,
        }
    }

    #[inline]
    fn index_of(&self, p: Vec2) -> Option<usize> {
        let q = (p - self.origin) * self.inv_resolution;
        if !(q.x >= 0.0 && q.y >= 0.0) {
            return None;
        }
        let (col, row) = (q.x as usize, q.y as usize);
        (col < self.width && row < self.height).then_some(row * self.width + col)
    }

    /// Distance from `p` (outside the grid) to the grid's rectangle, m.
    fn outside_distance(&self, p: Vec2) -> f64 {
        let lo = self.origin;
        let hi = self.origin + Vec2::new(self.width as f64, self.height as f64) * self.resolution;
        let dx = (lo.x - p.x).max(p.x - hi.x).max(0.0);
        let dy = (lo.y - p.y).max(p.y - hi.y).max(0.0);
        let d = dx.hypot(dy);
        if d.is_nan() {
            f64::INFINITY
        } else {
            d
        }
    }
}

/// Packs `flags` into bits, 64 a word, flag `i` in bit `i % 64` of word `i / 64`.
fn bits(flags: impl Iterator<Item = bool>) -> Vec<u64> {
    let mut words = Vec::new();
    for (i, f) in flags.enumerate() {
        if i % 64 == 0 {
            words.push(0);
        }
        if let Some(w) = words.last_mut() {
            *w |= u64::from(f) << (i % 64);
        }
    }
    words
}

#[cfg(test)]
mod tests {
    use super::*;
    use folla_types::{Polygon, World};

    fn brute_dist2(map: &GridMap, thr: i8, col: u32, row: u32) -> f64 {
        let mut best = f64::INFINITY;
        for r in 0..map.height() {
            for c in 0..map.width() {
                if map.value(c, r) >= thr {
                    let d = (c as f64 - col as f64).powi(2) + (r as f64 - row as f64).powi(2);
                    best = best.min(d);
                }
            }
        }
        best
    }

    #[test]
    fn distance_transform_matches_brute_force() {
        let pillar = Polygon::new(vec![
            Vec2::new(2.0, 1.0),
            Vec2::new(2.6, 1.0),
            Vec2::new(2.6, 1.6),
            Vec2::new(2.0, 1.6),
        ]);
        let world = World::new([0.0, 0.0, 4.0, 3.0], vec![pillar]).unwrap();
        let mut map = GridMap::from_world(&world, 0.1).unwrap();
        // Sprinkle unknown cells: they must not count as occupied.
        let mut data = map.data().to_vec();
        data[5 * map.width() as usize + 7] = -1;
        map = GridMap::new(0.1, map.width(), map.height(), map.origin(), data).unwrap();
        let sm = StaticMap::new(&map, 0.25, 50);
        for row in 0..map.height() {
            for col in 0..map.width() {
                let c = map.cell_center(col, row);
                let want = brute_dist2(&map, 50, col, row).sqrt() * 0.1;
                let got = sm.distance(c).unwrap();
                assert!(
                    (got - want).abs() < 1e-6,
                    "cell ({col},{row}): {got} vs {want}"
                );
                assert_eq!(sm.is_static(c), want <= 0.25 + 1e-9);
            }
        }
    }

    #[test]
    fn walls_are_static_the_middle_is_not() {
        let world = World::new([0.0, 0.0, 10.0, 5.0], vec![]).unwrap();
        let map = GridMap::from_world(&world, 0.05).unwrap();
        let sm = StaticMap::new(&map, 0.15, 50);
        assert!(sm.is_static(Vec2::new(0.02, 2.0)));
        assert!(sm.is_static(Vec2::new(5.0, 4.9)));
        assert!(!sm.is_static(Vec2::new(5.0, 2.5)));
        assert!(!sm.is_static(Vec2::new(0.5, 2.5)));
        // Just outside the grid (noise beyond the border wall) is static, far outside is not.
        assert!(sm.is_static(Vec2::new(10.1, 2.0)));
        assert!(!sm.is_static(Vec2::new(13.0, 2.0)));
    }

    #[test]
    fn an_empty_map_marks_nothing() {
        let map = GridMap::new(0.1, 20, 10, Vec2::zeros(), vec![0; 200]).unwrap();
        let sm = StaticMap::new(&map, 0.3, 50);
        assert!(!sm.is_static(Vec2::new(1.0, 0.5)));
        assert_eq!(sm.distance(Vec2::new(1.0, 0.5)), Some(f64::INFINITY));
    }
}
