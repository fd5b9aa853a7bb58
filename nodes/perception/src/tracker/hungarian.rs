//! Minimum-cost assignment (Hungarian / Kuhn–Munkres with potentials, O(n² m)), for
//! rectangular cost matrices.

/// Assigns rows to columns minimising the summed cost. `cost[r][c]` must be finite. Returns,
/// for each row, its column (`None` when there are more rows than columns and the row is left
/// over). Deterministic for a given matrix.
pub fn assign(cost: &[Vec<f64>]) -> Vec<Option<usize>> {
    let rows = cost.len();
    let cols = cost.first().map_or(0, Vec::len);
    if rows == 0 || cols == 0 {
        return vec![None; rows];
    }
    if rows > cols {
        // Transpose so that rows ≤ columns.
        let t: Vec<Vec<f64>> = (0..cols)
            .map(|c| (0..rows).map(|r| cost[r][c]).collect())
            .collect();
        let by_col = assign(&t);
        let mut out = vec![None; rows];
        for (c, r) in by_col.into_iter().enumerate() {
            if let Some(r) = r {
                out[r] = Some(c);
            }
        }
        return out;
    }
    let (n, m) = (rows, cols);
    // 1-based arrays as in the classic formulation; index 0 is the virtual start.
    let mut u = vec![0.0; n + 1];
    let mut v = vec![0.0; m + 1];
    let mut owner = vec![0usize; m + 1]; // owner[col] = row (1-based), 0 = free
    let mut way = vec![0usize; m + 1];
    // Per row, reset rather than reallocated.
    let mut minv = vec![f64::INFINITY; m + 1];
    let mut used = vec![false; m + 1];
    for i in 1..=n {
        owner[0] = i;
        let mut j0 = 0;
        minv.fill(f64::INFINITY);
        used.fill(false);
        loop {
            used[j0] = true;
            let i0 = owner[j0];
            let mut delta = f64::INFINITY;
            let mut j1 = 0;
            for j in 1..=m {
                if !used[j] {
                    let cur = cost[i0 - 1][j - 1] - u[i0] - v[j];
                    if cur < minv[j] {
                        minv[j] = cur;
                        way[j] = j0;
                    }
                    if minv[j] < delta {
                        delta = minv[j];
                        j1 = j;
                    }
                }
            }
            if j1 == 0 {
                // Only with non-finite costs; stop rather than loop.
                break;
            }
            for j in 0..=m {
                if used[j] {
                    u[owner[j]] += delta;
                    v[j] -= delta;
                } else {
                    minv[j] -= delta;
                }
            }
            j0 = j1;
            if owner[j0] == 0 {
                break;
            }
        }
        // Augment along the alternating path.
        loop {
            let j1 = way[j0];
            owner[j0] = owner[j1];
            j0 = j1;
            if j0 == 0 {
                break;
            }
        }
    }
    let mut out = vec![None; n];
    for j in 1..=m {
        if owner[j] != 0 {
            out[owner[j] - 1] = Some(j - 1);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn brute(cost: &[Vec<f64>]) -> f64 {
        // rows ≤ cols: try every injective map.
        fn rec(cost: &[Vec<f64>], r: usize, used: &mut Vec<bool>) -> f64 {
            if r == cost.len() {
                return 0.0;
            }
            let mut best = f64::INFINITY;
            for c in 0..used.len() {
                if !used[c] {
                    used[c] = true;
                    best = best.min(cost[r][c] + rec(cost, r + 1, used));
                    used[c] = false;
                }
            }
            best
        }
        let cols = cost[0].len();
        if cost.len() <= cols {
            rec(cost, 0, &mut vec![false; cols])
        } else {
            let t: Vec<Vec<f64>> = (0..cols)
                .map(|c| cost.iter().map(|row| row[c]).collect())
                .collect();
            rec(&t, 0, &mut vec![false; cost.len()])
        }
    }

    #[test]
    fn optimal_on_random_matrices() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for _ in 0..200 {
            let (r, c) = (rng.gen_range(1..6), rng.gen_range(1..6));
            let cost: Vec<Vec<f64>> = (0..r)
                .map(|_| (0..c).map(|_| rng.gen_range(0.0..10.0)).collect())
                .collect();
            let a = assign(&cost);
            assert_eq!(a.len(), r);
            assert_eq!(a.iter().flatten().count(), r.min(c));
            let mut seen = vec![false; c];
            let mut total = 0.0;
            for (row, col) in a.iter().enumerate() {
                if let Some(col) = *col {
                    assert!(!seen[col]);
                    seen[col] = true;
                    total += cost[row][col];
                }
            }
            assert!((total - brute(&cost)).abs() < 1e-9);
        }
    }

    #[test]
    fn greedy_would_be_wrong_here() {
        // Greedy takes (0,0) = 1 and is left with (1,1) = 10; optimal is 2 + 2.
        let cost = vec![vec![1.0, 2.0], vec![2.0, 10.0]];
        assert_eq!(assign(&cost), vec![Some(1), Some(0)]);
        assert!(assign(&[]).is_empty());
    }
}
