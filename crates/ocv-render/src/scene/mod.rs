//! Scenes: loading Mitsuba 3 XML in stages, and the loaded scene that integrators query.
//!
//! Stages: [`xml`] (text → located nodes), [`resolve`] (defaults, `$name`, includes, ids),
//! [`load`] (nodes → objects, with [`props`] checking every property is known and used).

pub mod content;
pub mod instance;
pub mod limits;
pub mod load;
pub mod props;
pub mod resolve;
pub mod source;
pub mod upgrade;
pub mod xml;

use std::path::PathBuf;

use crate::accel::Intersector;
use crate::bsdf::Bsdf;
use crate::camera::Perspective;
use crate::emitter::Emitter;
use crate::film::FilmSpec;
use crate::math::{Color, Frame, Ray, Vec3};
use crate::sampler::SamplerSpec;
use crate::shape::{Geometry, SurfacePoint};

pub use load::{load_file, load_str, AccelKind, LoadOptions};
pub use source::{SceneError, SceneResult};

/// How resource files (meshes, images) are found, for error hints.
pub const RESOURCE_HINT: &str = "relative file names are looked up as Mitsuba 3 does: in the <path> folders of the main scene file, the main scene file's folder (also for files named in included fragments), the working directory, then the folder of the file naming it";

/// What a shape is made of and whether it emits.
#[derive(Debug, Clone, PartialEq)]
pub struct ShapeInfo {
    /// Mitsuba plugin name (`obj`, `rectangle`, ...).
    pub kind: &'static str,
    /// Its id, if any.
    pub id: Option<String>,
    /// Index into [`Scene::bsdfs`].
    pub bsdf: usize,
    /// Index into [`Scene::emitters`] of its area light.
    pub emitter: Option<usize>,
}

/// Emission-only rays look among the emitters first (`Scene::emitter_accel`) when the
/// emitting shapes hold at most this many primitives. Beyond it, a ray aimed at a large
/// emissive mesh would pay two traversals of comparable cost (the emitters', then the
/// occlusion test), where one nearest hit does: `dms` on a 60k-triangle emissive statue
/// took 1.09× the time that way.
pub const EMITTERS_FIRST: usize = 256;

/// A loaded scene.
pub struct Scene {
    /// The file it came from.
    pub path: PathBuf,
    /// Geometry per shape.
    pub geometry: Vec<Geometry>,
    /// Material and emitter per shape.
    pub shapes: Vec<ShapeInfo>,
    /// BSDFs.
    pub bsdfs: Vec<Bsdf>,
    /// Emitters (area lights refer to their shape).
    pub emitters: Vec<Emitter>,
    /// Index of the environment emitter, if any.
    pub environment: Option<usize>,
    /// The camera.
    pub camera: Perspective,
    /// Film settings.
    pub film: FilmSpec,
    /// Sampler settings.
    pub sampler: SamplerSpec,
    /// The scene's `<integrator>` element (or the command line's replacement), which
    /// [`Integrator::from_scene`](crate::integrator::Integrator::from_scene) builds: the
    /// scene describes its integrator but does not own one.
    pub integrator_node: Option<xml::Node>,
    /// Where the scene's root element is (synthetic elements are located there).
    pub root_loc: source::Loc,
    /// Ray intersection.
    pub accel: Box<dyn Intersector>,
    /// A BVH over the emitting shapes alone (empty when none emits), when they hold at
    /// most [`EMITTERS_FIRST`] primitives: a ray that only looks for emission finds its
    /// nearest emitter here, and then needs one occlusion test up to it instead of a
    /// nearest hit among everything
    /// ([`trace_emission`](crate::integrator::emitter_sampling::trace_emission)).
    pub emitter_accel: Option<crate::accel::ObvhsBvh>,
    /// Seconds the intersection backend took to build (part of the load).
    pub accel_build_seconds: f64,
    /// A hash of what the scene was loaded from: the resolved element tree (defaults,
    /// parameters and includes applied) and the bytes of every file it names. Two loads
    /// with equal hashes read the same description (caches key on it).
    pub content_hash: u64,
    /// Every file the scene was read from (scene, includes, meshes, images): outputs must
    /// not overwrite them.
    pub inputs: Vec<PathBuf>,
}

