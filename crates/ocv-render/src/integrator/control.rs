//! The correlated function of Szécsi, Sbert and Szirmay-Kalos (2004) for direct lighting:
//! the unoccluded lights seen through the diffuse part of the BSDF,
//! `g(ω) = ρ_d/π · cos θ · Σ_l L_l · [ω reaches the front of light l]`,
//! with its integral in closed form: `G = ρ_d/π · Σ_l L_l · ∫ cos θ dω` over each light's
//! front-facing, above-horizon solid angle — Lambert's polygon formula after clipping the
//! polygon against the tangent plane. Triangles (meshes, rectangles, cubes) are exact;
//! disks and spheres seen from outside (their silhouette circle) are 1024-gons, an error of
//! about 6·10⁻⁶ relative in `G`. A constant environment contributes `π L` over the
//! hemisphere; an `envmap` contributes as a constant environment of its mean radiance
//! (`g` need not equal the integrand, only have the integral it is given, so the control
//! stays exact and the estimate unbiased; it only correlates less); spheres seen from
//! inside and Dirac lights contribute nothing.

use std::f64::consts::PI;

use crate::emitter::Emitter;
use crate::math::{Color, Ray, Vec3};
use crate::scene::Scene;
use crate::shape::Geometry;

/// Segments of the polygons standing in for circles.
const CIRCLE: usize = 1024;

/// `∫ max(0, n·ω) dω` over the solid angle of the polygon `verts` (world space) seen from
/// `p`, the part below the tangent plane clipped away.
fn polygon_cos_integral(p: Vec3, n: Vec3, verts: &[Vec3]) -> f64 {
    // Sutherland–Hodgman against n·(x − p) ≥ 0.
    let mut clipped: Vec<Vec3> = Vec::with_capacity(verts.len() + 2);
    for i in 0..verts.len() {
        let (a, b) = (verts[i] - p, verts[(i + 1) % verts.len()] - p);
        let (da, db) = (n.dot(a), n.dot(b));
        if da >= 0.0 {
            clipped.push(a);
        }
        if (da >= 0.0) != (db >= 0.0) {
            let t = da / (da - db);
            clipped.push(a + (b - a) * t);
        }
    }
    if clipped.len() < 3 {
        return 0.0;
    }
    let mut sum = 0.0;
    for i in 0..clipped.len() {
        let (a, b) = (
            clipped[i].normalize(),
            clipped[(i + 1) % clipped.len()].normalize(),
        );
        let c = a.cross(b);
        let len = c.length();
        if len > 0.0 {
            let theta = a.dot(b).clamp(-1.0, 1.0).acos();
            sum += theta * n.dot(c / len);
        }
    }
    0.5 * sum.abs()
}

fn circle(center: Vec3, axis: Vec3, radius: f64) -> Vec<Vec3> {
    let f = crate::math::Frame::from_normal(axis.normalize());
    (0..CIRCLE)
        .map(|k| {
            let phi = 2.0 * PI * k as f64 / CIRCLE as f64;
            center + (f.s * phi.cos() + f.t * phi.sin()) * radius
        })
        .collect()
}

/// `G / (ρ_d/π)`: the lights' radiance integrated against `cos θ` over their front-facing,
/// above-horizon solid angles, seen from `p` with normal `n`.
pub fn light_integral(scene: &Scene, p: Vec3, n: Vec3) -> Color {
    let mut total = Color::ZERO;
    for e in &scene.emitters {
        match e {
            Emitter::Constant(c) => total += c.radiance * PI,
            Emitter::Envmap(m) => total += m.mean * PI,
            Emitter::Point(_) | Emitter::Spot(_) | Emitter::Directional(_) => {}
            Emitter::Area(a) => {
                let omega = match &scene.geometry[a.shape] {
                    Geometry::Mesh(m) => {
                        let mut s = 0.0;
                        for t in &m.indices {
                            let v = t.map(|i| m.positions[i as usize]);
                            let mut ng = (v[1] - v[0]).cross(v[2] - v[0]);
                            if m.flip {
                                ng = -ng;
                            }
                            // One-sided: only faces whose front looks at p.
                            if ng.dot(p - v[0]) > 0.0 {
                                s += polygon_cos_integral(p, n, &v);
                            }
                        }
                        s
                    }
                    Geometry::Disk(d) => {
                        let c = d.to_world.point(Vec3::ZERO);
                        let nd = d.surface(c).ng;
                        if nd.dot(p - c) <= 0.0 {
                            0.0
                        } else {
                            let ex = d.to_world.vector(Vec3::new(1.0, 0.0, 0.0));
                            let ey = d.to_world.vector(Vec3::new(0.0, 1.0, 0.0));
                            let verts: Vec<Vec3> = (0..CIRCLE)
                                .map(|k| {
                                    let phi = 2.0 * PI * k as f64 / CIRCLE as f64;
                                    c + ex * phi.cos() + ey * phi.sin()
                                })
                                .collect();
                            polygon_cos_integral(p, n, &verts)
                        }
                    }
                    Geometry::Sphere(s) if s.is_outside(p) && !s.flip => {
                        let to = s.center - p;
                        let d2 = to.length_squared();
                        let k = s.radius * s.radius / d2;
                        let center = p + to * (1.0 - k);
                        polygon_cos_integral(p, n, &circle(center, to, s.radius * (1.0 - k).sqrt()))
                    }
                    Geometry::Sphere(_) => 0.0,
                };
                total += a.radiance * omega;
            }
        }
    }
    total
}

/// `g(ω) / (ρ_d/π)`: the unoccluded front-facing light radiance along `d` times `n·d`.
pub fn light_value(scene: &Scene, p: Vec3, n: Vec3, d: Vec3) -> Color {
    let cos = n.dot(d);
    if cos <= 0.0 {
        return Color::ZERO;
    }
    let ray = Ray::new(p, d);
    let t_min = 1e-7 * (1.0 + p.x.abs().max(p.y.abs()).max(p.z.abs()));
    let mut total = Color::ZERO;
    for e in &scene.emitters {
        match e {
            Emitter::Constant(c) => total += c.radiance,
            Emitter::Envmap(m) => total += m.mean,
            Emitter::Point(_) | Emitter::Spot(_) | Emitter::Directional(_) => {}
            Emitter::Area(a) => {
                let g = &scene.geometry[a.shape];
                if let Geometry::Sphere(s) = g {
                    if !s.is_outside(p) || s.flip {
                        continue;
                    }
                }
                let mut count = 0.0;
                let mut visit = |prim: usize, t: f64| {
                    if t > t_min {
                        let sp = g.surface(prim, &ray, t);
                        if sp.ng.dot(-d) > 0.0 {
                            count += 1.0;
                        }
                    }
                };
                if g.primitive_count() <= 32 {
                    for prim in 0..g.primitive_count() {
                        if let Some(t) = g.intersect(prim, &ray, t_min) {
                            visit(prim, t);
                        }
                    }
                } else {
                    scene
                        .accel
                        .for_each_hit(&scene.geometry, &ray, a.shape as u32, &mut |h| {
                            visit(h.prim as usize, h.t)
                        });
                }
                total += a.radiance * count;
            }
        }
    }
    total * cos
}
