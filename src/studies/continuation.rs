//! Continuation order of a study: which neighbour each point starts from.
//!
//! The points of a sweep are solved as a tree grown from a seed in the middle of the grid: the
//! seed starts from the model's default start, every other point waits for its parent (the
//! neighbouring point one step closer to the seed) and starts from the parent's solution.
//! Neighbouring inputs have neighbouring optima, so a warm start needs few iterations and tends
//! to follow the same local optimum along the sweep instead of jumping between optima (posture
//! optima are local, DESIGN.md). Growing from the middle gives two (in a grid, more) branches
//! that run in parallel on separate workers.
//!
//! Parent rule (grid coordinates `g`, seed `c`): step the *last* axis on which `g` differs from
//! `c` one step towards `c`. In a grid this solves the seed's row along the first axis, then
//! fans out along the second.

/// Row-major index of grid coordinates.
pub fn index(shape: &[usize], grid: &[usize]) -> usize {
    grid.iter().zip(shape).fold(0, |acc, (g, n)| acc * n + g)
}

/// Grid coordinates of a row-major index.
pub fn coords(shape: &[usize], mut idx: usize) -> Vec<usize> {
    let mut g = vec![0; shape.len()];
    for a in (0..shape.len()).rev() {
        g[a] = idx % shape[a];
        idx /= shape[a];
    }
    g
}

/// The seed: the middle of each axis (lower middle for an even count).
pub fn seed(shape: &[usize]) -> Vec<usize> {
    shape.iter().map(|n| (n - 1) / 2).collect()
}

/// The parent (by row-major index) of every point; `None` for the seed.
pub fn parents(shape: &[usize]) -> Vec<Option<usize>> {
    let total: usize = shape.iter().product();
    let c = seed(shape);
    (0..total)
        .map(|i| {
            let mut g = coords(shape, i);
            let axis = (0..shape.len()).rev().find(|&a| g[a] != c[a])?;
            if g[axis] > c[axis] {
                g[axis] -= 1;
            } else {
                g[axis] += 1;
            }
            Some(index(shape, &g))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every point reaches the seed by following parents, each step to a grid neighbour.
    fn check_tree(shape: &[usize]) {
        let p = parents(shape);
        let total: usize = shape.iter().product();
        assert_eq!(p.len(), total);
        let seed_idx = index(shape, &seed(shape));
        assert_eq!(p[seed_idx], None);
        assert_eq!(p.iter().filter(|x| x.is_none()).count(), 1);
        for start in 0..total {
            let mut i = start;
            let mut steps = 0;
            while let Some(q) = p[i] {
                let (a, b) = (coords(shape, i), coords(shape, q));
                let dist: usize = a.iter().zip(&b).map(|(x, y)| x.abs_diff(*y)).sum();
                assert_eq!(dist, 1, "parent of {a:?} is {b:?}");
                i = q;
                steps += 1;
                assert!(steps <= total);
            }
            assert_eq!(i, seed_idx);
        }
    }

    #[test]
    fn trees_cover_lines_and_grids() {
        for shape in [
            vec![1],
            vec![2],
            vec![41],
            vec![26],
            vec![4, 5],
            vec![7, 1],
            vec![1, 6],
        ] {
            check_tree(&shape);
        }
    }

    #[test]
    fn a_line_grows_both_ways_from_the_middle() {
        let p = parents(&[5]);
        assert_eq!(p, vec![Some(1), Some(2), None, Some(2), Some(3)]);
    }

    #[test]
    fn index_and_coords_invert() {
        let shape = [3, 4];
        for i in 0..12 {
            assert_eq!(index(&shape, &coords(&shape, i)), i);
        }
        assert_eq!(coords(&shape, 7), vec![1, 3]);
    }
}
