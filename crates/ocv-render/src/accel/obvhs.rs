//! The CWBVH of the `obvhs` crate as an [`Intersector`] (`--accel obvhs`, the default
//! backend): f32 nodes, our own f64 primitive tests.

use obvhs::aabb::Aabb;
use obvhs::bvh2::reinsertion::ReinsertionOptimizer;
use obvhs::cwbvh::{bvh2_to_cwbvh::bvh2_to_cwbvh, CwBvh};
use obvhs::ploc::PlocBuilder;
use obvhs::ray::{Ray as BvhRay, RayHit};
use obvhs::{Boundable, BvhBuildParams};

use super::{traceable, Hit, Intersector};
use crate::math::{Ray, Vec3};
use crate::shape::Geometry;

/// One BVH primitive as traversal reads it, in BVH order: a triangle's vertex indices
/// (read straight from the mesh's positions, one load fewer than through its index
/// array), or an analytic shape, tested through its [`Geometry`]. 20 bytes; copying each
/// triangle's f64 vertices into the record instead (80 bytes) measured 0.77× on a
/// 1M-triangle mesh (cache misses; shared vertices stay in cache). See ARCHITECTURE.md.
#[derive(Clone, Copy)]
struct Prim {
    /// The triangle's vertex indices (unused for analytic shapes).
    v: [u32; 3],
    /// Shape index; the high bit marks an analytic shape.
    shape: u32,
    /// Primitive within the shape.
    prim: u32,
}

const ANALYTIC: u32 = 1 << 31;

impl Prim {
    #[inline(always)]
    fn hit(&self, shapes: &[Geometry], ray: &Ray) -> Option<f64> {
        match &shapes[(self.shape & !ANALYTIC) as usize] {
            Geometry::Mesh(m) if self.shape & ANALYTIC == 0 => {
                m.intersect_indexed(self.v, ray, 0.0)
            }
            g => g.intersect(self.prim as usize, ray, 0.0),
        }
    }

    #[inline(always)]
    fn shape(&self) -> u32 {
        self.shape & !ANALYTIC
    }
}

/// The padded f32 box of every primitive of `shapes` (padded so that rounding never cuts
/// the primitive off), as obvhs builds from it, shape by shape in primitive order.
///
/// Each of the six sides gets its own pad, varied a little by a hash of the primitive's
/// index: obvhs's PLOC merges mutual nearest neighbours, and among identical boxes (many
/// copies of one triangle) every cost ties, each node picks its right-hand neighbour, one
/// pair merges per sweep and the build is quadratic (40k copies took 55 s). Distinct sides
/// keep the unions of merged clusters distinct too.
fn padded_boxes(shapes: &[Geometry]) -> Vec<PrimBox> {
    let total = shapes.iter().map(Geometry::primitive_count).sum();
    let mut boxes = Vec::with_capacity(total);
    for g in shapes {
        for p in 0..g.primitive_count() {
            let (lo, hi) = g.bounds(p);
            let k = 6 * boxes.len() as u64;
            let side = |v: Vec3, sign: f64, first: u64| {
                let j = |a: u64| sign * (1.0 + 10.0 * hash_unit(k + first + a));
                let jit = Vec3::new(j(0), j(1), j(2));
                let v = v + v.map(f64::abs) * jit * 1e-6 + jit * 1e-7;
                glam::Vec3A::new(v.x as f32, v.y as f32, v.z as f32)
            };
            // Straight into obvhs's box type: a second array of boxes would add 24 bytes
            // per primitive to the build's peak memory.
            boxes.push(PrimBox(Aabb::new(side(lo, -1.0, 0), side(hi, 1.0, 3))));
        }
    }
    boxes
}

