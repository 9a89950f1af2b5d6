//! Shapes: triangle meshes (obj, ply, rectangle, cube) and analytic spheres and disks.
//!
//! Every shape can be intersected, sampled uniformly by area, and asked for the solid-angle
//! density of sampling it from a reference point (for emitters on it).

pub mod disk;
pub mod mesh;
pub mod obj;
pub mod ply;
pub mod primitives;
pub mod serialized;
pub mod sphere;

use crate::math::{Frame, Ray, Transform, Vec3};
use crate::scene::props::Props;
use crate::scene::SceneResult;

pub use disk::Disk;
pub use mesh::Mesh;
pub use sphere::Sphere;

/// What the loader reads for every shape before its own parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShapeCommon {
    /// `to_world`.
    pub to_world: Transform,
    /// `flip_normals`.
    pub flip: bool,
}

/// Builds a shape's geometry from its own parameters (each plugin's `from_props`).
pub type ShapeFn = fn(&mut Props<'_>, &ShapeCommon) -> SceneResult<Geometry>;

/// The shape registry: one line per plugin (name, the `from_props` in its file). Mesh
/// shapes become [`Geometry::Mesh`]; an analytic shape also adds its `Geometry` variant.
pub const SHAPES: &[(&str, ShapeFn)] = &[
    ("obj", obj::from_props),
    ("ply", ply::from_props),
    ("serialized", serialized::from_props),
    ("rectangle", primitives::rectangle_from_props),
    ("cube", primitives::cube_from_props),
    ("sphere", sphere::from_props),
    ("disk", disk::from_props),
];

/// Every shape's plugin name.
pub fn shape_types() -> Vec<&'static str> {
    SHAPES.iter().map(|(n, _)| *n).collect()
}

/// What an emitter needs of a point on its surface: the position and the normals (an
/// area light's radiance is uniform, so no texture coordinates or derivatives). Rays that
/// only look for emission compute this instead of the whole [`SurfacePoint`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceNormals {
    /// Position.
    pub p: Vec3,
    /// Geometric normal (unit, facing the shape's front side).
    pub ng: Vec3,
    /// Shading normal (unit).
    pub ns: Vec3,
}

/// A point on a surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfacePoint {
    /// Position.
    pub p: Vec3,
    /// Geometric normal (unit, facing the shape's front side).
    pub ng: Vec3,
    /// Shading normal (unit).
    pub ns: Vec3,
    /// Texture coordinates.
    pub uv: [f64; 2],
    /// Position derivative along u (orients anisotropic BSDFs, as Mitsuba's shading frame).
    pub dpdu: Vec3,
    /// Position derivative along v (with `dpdu`, what bump maps perturb).
    pub dpdv: Vec3,
}

impl SurfacePoint {
    /// Its position and normals.
    pub fn normals(&self) -> SurfaceNormals {
        SurfaceNormals {
            p: self.p,
            ng: self.ng,
            ns: self.ns,
        }
    }
}

/// The geometry of one shape, in world space.
#[derive(Debug, Clone)]
pub enum Geometry {
    /// A triangle mesh.
    Mesh(Mesh),
    /// An analytic sphere.
    Sphere(Sphere),
    /// An analytic disk.
    Disk(Disk),
}

impl Geometry {
    /// Number of BVH primitives.
    pub fn primitive_count(&self) -> usize {
        match self {
            Self::Mesh(m) => m.indices.len(),
            Self::Sphere(_) | Self::Disk(_) => 1,
        }
    }

    /// World-space bounds of primitive `i`.
    pub fn bounds(&self, i: usize) -> (Vec3, Vec3) {
        match self {
            Self::Mesh(m) => m.triangle_bounds(i),
            Self::Sphere(s) => s.bounds(),
            Self::Disk(d) => d.bounds(),
        }
    }

    /// Distance along `ray` to primitive `i` in `(t_min, ray.t_max)`, if hit.
    #[inline]
    pub fn intersect(&self, i: usize, ray: &Ray, t_min: f64) -> Option<f64> {
        match self {
            Self::Mesh(m) => m.intersect_triangle(i, ray, t_min),
            Self::Sphere(s) => s.intersect(ray, t_min),
            Self::Disk(d) => d.intersect(ray, t_min),
        }
    }

    /// The position and normals of [`Self::surface`] (the same numbers), without the
    /// rest.
    #[inline]
    pub fn surface_normals(&self, i: usize, ray: &Ray, t: f64) -> SurfaceNormals {
        match self {
            // (A mesh's own path, without the texture coordinates, ran 0.1–0.2% more
            // instructions on checkers and the Cornell box: `surface` inlined otherwise.)
            Self::Mesh(m) => m.surface(i, ray, t).normals(),
            Self::Sphere(s) => {
                let (p, n) = s.point_normal(ray.at(t));
                SurfaceNormals { p, ng: n, ns: n }
            }
            Self::Disk(d) => d.surface_normals(ray.at(t)),
        }
    }

    /// The surface point at distance `t` along `ray` on primitive `i`.
    pub fn surface(&self, i: usize, ray: &Ray, t: f64) -> SurfacePoint {
        match self {
            Self::Mesh(m) => m.surface(i, ray, t),
            Self::Sphere(s) => s.surface(ray.at(t)),
            Self::Disk(d) => d.surface(ray.at(t)),
        }
    }

    /// [`Self::surface`] and its shading frame, `Frame::from_normal_tangent(ns, dpdu)`
    /// (a rectangle's or cube's face holds its own, made once).
    #[inline]
    pub fn surface_frame(&self, i: usize, ray: &Ray, t: f64) -> (SurfacePoint, Frame) {
        let sp = match self {
            Self::Mesh(m) => return m.surface_frame(i, ray, t),
            Self::Sphere(s) => s.surface(ray.at(t)),
            Self::Disk(d) => d.surface(ray.at(t)),
        };
        (sp, Frame::from_normal_tangent(sp.ns, sp.dpdu))
    }

    /// Total surface area.
    pub fn area(&self) -> f64 {
        match self {
            Self::Mesh(m) => m.area(),
            Self::Sphere(s) => s.area(),
            Self::Disk(d) => d.area(),
        }
    }

    /// A point uniformly distributed by area (density `1/area`), with its normals (the
    /// surface point's, without its texture coordinates and derivatives: an area light's
    /// sample needs none).
    pub fn sample_area(&self, u: [f64; 2]) -> SurfaceNormals {
        match self {
            Self::Mesh(m) => m.sample_area(u),
            Self::Sphere(s) => s.sample_area(u),
            Self::Disk(d) => d.sample_area(u),
        }
    }

    /// Number of triangles (0 for analytic shapes).
    pub fn triangle_count(&self) -> usize {
        match self {
            Self::Mesh(m) => m.indices.len(),
            _ => 0,
        }
    }
}
