//! `area`: an emitter on a shape, emitting `radiance` from its front side only.
//!
//! | parameter | type | default |
//! |---|---|---|
//! | `radiance` | rgb, float or spectrum | required |
//!
//! Sampling: by area (`p = dist² / (|cos θ_l| A)` in solid angle) for meshes and disks;
//! spheres seen from outside are sampled uniformly in the cone they subtend
//! (`p = 1 / (2π (1 − cos θ_max))`), from inside by area — as Mitsuba 3 does.
//!
//! ```xml
//! <shape type="rectangle"><emitter type="area"><rgb name="radiance" value="10"/></emitter></shape>
//! ```

use crate::math::{Color, Frame, Vec3};
use crate::sampling::{square_to_uniform_cone, uniform_cone_pdf};
use crate::scene::props::Props;
use crate::scene::{SceneError, SceneResult};
use crate::shape::{Geometry, Sphere, SurfaceNormals};

use super::DirectionSample;

/// Area light.
#[derive(Debug, Clone, PartialEq)]
pub struct AreaLight {
    /// Index of the shape it is attached to.
    pub shape: usize,
    /// Emitted radiance.
    pub radiance: Color,
}

impl AreaLight {
    /// `area` on shape `shape`: `radiance` (required).
    pub fn from_props(p: &mut Props<'_>, shape: usize) -> SceneResult<Self> {
        let radiance = p
            .emission_opt("radiance")?
            .ok_or_else(|| SceneError::at(&p.node().loc, "an area emitter needs a \"radiance\""))?;
        Ok(Self { shape, radiance })
    }

    /// Radiance leaving a point of shading normal `n` towards the viewer, the ray
    /// travelling along `d` (one-sided, uniform).
    #[inline]
    pub fn eval(&self, n: Vec3, d: Vec3) -> Color {
        if n.dot(-d) > 0.0 {
            self.radiance
        } else {
            Color::ZERO
        }
    }

    pub(crate) fn sample_direction(
        &self,
        g: &Geometry,
        p: Vec3,
        u: [f64; 2],
    ) -> Option<DirectionSample> {
        if let Geometry::Sphere(s) = g {
            if let Some(cone) = SphereCone::new(s, p) {
                return Some(self.sample_cone(s, &cone, p, u));
            }
        }
        let q = g.sample_area(u);
        let to = q.p - p;
        let dist2 = to.length_squared();
        let dist = dist2.sqrt();
        if dist == 0.0 {
            return None;
        }
        let d = to / dist;
        let cos = q.ng.dot(-d).abs();
        let pdf = dist2 / (cos * g.area());
        if !(pdf.is_finite() && pdf > 0.0) {
            return None;
        }
        Some(DirectionSample {
            d,
            dist,
            p: q.p,
            n: q.ng,
            pdf,
            weight: self.eval(q.ns, d) / pdf,
            delta: false,
        })
    }

    /// A direction drawn uniformly in `cone`, the cone sphere `s` (this light's shape)
    /// subtends from `p`. (Inlined in both callers: as a call, returning its sample
    /// through memory, it cost `dms` 2.7% of its instructions on checkers at SPE 64.)
    #[inline(always)]
    pub fn sample_cone(
        &self,
        s: &Sphere,
        cone: &SphereCone,
        p: Vec3,
        u: [f64; 2],
    ) -> DirectionSample {
        let d = cone.frame.to_world(square_to_uniform_cone(u, cone.cos_max));
        // Intersect the sampled direction with the sphere (nearest point).
        let ray = crate::math::Ray::new(p, d);
        let t = s.intersect(&ray, 0.0).unwrap_or(cone.dc * cone.cos_max);
        // The radiance is uniform: the point and normal suffice (no uv).
        let (q, n) = s.point_normal(ray.at(t));
        let pdf = cone.pdf;
        let le = self.eval(n, d);
        DirectionSample {
            d,
            dist: t,
            p: q,
            n,
            pdf,
            weight: le / pdf,
            delta: false,
        }
    }