/// The primitives `order` (indices into [`padded_boxes`]'s order: shape by shape) as
/// traversal reads them. The `(shape, primitive)` of an index comes from the shapes'
/// first indices (a table of 8 bytes per primitive held through the build was 2.5% of
/// its peak).
fn prims_in_order(shapes: &[Geometry], order: &[u32]) -> Vec<Prim> {
    let mut starts = Vec::with_capacity(shapes.len());
    let mut next = 0u32;
    for g in shapes {
        starts.push(next);
        next += g.primitive_count() as u32;
    }
    order
        .iter()
        .map(|&i| {
            // The last shape starting at or before i that holds primitives.
            let s = starts.partition_point(|&first| first <= i) - 1;
            let p = i - starts[s];
            match &shapes[s] {
                Geometry::Mesh(m) => Prim {
                    v: m.indices[p as usize],
                    shape: s as u32,
                    prim: p,
                },
                _ => Prim {
                    v: [0; 3],
                    shape: s as u32 | ANALYTIC,
                    prim: p,
                },
            }
        })
        .collect()
}

/// A number in [0, 1) from `i` (splitmix64's finaliser).
fn hash_unit(i: u64) -> f64 {
    let mut z = i.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    (z ^ (z >> 31)) as f64 / 2f64.powi(64)
}

/// The f32 distance bound of a traversal that must not lose hits at `t` (f64).
fn t_bound(t: f64) -> f32 {
    if t.is_finite() {
        (t as f32) * (1.0 + 1e-6) + 1e-6
    } else {
        f32::INFINITY
    }
}

#[derive(Clone, Copy)]
struct PrimBox(Aabb);

impl Boundable for PrimBox {
    fn aabb(&self) -> Aabb {
        self.0
    }
}

fn to_f32(v: Vec3) -> glam::Vec3A {
    glam::Vec3A::new(v.x as f32, v.y as f32, v.z as f32)
}

fn bvh_ray(ray: &Ray) -> BvhRay {
    // Negative zeros become positive ones: obvhs's CWBVH picks the traversal octant from
    // the sign bits, and a direction such as (−0, −0, 1) (the negation of an axis-aligned
    // light direction) then missed everything.
    let d = to_f32(ray.d) + glam::Vec3A::ZERO;
    // The traversal starts a little behind the origin (and ends as far beyond `t_max`):
    // with the origin on a wall's own flat box, obvhs's f32 slab tests lost the adjacent
    // wall when it lay within about 10⁻⁵ (rays leaving a room's corner; 15 of 786k bounce
    // rays in the Cornell box). The primitives are still tested on `ray` itself, in f64.
    let back = 1e-4 * (1.0 + ray.o.map(f64::abs).max_component()) / ray.d.length();
    BvhRay::new(
        to_f32(ray.o - ray.d * back),
        d,
        0.0,
        t_bound(ray.t_max + back),
    )
}

/// The `obvhs` CWBVH backend.
pub struct ObvhsBvh {
    bvh: CwBvh,
    /// The primitives, in BVH order.
    prims: Vec<Prim>,
}

impl ObvhsBvh {
    /// Builds the BVH over every primitive of `shapes`: obvhs's `build_cwbvh` (PLOC,
    /// reinsertion, conversion to the 8-wide CWBVH, with `medium_build`'s settings, and in
    /// debug builds its validation), done here step by step so that a release build frees
    /// the boxes before the conversion, the build's peak (its table of decisions alone is
    /// 56 bytes per binary node).
    pub fn build(shapes: &[Geometry]) -> Self {
        let boxes = padded_boxes(shapes);
        if boxes.is_empty() {
            return Self {
                bvh: CwBvh::default(),
                prims: Vec::new(),
            };
        }
        let config = BvhBuildParams::medium_build();
        let n = boxes.len() as u32;
        let mut bvh2 = PlocBuilder::with_capacity(boxes.len()).build(
            config.ploc_search_distance,
            &boxes,
            (0..n).collect(),
            config.sort_precision,
            config.search_depth_threshold,
        );
        ReinsertionOptimizer::default().run(&mut bvh2, config.reinsertion_batch_ratio, None);
        // Debug builds check both BVHs against the boxes, as `build_cwbvh` does (its
        // validation is compiled in debug builds only), so the boxes live through the
        // conversion there; release builds free them first.
        #[cfg(debug_assertions)]
        bvh2.validate(&boxes, false, config.pre_split);
        #[cfg(not(debug_assertions))]
        drop(boxes);
        let bvh = bvh2_to_cwbvh(&bvh2, config.max_prims_per_leaf.clamp(1, 3), true, false);
        #[cfg(debug_assertions)]
        bvh.validate(&boxes, false);
        drop(bvh2);
        let prims = prims_in_order(shapes, &bvh.primitive_indices);
        Self { bvh, prims }
    }

