//! Analytic disk (Mitsuba `disk`: the unit disk at z = 0 with normal +z, `to_world`,
//! `flip_normals`).

use std::f64::consts::PI;

use super::{Geometry, ShapeCommon, SurfaceNormals, SurfacePoint};
use crate::math::{Ray, Transform, Vec3};
use crate::sampling::square_to_disk;
use crate::scene::props::Props;
use crate::scene::SceneResult;

/// `disk`: `to_world`, `flip_normals`.
pub fn from_props(_p: &mut Props<'_>, c: &ShapeCommon) -> SceneResult<Geometry> {
    Ok(Geometry::Disk(Disk::new(c.to_world, c.flip)))
}

/// A disk (an ellipse under a general `to_world`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Disk {
    /// Object → world.
    pub to_world: Transform,
    /// Normals point along −z.
    pub flip: bool,
    normal: Vec3,
    area: f64,
}

impl Disk {
    /// A disk placed by `to_world`.
    pub fn new(to_world: Transform, flip: bool) -> Self {
        let ex = to_world.vector(Vec3::new(1.0, 0.0, 0.0));
        let ey = to_world.vector(Vec3::new(0.0, 1.0, 0.0));
        let mut normal = to_world.normal(Vec3::new(0.0, 0.0, 1.0)).normalize();
        if flip {
            normal = -normal;
        }
        Self {
            to_world,
            flip,
            normal,
            area: PI * ex.cross(ey).length(),
        }
    }

    /// Bounds.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let mut lo = Vec3::splat(f64::INFINITY);
        let mut hi = Vec3::splat(f64::NEG_INFINITY);
        for (x, y) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            let p = self.to_world.point(Vec3::new(x, y, 0.0));
            lo = lo.zip(p, f64::min);
            hi = hi.zip(p, f64::max);
        }
        (lo, hi)
    }

    /// Hit in `(t_min, t_max)`.
    #[inline]
    pub fn intersect(&self, ray: &Ray, t_min: f64) -> Option<f64> {
        let inv = self.to_world.inverse();
        let (o, d) = (inv.point(ray.o), inv.vector(ray.d));
        if d.z == 0.0 {
            return None;
        }
        let t = -o.z / d.z;
        let p = o + d * t;
        (t > t_min && t < ray.t_max && p.x * p.x + p.y * p.y <= 1.0).then_some(t)
    }

    /// The position and normals of [`Self::surface`] at `p`.
    pub fn surface_normals(&self, p: Vec3) -> SurfaceNormals {
        SurfaceNormals {
            p,
            ng: self.normal,
            ns: self.normal,
        }
    }

    /// The surface point at `p`.
    pub fn surface(&self, p: Vec3) -> SurfacePoint {
        let local = self.to_world.inverse().point(p);
        let r = (local.x * local.x + local.y * local.y).sqrt();
        let phi = local.y.atan2(local.x);
        SurfacePoint {
            p,
            ng: self.normal,
            ns: self.normal,
            uv: [r, (phi / (2.0 * PI)).rem_euclid(1.0)],
            dpdu: self.to_world.vector(Vec3::new(phi.cos(), phi.sin(), 0.0)),
            dpdv: self
                .to_world
                .vector(Vec3::new(-phi.sin(), phi.cos(), 0.0) * (2.0 * PI * r)),
        }
    }

    /// Area.
    pub fn area(&self) -> f64 {
        self.area
    }

    /// A point uniform by area.
    pub fn sample_area(&self, u: [f64; 2]) -> SurfaceNormals {
        let d = square_to_disk(u);
        self.surface_normals(self.to_world.point(Vec3::new(d[0], d[1], 0.0)))
    }
}