    /// Density of sampling the direction from `p` that reaches `q` on this light.
    pub fn pdf_direction(&self, g: &Geometry, p: Vec3, q: &SurfaceNormals) -> f64 {
        if let Geometry::Sphere(s) = g {
            if s.is_outside(p) {
                return cone_pdf(s, p);
            }
        }
        let to = q.p - p;
        let dist2 = to.length_squared();
        let cos = q.ng.dot(to).abs() / dist2.sqrt();
        let pdf = dist2 / (cos * g.area());
        if pdf.is_finite() {
            pdf
        } else {
            0.0
        }
    }
}

/// The cone a sphere light subtends from a point outside it, as its sampling uses it. The
/// same for every direction from the point, so an integrator drawing many directions at
/// one shading point (`dms`) computes it once
/// ([`crate::integrator::lights::GroupsAt`]).
#[derive(Debug, Clone, Copy)]
pub struct SphereCone {
    frame: Frame,
    /// Distance to the centre.
    dc: f64,
    cos_max: f64,
    /// The density of each direction of the cone.
    pdf: f64,
}

impl SphereCone {
    /// The cone of `s` from `p`; `None` unless `p` is outside (points on the surface
    /// count as inside: they sample by area).
    #[inline]
    pub fn new(s: &Sphere, p: Vec3) -> Option<Self> {
        s.is_outside(p).then(|| Self::from_outside(s, p))
    }

    /// The cone of `s` from `p`, which [`Sphere::is_outside`] says is outside.
    #[inline]
    pub fn from_outside(s: &Sphere, p: Vec3) -> Self {
        let to_c = s.center - p;
        let dc = to_c.length();
        let sin_max = s.radius / dc;
        let cos_max = (1.0 - sin_max * sin_max).max(0.0).sqrt();
        Self {
            frame: Frame::from_normal(to_c / dc),
            dc,
            cos_max,
            pdf: uniform_cone_pdf(cos_max),
        }
    }
}

/// A cheap test that rules out most directions missing sphere `s` from near `p`: the unit
/// direction `w` towards its centre and a cosine `c` such that a direction `d` with
/// `d·w < c` misses the sphere from `p` and from every origin within `offset` of `p`, in
/// the f64 arithmetic of [`Sphere::intersect`] and [`Sphere::hit_from_outside`] too.
/// `None` when `p` lies within twice the sphere's radius (plus `offset`): no cone is
/// narrow enough there to be worth it.
///
/// The cone is the sphere's from `p` with the radius grown by `offset` (an origin within
/// `offset` of `p` sees the sphere's centre at most that much nearer any line along `d`),
/// then by 10⁻⁹ relatively, and its cosine lowered by 10⁻⁹. The f64 tests err by a few
/// units in the last place of the centre's distance; 10⁻⁹ of the cosine is more than
/// 10⁵ times that at any distance, as the cone's half-angle is at most 30°.
#[inline]
pub fn sphere_cull(s: &Sphere, p: Vec3, offset: f64) -> Option<(Vec3, f64)> {
    ball_cull(s.center, s.radius, p, offset)
}

/// [`sphere_cull`] of the ball of `center` and `radius`: a direction `d` with `d·w < c`
/// misses everything in it. For any other shape inside the ball (a light's bounding
/// ball), the f64 tests that find its hits err in angle by some 10⁻¹⁵ of the distance
/// over itself, far below the 10⁻⁹ lowered off the cosine.
#[inline]
pub fn ball_cull(center: Vec3, radius: f64, p: Vec3, offset: f64) -> Option<(Vec3, f64)> {
    let to_c = center - p;
    let dc = to_c.length();
    let r = (radius + offset) * (1.0 + 1e-9);
    if !(dc > 2.0 * r) || !dc.is_finite() {
        return None;
    }
    let sin = r / dc;
    Some((to_c / dc, (1.0 - sin * sin).sqrt() - 1e-9))
}

