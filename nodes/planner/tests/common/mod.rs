//! Helpers shared by the integration tests: square-block worlds and a visibility graph that
//! knows their shortest paths.
#![allow(dead_code)]

use folla_types::{Polygon, Vec2, World};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// An axis-aligned block `[x0, y0, x1, y1]`.
pub type Block = [f64; 4];

pub fn block_polygon(b: Block) -> Polygon {
    Polygon::new(vec![
        Vec2::new(b[0], b[1]),
        Vec2::new(b[2], b[1]),
        Vec2::new(b[2], b[3]),
        Vec2::new(b[0], b[3]),
    ])
}

/// `n` non-overlapping square blocks (side 0.8–2 m) in a `size × size` room, kept 0.3 m
/// apart and away from the walls and from `keep_clear` points.
pub fn random_blocks(seed: u64, size: f64, n: usize, keep_clear: &[Vec2]) -> Vec<Block> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut blocks: Vec<Block> = Vec::new();
    let mut tries = 0;
    while blocks.len() < n && tries < 10_000 {
        tries += 1;
        let s = rng.gen_range(0.8..2.0);
        let x = rng.gen_range(0.5..size - 0.5 - s);
        let y = rng.gen_range(0.5..size - 0.5 - s);
        let b = [x, y, x + s, y + s];
        let overlaps = blocks.iter().any(|o| {
            b[0] < o[2] + 0.3 && b[2] + 0.3 > o[0] && b[1] < o[3] + 0.3 && b[3] + 0.3 > o[1]
        });
        let covers = keep_clear
            .iter()
            .any(|p| p.x > b[0] - 0.6 && p.x < b[2] + 0.6 && p.y > b[1] - 0.6 && p.y < b[3] + 0.6);
        if !overlaps && !covers {
            blocks.push(b);
        }
    }
    blocks
}

pub fn world_of(size: f64, blocks: &[Block]) -> World {
    World::new(
        [0.0, 0.0, size, size],
        blocks.iter().map(|b| block_polygon(*b)).collect(),
    )
    .unwrap()
}

/// Whether the segment `p`–`q` passes through the open interior of block `b` (Liang–Barsky
/// clip to the closed block; the clipped piece's midpoint strictly inside means it crosses
/// the interior — running along an edge or touching a corner is allowed).
pub fn crosses_interior(p: Vec2, q: Vec2, b: Block) -> bool {
    let d = q - p;
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (pk, qk) in [
        (-d.x, p.x - b[0]),
        (d.x, b[2] - p.x),
        (-d.y, p.y - b[1]),
        (d.y, b[3] - p.y),
    ] {
        if pk == 0.0 {
            if qk < 0.0 {
                return false;
            }
        } else {
            let t = qk / pk;
            if pk < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    if t1 - t0 <= 1e-12 {
        return false;
    }
    let m = p + d * (0.5 * (t0 + t1));
    m.x > b[0] + 1e-12 && m.x < b[2] - 1e-12 && m.y > b[1] + 1e-12 && m.y < b[3] - 1e-12
}

/// Shortest path length from `s` to `g` for a point robot among `blocks` (visibility graph
/// over the blocks' corners, Dijkstra). Paths may touch corners and run along edges.
pub fn visibility_shortest(s: Vec2, g: Vec2, blocks: &[Block]) -> f64 {
    let mut pts = vec![s, g];
    for b in blocks {
        pts.extend([
            Vec2::new(b[0], b[1]),
            Vec2::new(b[2], b[1]),
            Vec2::new(b[2], b[3]),
            Vec2::new(b[0], b[3]),
        ]);
    }
    let n = pts.len();
    let visible = |i: usize, j: usize| !blocks.iter().any(|b| crosses_interior(pts[i], pts[j], *b));
    let mut dist = vec![f64::INFINITY; n];
    let mut done = vec![false; n];
    dist[0] = 0.0;
    for _ in 0..n {
        let Some(u) = (0..n)
            .filter(|&i| !done[i])
            .min_by(|&a, &b| dist[a].total_cmp(&dist[b]))
        else {
            break;
        };
        done[u] = true;
        for v in 0..n {
            if !done[v] && visible(u, v) {
                let nd = dist[u] + (pts[u] - pts[v]).norm();
                if nd < dist[v] {
                    dist[v] = nd;
                }
            }
        }
    }
    dist[1]
}
