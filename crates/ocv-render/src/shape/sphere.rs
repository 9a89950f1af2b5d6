//! Analytic sphere (Mitsuba `sphere`: `center`, `radius`, `to_world`, `flip_normals`).

use std::f64::consts::PI;

use super::{Geometry, ShapeCommon, SurfacePoint};
use crate::math::{Ray, Transform, Vec3};
use crate::sampling::square_to_uniform_sphere;
use crate::scene::props::Props;
use crate::scene::{SceneError, SceneResult};

/// `sphere`: `center` (0), `radius` (1), `to_world` (applied to the sphere placed by
/// center and radius, as in Mitsuba), `flip_normals`.
pub fn from_props(p: &mut Props<'_>, c: &ShapeCommon) -> SceneResult<Geometry> {
    let center = p.vec3("center", Vec3::ZERO)?;
    let radius = p.float("radius", 1.0)?;
    if radius <= 0.0 {
        return Err(SceneError::at(
            &p.node().loc,
            format!("sphere radius must be > 0, got {radius}"),
        ));
    }
    let to_world = &c.to_world;
    let centre = to_world.point(center);
    let scale = to_world.vector(Vec3::new(1.0, 0.0, 0.0)).length();
    let mut m = to_world.m;
    for row in m.iter_mut().take(3) {
        for v in row.iter_mut().take(3) {
            *v /= scale;
        }
        row[3] = 0.0;
    }
    Ok(Geometry::Sphere(Sphere {
        center: centre,
        radius: radius * scale,
        flip: c.flip,
        orientation: Transform::from_matrix(m).unwrap_or(Transform::IDENTITY),
    }))
}

/// A sphere in world space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sphere {
    /// Centre.
    pub center: Vec3,
    /// Radius (> 0).
    pub radius: f64,
    /// Normals point inwards.
    pub flip: bool,
    /// Orientation of the sphere's own frame (rotation part of `to_world`), which fixes
    /// its (u, v) parameterisation and tangents.
    pub orientation: Transform,
}

impl Sphere {
    /// Bounds.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let r = Vec3::splat(self.radius);
        (self.center - r, self.center + r)
    }

    /// Nearest hit in `(t_min, t_max)`.
    #[inline]
    pub fn intersect(&self, ray: &Ray, t_min: f64) -> Option<f64> {
        let oc = ray.o - self.center;
        let a = ray.d.length_squared();
        let b = oc.dot(ray.d);
        // c computed as |oc|² − r² loses precision far away; use the projected distance.
        let perp = oc - ray.d * (b / a);
        let disc = self.radius * self.radius - perp.length_squared();
        if disc < 0.0 || a == 0.0 {
            return None;
        }
        let c = oc.length_squared() - self.radius * self.radius;
        let q = -(b + b.signum() * (a * disc).sqrt());
        let (t0, t1) = if q == 0.0 { (0.0, 0.0) } else { (c / q, q / a) };
        let (t0, t1) = (t0.min(t1), t0.max(t1));
        [t0, t1].into_iter().find(|t| *t > t_min && *t < ray.t_max)
    }

    /// The surface point at `p` (projected onto the sphere).
    pub fn surface(&self, p: Vec3) -> SurfacePoint {
        let mut n = (p - self.center).normalize();
        let p = self.center + n * self.radius;
        let local = self.orientation.inverse().vector(n);
        let phi = local.y.atan2(local.x);
        let uv = [
            (phi / (2.0 * PI)).rem_euclid(1.0),
            local.z.clamp(-1.0, 1.0).acos() / PI,
        ];
        // Mitsuba's parameterisation: u = φ / 2π, v = θ / π.
        let dpdu = self
            .orientation
            .vector(Vec3::new(-local.y, local.x, 0.0) * (2.0 * PI * self.radius));
        let rd = (local.x * local.x + local.y * local.y).sqrt();
        let dpdv = if rd > 0.0 {
            Vec3::new(local.z * local.x / rd, local.z * local.y / rd, -rd)
        } else {
            Vec3::new(1.0, 0.0, 0.0)
        };
        let dpdv = self.orientation.vector(dpdv * (PI * self.radius));
        if self.flip {
            n = -n;
        }
        SurfacePoint {
            p,
            ng: n,
            ns: n,
            uv,
            dpdu,
            dpdv,
        }
    }

    /// True when `p` is clearly outside (points on the surface count as inside, so a
    /// light sphere's own surface points are sampled by area, never by a degenerate cone).
    pub fn is_outside(&self, p: Vec3) -> bool {
        (p - self.center).length_squared() > self.radius * self.radius * (1.0 + 1e-7)
    }

    /// Area.
    pub fn area(&self) -> f64 {
        4.0 * PI * self.radius * self.radius
    }

    /// A point uniform by area.
    pub fn sample_area(&self, u: [f64; 2]) -> SurfacePoint {
        let d = square_to_uniform_sphere(u);
        self.surface(self.center + d * self.radius)
    }
}
