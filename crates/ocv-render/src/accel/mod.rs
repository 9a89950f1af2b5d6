//! Ray intersection behind one small trait. The default backend is [`ObvhsBvh`], the
//! pure-Rust CWBVH of the `obvhs` crate, built over every primitive (triangles and
//! analytic shapes alike); intersection tests run in f64 on our own geometry, the BVH
//! nodes in f32, so it finds exactly the hits of [`BruteForce`]. Intel Embree is the
//! other backend (`accel_embree`, cargo feature `embree`).

mod obvhs;

pub use self::obvhs::ObvhsBvh;

use crate::math::Ray;
use crate::shape::Geometry;

/// The nearest hit of a ray.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// Distance along the ray.
    pub t: f64,
    /// Shape index.
    pub shape: u32,
    /// Primitive (triangle) within the shape.
    pub prim: u32,
}

/// A ray-intersection backend.
pub trait Intersector: Send + Sync {
    /// Nearest hit in `(0, ray.t_max)`.
    fn intersect(&self, shapes: &[Geometry], ray: &Ray) -> Option<Hit>;
    /// True when anything lies in `(0, ray.t_max)`.
    fn occluded(&self, shapes: &[Geometry], ray: &Ray) -> bool;
    /// Calls `f` for every hit in `(0, ray.t_max)` with shape `shape`, in no order.
    fn for_each_hit(&self, shapes: &[Geometry], ray: &Ray, shape: u32, f: &mut dyn FnMut(Hit));
    /// Backend name.
    fn name(&self) -> &'static str;
}

/// Rays the BVH cannot trace (non-finite origin or direction, zero direction) hit nothing.
pub(crate) fn traceable(ray: &Ray) -> bool {
    ray.o.is_finite() && ray.d.is_finite() && ray.d.length_squared() > 0.0 && !ray.t_max.is_nan()
}

/// Brute force over every primitive: the reference the BVH is tested against.
pub struct BruteForce;

impl Intersector for BruteForce {
    fn intersect(&self, shapes: &[Geometry], ray: &Ray) -> Option<Hit> {
        let mut r = *ray;
        let mut best = None;
        for (s, g) in shapes.iter().enumerate() {
            for p in 0..g.primitive_count() {
                if let Some(t) = g.intersect(p, &r, 0.0) {
                    r.t_max = t;
                    best = Some(Hit {
                        t,
                        shape: s as u32,
                        prim: p as u32,
                    });
                }
            }
        }
        best
    }

    fn occluded(&self, shapes: &[Geometry], ray: &Ray) -> bool {
        self.intersect(shapes, ray).is_some()
    }

    fn for_each_hit(&self, shapes: &[Geometry], ray: &Ray, shape: u32, f: &mut dyn FnMut(Hit)) {
        let g = &shapes[shape as usize];
        for p in 0..g.primitive_count() {
            if let Some(t) = g.intersect(p, ray, 0.0) {
                f(Hit {
                    t,
                    shape,
                    prim: p as u32,
                });
            }
        }
    }

    fn name(&self) -> &'static str {
        "brute-force"
    }
}
