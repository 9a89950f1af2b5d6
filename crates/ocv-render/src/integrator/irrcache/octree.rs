//! The octree of irradiance records (as pbrt-v1's): a record is stored in every node,
//! at the first depth whose cells are no larger than its region of influence, that the
//! region overlaps; a lookup walks from the root to the leaf holding the point and sees
//! every record stored on the way.

use crate::math::Vec3;

/// Deepest level (cells 2^-16 of the root's edge).
const MAX_DEPTH: u32 = 16;

/// An octree of item indices with spherical regions.
#[derive(Debug, Clone, Default)]
pub struct Octree {
    lo: Vec3,
    hi: Vec3,
    root: Node,
}

#[derive(Debug, Clone, Default)]
struct Node {
    items: Vec<u32>,
    children: Option<Box<[Node; 8]>>,
}

impl Octree {
    /// An octree of the items `(centre, radius)`, indexed by position in `items`.
    pub fn build(items: &[(Vec3, f64)]) -> Self {
        let mut lo = Vec3::splat(f64::INFINITY);
        let mut hi = Vec3::splat(f64::NEG_INFINITY);
        for &(c, r) in items {
            lo = lo.zip(c - Vec3::splat(r), f64::min);
            hi = hi.zip(c + Vec3::splat(r), f64::max);
        }
        let mut tree = Self {
            lo,
            hi,
            root: Node::default(),
        };
        for (i, &(c, r)) in items.iter().enumerate() {
            let (lo, hi) = (tree.lo, tree.hi);
            insert(&mut tree.root, lo, hi, i as u32, c, r, 0);
        }
        tree
    }

    /// Calls `f` with every item whose region may hold `p` (a superset: the caller tests).
    pub fn for_each_near(&self, p: Vec3, mut f: impl FnMut(u32)) {
        let inside = (0..3).all(|a| p[a] >= self.lo[a] && p[a] <= self.hi[a]);
        if !inside {
            return;
        }
        let (mut lo, mut hi) = (self.lo, self.hi);
        let mut node = &self.root;
        loop {
            node.items.iter().for_each(|&i| f(i));
            let Some(children) = &node.children else {
                return;
            };
            let mid = (lo + hi) * 0.5;
            let mut k = 0;
            for a in 0..3 {
                if p[a] > mid[a] {
                    k |= 1 << a;
                }
            }
            (lo, hi) = child_bounds(lo, hi, mid, k);
            node = &children[k];
        }
    }
}

fn child_bounds(lo: Vec3, hi: Vec3, mid: Vec3, k: usize) -> (Vec3, Vec3) {
    let pick = |a: usize, v: &Vec3| {
        if k >> a & 1 == 1 {
            (mid[a], v[a])
        } else {
            (lo[a], mid[a])
        }
    };
    let (x, y, z) = (pick(0, &hi), pick(1, &hi), pick(2, &hi));
    (Vec3::new(x.0, y.0, z.0), Vec3::new(x.1, y.1, z.1))
}

fn insert(node: &mut Node, lo: Vec3, hi: Vec3, item: u32, c: Vec3, r: f64, depth: u32) {
    // Stored here once the cell's diagonal is below the region's box's (2r√3).
    if depth == MAX_DEPTH || (hi - lo).length_squared() < 12.0 * r * r {
        node.items.push(item);
        return;
    }
    let mid = (lo + hi) * 0.5;
    let children = node
        .children
        .get_or_insert_with(|| Box::new(std::array::from_fn(|_| Node::default())));
    for (k, child) in children.iter_mut().enumerate() {
        let (clo, chi) = child_bounds(lo, hi, mid, k);
        let overlaps = (0..3).all(|a| c[a] + r >= clo[a] && c[a] - r <= chi[a]);
        if overlaps {
            insert(child, clo, chi, item, c, r, depth + 1);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every item whose region holds the point is reported (against brute force).
    #[test]
    fn lookups_see_every_item_whose_region_holds_the_point() {
        let mut state = 7u64;
        let mut rand = || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let items: Vec<(Vec3, f64)> = (0..500)
            .map(|_| {
                let c = Vec3::new(rand(), rand(), rand() * 0.1);
                (c, 0.002 + 0.05 * rand() * rand())
            })
            .collect();
        let tree = Octree::build(&items);
        for _ in 0..2000 {
            let p = Vec3::new(rand(), rand(), rand() * 0.1);
            let mut seen = Vec::new();
            tree.for_each_near(p, |i| seen.push(i));
            for (i, &(c, r)) in items.iter().enumerate() {
                if (p - c).length() <= r {
                    assert!(seen.contains(&(i as u32)), "item {i} missed at {p:?}");
                }
            }
            // Far fewer candidates than items: the tree prunes.
            assert!(seen.len() < 200, "{} candidates", seen.len());
        }
    }
}