/// A ray's hit on a surface, with its shading frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interaction {
    /// Distance along the ray.
    pub t: f64,
    /// The surface point.
    pub sp: SurfacePoint,
    /// Shape index.
    pub shape: usize,
    /// Shading frame (z = shading normal).
    pub frame: Frame,
}

impl Interaction {
    /// The hit as a BSDF sees it: texture coordinates and differential geometry in the
    /// shading frame.
    #[inline]
    pub fn shading_point(&self) -> crate::bsdf::ShadingPoint {
        crate::bsdf::ShadingPoint {
            uv: self.sp.uv,
            dpdu: self.frame.to_local(self.sp.dpdu),
            dpdv: self.frame.to_local(self.sp.dpdv),
            ng: self.frame.to_local(self.sp.ng),
        }
    }
}

/// Relative offset of spawned rays from their surface.
const RAY_EPSILON: f64 = 1e-7;

/// Most null surfaces (masks, thin sheets) a `volpath` shadow ray crosses.
const MAX_NULL_CROSSINGS: usize = 256;

impl Scene {
    /// Nearest surface along `ray`.
    pub fn intersect(&self, ray: &Ray) -> Option<Interaction> {
        let hit = self.accel.intersect(&self.geometry, ray)?;
        Some(self.interaction(ray, &hit))
    }

    /// The surface interaction of `hit`, the nearest hit of `ray` ([`Scene::intersect`] in
    /// two steps, for callers that look at the hit shape first).
    pub fn interaction(&self, ray: &Ray, hit: &crate::accel::Hit) -> Interaction {
        let shape = hit.shape as usize;
        let (sp, frame) = self.geometry[shape].surface_frame(hit.prim as usize, ray, hit.t);
        Interaction {
            t: hit.t,
            sp,
            shape,
            frame,
        }
    }

    /// How far [`Scene::spawn_ray`] moves a ray's origin off `p` (along the unit normal).
    #[inline]
    pub fn spawn_offset(p: Vec3) -> f64 {
        RAY_EPSILON * (1.0 + p.x.abs().max(p.y.abs()).max(p.z.abs()))
    }

    /// A ray leaving `p` (on a surface with geometric normal `ng`) along `d`, offset off the
    /// surface to avoid self-intersection.
    pub fn spawn_ray(p: Vec3, ng: Vec3, d: Vec3) -> Ray {
        let scale = Self::spawn_offset(p);
        let off = if ng.dot(d) >= 0.0 {
            ng * scale
        } else {
            -ng * scale
        };
        Ray::new(p + off, d)
    }

    /// True when nothing blocks the way from `p` (on a surface with geometric normal `ng`)
    /// to the emitter point of `ds`: both ends are pushed off their surfaces, so neither
    /// surface occludes the segment (environments: a ray to infinity).
    pub fn unoccluded(&self, p: Vec3, ng: Vec3, ds: &crate::emitter::DirectionSample) -> bool {
        Self::shadow_ray(p, ng, ds).is_none_or(|ray| !self.accel.occluded(&self.geometry, &ray))
    }

    /// The segment a shadow ray from `p` (normal `ng`) to the emitter point of `ds` tests,
    /// both ends pushed off their surfaces; `None` when there is nothing to test (the ends
    /// coincide or the offset target lies behind the origin).
    fn shadow_ray(p: Vec3, ng: Vec3, ds: &crate::emitter::DirectionSample) -> Option<Ray> {
        let mut ray = Self::spawn_ray(p, ng, ds.d);
        if ds.dist.is_finite() {
            let q = ds.p;
            let eps = RAY_EPSILON * (1.0 + q.x.abs().max(q.y.abs()).max(q.z.abs()));
            let target = if ds.n.dot(ray.o - q) >= 0.0 {
                q + ds.n * eps
            } else {
                q - ds.n * eps
            };
            let to = target - ray.o;
            let dist = to.length();
            if dist == 0.0 || to.dot(ds.d) <= 0.0 {
                return None;
            }
            ray.d = to / dist;
            ray.t_max = dist * (1.0 - 1e-9);
        }
        Some(ray)
    }