/// The density, in solid angle, of the directions into the cone sphere `s` subtends from
/// `p` outside it, as the emitter densities compute it (from `r²/d²`, so its last bits
/// may differ from [`SphereCone`]'s, which the sampling reports).
#[inline]
pub fn cone_pdf(s: &Sphere, p: Vec3) -> f64 {
    let sin2 = s.radius * s.radius / (p - s.center).length_squared();
    uniform_cone_pdf((1.0 - sin2).max(0.0).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{Ray, Transform};
    use crate::scene::Scene;

    /// [`sphere_cull`] never rules out a direction that reaches the sphere, from the point
    /// or from a ray spawned off it; and it does rule out directions a little outside the
    /// sphere's cone. Spheres of radius 10⁻³ to 10, points 2.01 to 10⁵ radii away, and
    /// directions at the cone's edge to within 10⁻¹² of its angle, from origins pushed off
    /// the point by the spawn offset in random directions.
    #[test]
    fn sphere_cull_rules_out_only_misses() {
        let mut rng = ocv_estimators::testbed::Rng::new(3, 0);
        let (mut ruled_out, mut reached, mut tight) = (0, 0, 0);
        for i in 0..20_000u32 {
            let mut u = || rng.uniform();
            let radius = 10f64.powf(4.0 * u() - 3.0);
            let s = Sphere {
                center: Vec3::new(u() - 0.5, u() - 0.5, u() - 0.5) * 20.0,
                radius,
                flip: i % 2 == 0,
                orientation: Transform::IDENTITY,
            };
            let away = Frame::from_normal(Vec3::new(u() - 0.5, u() - 0.5, u() - 0.5).normalize());
            let ratio = 2.01 * 10f64.powf(4.7 * u());
            let p = s.center - away.n * (ratio * radius);
            let offset = Scene::spawn_offset(p);
            let Some((w, cos)) = sphere_cull(&s, p, offset) else {
                panic!("p at {ratio} radii: no cull");
            };
            let theta_max = (radius / (s.center - p).length()).asin();
            for (k, rel) in [0.0, 1e-12, -1e-12, 1e-9, -1e-9, 1e-6, -1e-6, 1e-3, 0.2, 0.5]
                .into_iter()
                .enumerate()
            {
                let theta = theta_max * (1.0 + rel);
                let phi = std::f64::consts::TAU * u();
                let d = Frame::from_normal(w).to_world(Vec3::new(
                    theta.sin() * phi.cos(),
                    theta.sin() * phi.sin(),
                    theta.cos(),
                ));
                let ng = Vec3::new(u() - 0.5, u() - 0.5, u() - 0.5).normalize();
                let o = p + ng * (offset * if k % 2 == 0 { 1.0 } else { -1.0 });
                let hits = s.intersect(&Ray::new(o, d), 0.0).is_some() || s.hit_from_outside(p, d);
                let out = d.dot(w) < cos;
                assert!(
                    !(out && hits),
                    "ruled out a direction that hits: sphere {s:?}, p {p:?}, o {o:?}, d {d:?}"
                );
                ruled_out += usize::from(out);
                reached += usize::from(hits);
                // Directions 20% outside the cone are ruled out up to 10⁴ radii away.
                if rel == 0.2 && ratio < 1e4 {
                    assert!(out, "{ratio} radii away: 1.2 θ_max not ruled out");
                    tight += 1;
                }
            }
        }
        assert!(
            ruled_out > 40_000 && reached > 40_000 && tight > 5_000,
            "{ruled_out} ruled out, {reached} reached, {tight}"
        );
        // Within twice the radius (plus the offset) there is no cull.
        let s = Sphere {
            center: Vec3::ZERO,
            radius: 1.0,
            flip: false,
            orientation: Transform::IDENTITY,
        };
        assert!(sphere_cull(&s, Vec3::new(0.0, 1.99, 0.0), 0.0).is_none());
        assert!(sphere_cull(&s, Vec3::new(0.0, 0.5, 0.0), 0.0).is_none());
        assert!(sphere_cull(&s, Vec3::new(0.0, 2.01, 0.0), 0.0).is_some());
    }
}
