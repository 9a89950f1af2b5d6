//! Ray intersection behind one small trait. The default backend is [`ObvhsBvh`], the
//! pure-Rust CWBVH of the `obvhs` crate, built over every primitive (triangles and
//! analytic shapes alike); intersection tests run in f64 on our own geometry, the BVH
//! nodes in f32, so it finds exactly the hits of [`BruteForce`]. Intel Embree is the
//! other backend (`accel_embree`, cargo feature `embree`).

mod obvhs;

pub use self::obvhs::ObvhsBvh;

use crate::math::{Ray, Vec3};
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

/// A primitive's bounding box in f32, `(lo, hi)`, padded so that rounding never cuts the
/// primitive off.
type Box32 = ([f32; 3], [f32; 3]);

/// The padded f32 box of every primitive of `shapes`, with its `(shape, primitive)`.
///
/// Each of the six sides gets its own pad, varied a little by a hash of the primitive's
/// index: obvhs's PLOC merges mutual nearest neighbours, and among identical boxes (many
/// copies of one triangle) every cost ties, each node picks its right-hand neighbour, one
/// pair merges per sweep and the build is quadratic (40k copies took 55 s). Distinct sides
/// keep the unions of merged clusters distinct too.
fn padded_boxes(shapes: &[Geometry]) -> (Vec<Box32>, Vec<(u32, u32)>) {
    let mut boxes = Vec::new();
    let mut ids = Vec::new();
    for (s, g) in shapes.iter().enumerate() {
        for p in 0..g.primitive_count() {
            let (lo, hi) = g.bounds(p);
            let k = 6 * boxes.len() as u64;
            let side = |v: Vec3, sign: f64, first: u64| {
                let j = |a: u64| sign * (1.0 + 10.0 * hash_unit(k + first + a));
                let jit = Vec3::new(j(0), j(1), j(2));
                let v = v + v.map(f64::abs) * jit * 1e-6 + jit * 1e-7;
                [v.x as f32, v.y as f32, v.z as f32]
            };
            boxes.push((side(lo, -1.0, 0), side(hi, 1.0, 3)));
            ids.push((s as u32, p as u32));
        }
    }
    (boxes, ids)
}

/// The primitives `order` (indices into `ids`) as traversal reads them.
fn prims_in_order(shapes: &[Geometry], ids: &[(u32, u32)], order: &[u32]) -> Vec<Prim> {
    order
        .iter()
        .map(|&i| {
            let (s, p) = ids[i as usize];
            match &shapes[s as usize] {
                Geometry::Mesh(m) => Prim {
                    v: m.indices[p as usize],
                    shape: s,
                    prim: p,
                },
                _ => Prim {
                    v: [0; 3],
                    shape: s | ANALYTIC,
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

/// Rays the BVH cannot trace (non-finite origin or direction, zero direction) hit nothing.
fn traceable(ray: &Ray) -> bool {
    ray.o.is_finite() && ray.d.is_finite() && ray.d.length_squared() > 0.0 && !ray.t_max.is_nan()
}

/// The f32 distance bound of a traversal that must not lose hits at `t` (f64).
fn t_bound(t: f64) -> f32 {
    if t.is_finite() {
        (t as f32) * (1.0 + 1e-6) + 1e-6
    } else {
        f32::INFINITY
    }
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
