//! The CWBVH of the `obvhs` crate as an [`Intersector`] (`--accel obvhs`): the backend
//! before [`super::WideBvh`], kept as a second opinion and for comparison.

use std::time::Duration;

use obvhs::aabb::Aabb;
use obvhs::cwbvh::{builder::build_cwbvh, CwBvh};
use obvhs::ray::{Ray as BvhRay, RayHit};
use obvhs::{Boundable, BvhBuildParams};

use super::{padded_boxes, prims_in_order, t_bound, traceable, Hit, Intersector, Prim};
use crate::math::{Ray, Vec3};
use crate::shape::Geometry;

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
    /// Builds the BVH over every primitive of `shapes`.
    pub fn build(shapes: &[Geometry]) -> Self {
        let (boxes, ids) = padded_boxes(shapes);
        let boxes: Vec<PrimBox> = boxes
            .iter()
            .map(|&(lo, hi)| PrimBox(Aabb::new(lo.into(), hi.into())))
            .collect();
        let bvh = if boxes.is_empty() {
            CwBvh::default()
        } else {
            build_cwbvh(
                &boxes,
                BvhBuildParams::medium_build(),
                &mut Duration::default(),
            )
        };
        let prims = prims_in_order(shapes, &ids, &bvh.primitive_indices);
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