    /// The fraction of light that reaches `p` (normal `ng`) from the emitter point of `ds`
    /// through the surfaces between them, as Mitsuba's `volpath` computes it: the product
    /// of the null transmissions ([`Bsdf::null_transmission`]) of every surface crossed,
    /// zero as soon as one has none. `null_bsdfs[b]` says whether BSDF `b` has a null lobe
    /// ([`Bsdf::has_null_lobe`]), computed once per scene; empty when none has, and then
    /// the segment costs one occlusion test, as [`unoccluded`](Self::unoccluded).
    pub fn transmittance(
        &self,
        p: Vec3,
        ng: Vec3,
        ds: &crate::emitter::DirectionSample,
        null_bsdfs: &[bool],
    ) -> Color {
        let Some(mut ray) = Self::shadow_ray(p, ng, ds) else {
            return Color::ONE;
        };
        if null_bsdfs.is_empty() {
            return if self.accel.occluded(&self.geometry, &ray) {
                Color::ZERO
            } else {
                Color::ONE
            };
        }
        let end = ray.o + ray.d * ray.t_max;
        let mut tr = Color::ONE;
        // Bounded: a segment through that many null surfaces is taken as blocked.
        for _ in 0..MAX_NULL_CROSSINGS {
            let Some(h) = self.intersect(&ray) else {
                return tr;
            };
            let b = self.shapes[h.shape].bsdf;
            if !null_bsdfs.get(b).copied().unwrap_or(false) {
                return Color::ZERO;
            }
            let wo = h.frame.to_local(-ray.d);
            tr *= self.bsdfs[b].null_transmission(&h.shading_point(), wo);
            if tr.is_black() {
                return Color::ZERO;
            }
            let next = Self::spawn_ray(h.sp.p, h.sp.ng, ray.d);
            let t_max = if ray.t_max.is_finite() {
                (end - next.o).dot(ray.d)
            } else {
                f64::INFINITY
            };
            if !(t_max > 0.0) {
                return tr;
            }
            ray = Ray { t_max, ..next };
        }
        Color::ZERO
    }

    /// The solid-angle density with which emitter `e`'s `sample_direction` produces the
    /// direction `d` (unit) from `p`, whatever blocks the way: occlusion does not change a
    /// light's density, and a ray crossing a non-convex light several times sums the area
    /// densities of every crossing (spheres seen from outside: the cone density). This is
    /// the density every sample of a mixture needs for every light (`PAPER.md` §4).
    pub fn emitter_pdf(&self, e: usize, p: Vec3, d: Vec3) -> f64 {
        match &self.emitters[e] {
            Emitter::Point(_) | Emitter::Spot(_) | Emitter::Directional(_) => 0.0,
            Emitter::Constant(_) => crate::emitter::constant::pdf(d),
            Emitter::Envmap(m) => m.pdf(d),
            Emitter::Area(a) => {
                let g = &self.geometry[a.shape];
                if let Geometry::Sphere(s) = g {
                    if s.is_outside(p) {
                        return if s.hit_from_outside(p, d) {
                            crate::emitter::area::cone_pdf(s, p)
                        } else {
                            0.0
                        };
                    }
                }
                let area = g.area();
                let ray = Ray::new(p, d);
                // The reference point may lie on the light itself (a sphere seen from
                // inside): crossings at the point are not crossings.
                let t_min = RAY_EPSILON * (1.0 + p.x.abs().max(p.y.abs()).max(p.z.abs()));
                let mut sum = 0.0;
                let mut add = |h: crate::accel::Hit| {
                    if h.t <= t_min {
                        return;
                    }
                    let sp = g.surface(h.prim as usize, &ray, h.t);
                    let cos = sp.ng.dot(d).abs();
                    let pdf = h.t * h.t / (cos * area);
                    if pdf.is_finite() {
                        sum += pdf;
                    }
                };
                // Small lights (rectangles, disks, boxes): test their primitives directly;
                // large meshes: the BVH, keeping only this shape's hits.
                if g.primitive_count() <= 32 {
                    for prim in 0..g.primitive_count() {
                        if let Some(t) = g.intersect(prim, &ray, t_min) {
                            add(crate::accel::Hit {
                                t,
                                shape: a.shape as u32,
                                prim: prim as u32,
                            });
                        }
                    }
                } else {
                    self.accel
                        .for_each_hit(&self.geometry, &ray, a.shape as u32, &mut add);
                }
                sum
            }
        }
    }

    /// Number of triangles over all meshes.
    pub fn triangle_count(&self) -> usize {
        self.geometry.iter().map(Geometry::triangle_count).sum()
    }
}
