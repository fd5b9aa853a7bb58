//! `/map`: the world rendered as an occupancy grid (`GridMap::from_world`, 0.05 m default).

use folla_types::{GridError, GridMap, World};

/// The occupancy grid of `world` at `resolution` m/cell: border walls, outside and static
/// polygons occupied (100), the rest free (0).
pub fn render_map(world: &World, resolution: f64) -> Result<GridMap, GridError> {
    GridMap::from_world(world, resolution)
}

#[cfg(test)]
mod tests {
    use super::*;
    use folla_types::{Polygon, Vec2};

    #[test]
    fn renders_walls_and_pillars_at_their_cells() {
        let pillar = Polygon::new(vec![
            Vec2::new(4.0, 2.0),
            Vec2::new(5.0, 2.0),
            Vec2::new(5.0, 3.0),
            Vec2::new(4.0, 3.0),
        ]);
        let w = World::new([0.0, 0.0, 10.0, 5.0], vec![pillar]).unwrap();
        let g = render_map(&w, 0.05).unwrap();
        assert_eq!((g.width(), g.height()), (202, 102));
        assert!(g.is_occupied_at(Vec2::new(4.5, 2.5), 50));
        assert!(g.is_occupied_at(Vec2::new(10.01, 2.5), 50));
        assert!(!g.is_occupied_at(Vec2::new(2.0, 2.5), 50));
        assert!(render_map(&w, 0.0).is_err());
    }
}