    /// The number of CWBVH levels (0 when empty): a balanced tree over n primitives has
    /// about log₈ n; a degenerate build shows as a deep one.
    pub fn depth(&self) -> usize {
        let parents = self.bvh.compute_parents();
        let mut depth = vec![0usize; parents.len()];
        // Children are stored after their parents, so one forward sweep suffices.
        for i in 1..parents.len() {
            depth[i] = depth[parents[i] as usize] + 1;
        }
        depth.iter().max().map_or(0, |d| d + 1)
    }
}

impl Intersector for ObvhsBvh {
    fn intersect(&self, shapes: &[Geometry], ray: &Ray) -> Option<Hit> {
        if self.prims.is_empty() || !traceable(ray) {
            return None;
        }
        let mut best: Option<Hit> = None;
        let mut r = *ray;
        let mut rh = RayHit::none();
        self.bvh.ray_traverse(bvh_ray(ray), &mut rh, |_, id| {
            let prim = &self.prims[id];
            match prim.hit(shapes, &r) {
                Some(t) => {
                    r.t_max = t;
                    best = Some(Hit {
                        t,
                        shape: prim.shape(),
                        prim: prim.prim,
                    });
                    t_bound(t)
                }
                None => f32::INFINITY,
            }
        });
        best
    }

    fn occluded(&self, shapes: &[Geometry], ray: &Ray) -> bool {
        if self.prims.is_empty() || !traceable(ray) {
            return false;
        }
        !self.bvh.ray_traverse_miss(bvh_ray(ray), |_, id| {
            if self.prims[id].hit(shapes, ray).is_some() {
                0.0
            } else {
                f32::INFINITY
            }
        })
    }

    fn for_each_hit(&self, shapes: &[Geometry], ray: &Ray, shape: u32, f: &mut dyn FnMut(Hit)) {
        if self.prims.is_empty() || !traceable(ray) {
            return;
        }
        self.bvh.ray_traverse_anyhit(bvh_ray(ray), |_, id| {
            let prim = &self.prims[id];
            if prim.shape() == shape {
                if let Some(t) = prim.hit(shapes, ray) {
                    f(Hit {
                        t,
                        shape,
                        prim: prim.prim,
                    });
                }
            }
        });
    }

    fn name(&self) -> &'static str {
        "obvhs-cwbvh"
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Transform;
    use crate::shape::mesh::{Mesh, MeshData};

    fn mesh(triangles: u32) -> Geometry {
        let positions = (0..triangles + 2)
            .map(|i| Vec3::new(f64::from(i), f64::from(i % 2), 0.0))
            .collect();
        let indices = (0..triangles).map(|t| [t, t + 1, t + 2]).collect();
        let data = MeshData {
            positions,
            indices,
            ..MeshData::default()
        };
        Geometry::Mesh(Mesh::new(data, &Transform::IDENTITY, false, true))
    }

    /// A BVH index names the right (shape, primitive) with empty shapes anywhere, as the
    /// boxes were laid out: shape by shape.
    #[test]
    fn primitive_indices_map_to_their_shapes_past_empty_ones() {
        let shapes = [mesh(0), mesh(2), mesh(0), mesh(0), mesh(3), mesh(0)];
        assert_eq!(padded_boxes(&shapes).len(), 5);
        let prims = prims_in_order(&shapes, &[4, 0, 3, 1, 2]);
        let got: Vec<_> = prims.iter().map(|p| (p.shape(), p.prim, p.v)).collect();
        assert_eq!(
            got,
            [
                (4, 2, [2, 3, 4]),
                (1, 0, [0, 1, 2]),
                (4, 1, [1, 2, 3]),
                (1, 1, [1, 2, 3]),
                (4, 0, [0, 1, 2]),
            ]
        );
    }
}
