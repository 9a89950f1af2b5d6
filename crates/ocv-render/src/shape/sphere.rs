//! Analytic sphere (Mitsuba `sphere`: `center`, `radius`, `to_world`, `flip_normals`).

use std::f64::consts::PI;

use super::{Geometry, ShapeCommon, SurfaceNormals, SurfacePoint};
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
        let (oc, a, b, disc) = self.chord(ray.o, ray.d);
        if disc < 0.0 || a == 0.0 {
            return None;
        }
        let c = oc.length_squared() - self.radius * self.radius;
        let q = -(b + b.signum() * (a * disc).sqrt());
        let (t0, t1) = if q == 0.0 { (0.0, 0.0) } else { (c / q, q / a) };
        let (t0, t1) = (t0.min(t1), t0.max(t1));
        [t0, t1].into_iter().find(|t| *t > t_min && *t < ray.t_max)
    }

    /// Whether the ray from `o` (outside the sphere: [`Sphere::is_outside`]) along `d`
    /// meets the sphere: exactly [`Sphere::intersect`]`(&Ray::new(o, d), 0.0).is_some()`
    /// without the square root. From outside, both crossings lie on the side the centre
    /// is on, so there is one in front exactly when the discriminant is not negative and
    /// the centre lies ahead (`b < 0`; `b = 0` gives two crossings behind, as there).
    #[inline]
    pub fn hit_from_outside(&self, o: Vec3, d: Vec3) -> bool {
        let (_, a, b, disc) = self.chord(o, d);
        !(disc < 0.0 || a == 0.0) && b < 0.0
    }

    /// For the line `o + t·d`: `o − centre`, `|d|²`, `(o − centre)·d` and the
    /// discriminant `r² − (distance of the line from the centre)²`, from the projected
    /// distance because `|oc|² − r²` loses precision far away.
    #[inline]
    fn chord(&self, o: Vec3, d: Vec3) -> (Vec3, f64, f64, f64) {
        let oc = o - self.center;
        let a = d.length_squared();
        let b = oc.dot(d);
        let perp = oc - d * (b / a);
        (oc, a, b, self.radius * self.radius - perp.length_squared())
    }

    /// The point at `p` projected onto the sphere and its outward normal (inward when
    /// flipped): what an area light's sample needs, without `surface`'s uv and derivatives.
    #[inline]
    pub fn point_normal(&self, p: Vec3) -> (Vec3, Vec3) {
        let n = (p - self.center).normalize();
        let p = self.center + n * self.radius;
        (p, if self.flip { -n } else { n })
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
    pub fn sample_area(&self, u: [f64; 2]) -> SurfaceNormals {
        let d = square_to_uniform_sphere(u);
        let (p, n) = self.point_normal(self.center + d * self.radius);
        SurfaceNormals { p, ng: n, ns: n }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hit_from_outside_decides_as_intersect_does() {
        let s = Sphere {
            center: Vec3::new(0.3, -0.2, 0.5),
            radius: 0.7,
            flip: false,
            orientation: Transform::IDENTITY,
        };
        let (mut hits, mut grazing) = (0, 0);
        let mut rng = ocv_estimators::testbed::Rng::new(11, 0);
        for i in 0..200_000u64 {
            let mut u = || rng.uniform() * 2.0 - 1.0;
            let o = s.center + Vec3::new(u(), u(), u()) * 3.0;
            if !s.is_outside(o) {
                continue;
            }
            // Half the directions aimed near the silhouette, where the two could differ.
            let d = if i % 2 == 0 {
                Vec3::new(u(), u(), u())
            } else {
                let to = s.center - o;
                let side = to.cross(Vec3::new(u(), u(), u())).normalize();
                let edge = s.center + side * s.radius * (1.0 + 1e-9 * u()) - o;
                grazing += 1;
                edge
            };
            let want = s.intersect(&Ray::new(o, d), 0.0).is_some();
            assert_eq!(s.hit_from_outside(o, d), want, "o {o:?} d {d:?}");
            hits += usize::from(want);
        }
        assert!(
            hits > 20_000 && grazing > 50_000,
            "{hits} hits, {grazing} grazing"
        );
    }
}
