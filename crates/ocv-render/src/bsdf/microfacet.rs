//! Microfacet distributions (Beckmann and GGX, anisotropic), as Mitsuba 3 defines them:
//! `alpha` is used as given, Smith shadowing is separable `G = G1(wo) G1(wi)`, and Beckmann's
//! G1 uses the rational approximation of Walter et al. 2007.
//!
//! Sampling: GGX draws visible normals (Heitz 2018) when `sample_visible`; Beckmann always
//! draws normals from `D(m) cos θ_m` (its visible-normal sampler is not implemented), which
//! changes the noise but not the converged image.

use std::f64::consts::PI;

use crate::math::Vec3;

/// Distribution family.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Beckmann.
    Beckmann,
    /// GGX / Trowbridge–Reitz.
    Ggx,
}

/// An anisotropic microfacet distribution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Microfacet {
    /// Family.
    pub kind: Kind,
    /// Roughness along the tangent.
    pub alpha_u: f64,
    /// Roughness along the bitangent.
    pub alpha_v: f64,
    /// Sample visible normals (GGX).
    pub sample_visible: bool,
}

impl Microfacet {
    /// Normal distribution `D(m)`.
    pub fn d(&self, m: Vec3) -> f64 {
        if m.z <= 0.0 {
            return 0.0;
        }
        let (au, av) = (self.alpha_u, self.alpha_v);
        let cos2 = m.z * m.z;
        let r = match self.kind {
            Kind::Beckmann => {
                let e = ((m.x / au).powi(2) + (m.y / av).powi(2)) / cos2;
                (-e).exp() / (PI * au * av * cos2 * cos2)
            }
            Kind::Ggx => {
                let e = (m.x / au).powi(2) + (m.y / av).powi(2) + cos2;
                1.0 / (PI * au * av * e * e)
            }
        };
        if r.is_finite() && r > 1e-20 {
            r
        } else {
            0.0
        }
    }

    /// Smith's masking `G1(v, m)`.
    pub fn g1(&self, v: Vec3, m: Vec3) -> f64 {
        if v.dot(m) * v.z <= 0.0 {
            return 0.0;
        }
        let xy2 = v.x * v.x + v.y * v.y;
        if xy2 == 0.0 {
            return 1.0;
        }
        // alpha² along v's azimuth times tan²θ.
        let a2tan2 = ((v.x * self.alpha_u).powi(2) + (v.y * self.alpha_v).powi(2)) / (v.z * v.z);
        match self.kind {
            Kind::Beckmann => {
                let a = 1.0 / a2tan2.sqrt();
                if a >= 1.6 {
                    1.0
                } else {
                    let a2 = a * a;
                    (3.535 * a + 2.181 * a2) / (1.0 + 2.276 * a + 2.577 * a2)
                }
            }
            Kind::Ggx => 2.0 / (1.0 + (1.0 + a2tan2).sqrt()),
        }
    }

    /// `G(wo, wi, m) = G1(wo) G1(wi)`.
    pub fn g(&self, wo: Vec3, wi: Vec3, m: Vec3) -> f64 {
        self.g1(wo, m) * self.g1(wi, m)
    }

    /// Density of `sample_normal` producing `m` (solid angle of normals).
    pub fn normal_pdf(&self, wo: Vec3, m: Vec3) -> f64 {
        if self.visible() {
            if wo.z <= 0.0 {
                return 0.0;
            }
            self.g1(wo, m) * wo.dot(m).abs() * self.d(m) / wo.z
        } else {
            self.d(m) * m.z
        }
    }

    fn visible(&self) -> bool {
        self.sample_visible && self.kind == Kind::Ggx
    }

    /// Draws a microfacet normal.
    pub fn sample_normal(&self, wo: Vec3, u: [f64; 2]) -> Vec3 {
        let (au, av) = (self.alpha_u, self.alpha_v);
        if self.visible() {
            // Heitz 2018: stretch, sample the projected hemisphere, unstretch.
            let vh = Vec3::new(au * wo.x, av * wo.y, wo.z).normalize();
            let len2 = vh.x * vh.x + vh.y * vh.y;
            let t1 = if len2 > 0.0 {
                Vec3::new(-vh.y, vh.x, 0.0) / len2.sqrt()
            } else {
                Vec3::new(1.0, 0.0, 0.0)
            };
            let t2 = vh.cross(t1);
            let r = u[0].sqrt();
            let phi = 2.0 * PI * u[1];
            let p1 = r * phi.cos();
            let s = 0.5 * (1.0 + vh.z);
            let p2 = (1.0 - s) * (1.0 - p1 * p1).max(0.0).sqrt() + s * r * phi.sin();
            let nh = t1 * p1 + t2 * p2 + vh * (1.0 - p1 * p1 - p2 * p2).max(0.0).sqrt();
            return Vec3::new(au * nh.x, av * nh.y, nh.z.max(1e-9)).normalize();
        }
        // Full distribution D(m) cos θ_m.
        let phi = if au == av {
            2.0 * PI * u[1]
        } else {
            let p = (av / au * (2.0 * PI * u[1] + 0.5 * PI).tan()).atan();
            if u[1] > 0.5 {
                p + PI
            } else {
                p
            }
        };
        let (sp, cp) = phi.sin_cos();
        let alpha2 = 1.0 / ((cp / au).powi(2) + (sp / av).powi(2));
        let tan2 = match self.kind {
            Kind::Beckmann => -alpha2 * (1.0 - u[0]).ln(),
            Kind::Ggx => alpha2 * u[0] / (1.0 - u[0]).max(1e-300),
        };
        let cos = 1.0 / (1.0 + tan2).sqrt();
        let sin = (1.0 - cos * cos).max(0.0).sqrt();
        Vec3::new(sin * cp, sin * sp, cos)
    }
}
