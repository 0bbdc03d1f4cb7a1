//! Broad phase: a uniform cell grid (cell size >= 2 r_max + skin) that lists every pair
//! closer than r_i + r_j + skin (a Verlet list). The world rebuilds it when the largest
//! displacement since the last build exceeds half the skin, so no contact can be missed.

use super::math::Vec3;
use super::team::Team;

/// Interactions (or particles) per parallel work item, for the step's passes and the
/// neighbour search; fixed so that partial sums and output orders, and therefore results,
/// do not depend on the number of threads.
pub(crate) const CHUNK: usize = 512;

/// Sorted, unique pairs (i < j) with gap below `skin` (m), searched on `team`.
pub fn candidate_pairs(team: &Team, pos: &[Vec3], radius: &[f64], skin: f64) -> Vec<(u32, u32)> {
    let n = pos.len();
    if n < 2 {
        return Vec::new();
    }
    let grid = Grid::new(pos, radius, skin);
    let chunks: Vec<Vec<(u32, u32)>> = team.map((0..n.div_ceil(CHUNK)).collect(), |c, _| {
        let mut out = Vec::new();
        let mut mine = Vec::new();
        for i in c * CHUNK..((c + 1) * CHUNK).min(n) {
            mine.clear();
            let ci = grid.cell_of(pos[i]);
            for dz in -1i64..=1 {
                for dy in -1i64..=1 {
                    for dx in -1i64..=1 {
                        let Some(cell) = grid.neighbour(ci, dx, dy, dz) else {
                            continue;
                        };
                        for &j in grid.members(cell) {
                            let j = j as usize;
                            if j <= i {
                                continue;
                            }
                            let reach = radius[i] + radius[j] + skin;
                            if (pos[j] - pos[i]).norm_squared() < reach * reach {
                                mine.push(j as u32);
                            }
                        }
                    }
                }
            }
            mine.sort_unstable();
            out.extend(mine.iter().map(|&j| (i as u32, j)));
        }
        out
    });
    chunks.concat()
}

/// Cell order of the particles (a permutation), for spatial sorting.
pub fn cell_order(pos: &[Vec3], radius: &[f64], skin: f64) -> Vec<u32> {
    if pos.is_empty() {
        return Vec::new();
    }
    let grid = Grid::new(pos, radius, skin);
    grid.order
}

/// Dense uniform grid with counting-sorted members.
struct Grid {
    origin: Vec3,
    inv_h: f64,
    dims: [i64; 3],
    start: Vec<u32>,
    order: Vec<u32>,
}

impl Grid {
    fn new(pos: &[Vec3], radius: &[f64], skin: f64) -> Self {
        let (mut lo, mut hi) = (pos[0], pos[0]);
        for p in pos {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        let r_max = radius.iter().copied().fold(0.0, f64::max);
        let extent = hi - lo;
        let mut h = (2.0 * r_max + skin).max(1e-300);
        // Keep the grid within a few cells per particle even for sparse scenes.
        let cap = (4 * pos.len()).max(64) as f64;
        while (extent.x / h + 1.0) * (extent.y / h + 1.0) * (extent.z / h + 1.0) > cap {
            h *= 1.5;
        }
        let dims = [0, 1, 2].map(|k| (extent[k] / h) as i64 + 1);
        let mut grid = Grid {
            origin: lo,
            inv_h: 1.0 / h,
            dims,
            start: Vec::new(),
            order: Vec::new(),
        };
        let ncell = (dims[0] * dims[1] * dims[2]) as usize;
        let cells: Vec<usize> = pos.iter().map(|&p| grid.index(grid.cell_of(p))).collect();
        let mut start = vec![0u32; ncell + 1];
        for &c in &cells {
            start[c + 1] += 1;
        }
        for c in 0..ncell {
            start[c + 1] += start[c];
        }
        let mut fill = start[..ncell].to_vec();
        let mut order = vec![0u32; pos.len()];
        for (i, &c) in cells.iter().enumerate() {
            order[fill[c] as usize] = i as u32;
            fill[c] += 1;
        }
        grid.start = start;
        grid.order = order;
        grid
    }

    fn cell_of(&self, p: Vec3) -> [i64; 3] {
        let d = (p - self.origin) * self.inv_h;
        [0, 1, 2].map(|k| (d[k] as i64).clamp(0, self.dims[k] - 1))
    }

    fn index(&self, c: [i64; 3]) -> usize {
        ((c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]) as usize
    }

    fn neighbour(&self, c: [i64; 3], dx: i64, dy: i64, dz: i64) -> Option<usize> {
        let n = [c[0] + dx, c[1] + dy, c[2] + dz];
        if (0..3).all(|k| (0..self.dims[k]).contains(&n[k])) {
            Some(self.index(n))
        } else {
            None
        }
    }

    fn members(&self, cell: usize) -> &[u32] {
        &self.order[self.start[cell] as usize..self.start[cell + 1] as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn grid_finds_exactly_the_brute_force_pairs() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(7);
        let n = 600;
        let pos: Vec<Vec3> = (0..n)
            .map(|_| {
                Vec3::new(
                    rng.random::<f64>(),
                    rng.random::<f64>(),
                    0.3 * rng.random::<f64>(),
                )
            })
            .collect();
        let radius: Vec<f64> = (0..n).map(|_| 0.02 + 0.02 * rng.random::<f64>()).collect();
        let skin = 0.01;
        let mut brute = Vec::new();
        for i in 0..n {
            for j in i + 1..n {
                let reach = radius[i] + radius[j] + skin;
                if (pos[j] - pos[i]).norm_squared() < reach * reach {
                    brute.push((i as u32, j as u32));
                }
            }
        }
        assert!(!brute.is_empty());
        assert_eq!(candidate_pairs(&Team::new(2), &pos, &radius, skin), brute);
    }
}
