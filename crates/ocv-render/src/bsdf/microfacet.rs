//! Microfacet distributions (Beckmann and GGX, anisotropic), as Mitsuba 3 defines them:
//! `alpha` is used as given, Smith shadowing is separable `G = G1(wo) G1(wi)`, and Beckmann's
//! G1 uses the rational approximation of Walter et al. 2007.
//!
//! Sampling with `sample_visible`: GGX draws visible normals by Heitz's (2018) projected-
//! hemisphere method; Beckmann by the slope-space method of Heitz & d'Eon (2014): stretch,
//! draw the visible slope's x by Newton–bisection on its CDF in the erf domain and y from
//! its normal marginal, rotate, unstretch. Without it, normals come from `D(m) cos θ_m`.

use crate::scene::props::Props;
use crate::scene::{SceneError, SceneResult};
use std::f64::consts::PI;

use crate::math::{erf, Color, Vec3};
use crate::scene::load::Loader;
use crate::texture::Texture;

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
        self.g1_along(v)
    }

    /// [`g1`](Self::g1) for a normal `m` that `v` sees (`(v·m) v.z > 0`): a function of
    /// `v` alone, which a quadrature over many normals computes once.
    #[inline]
    pub fn g1_along(&self, v: Vec3) -> f64 {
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

    /// Beckmann's exact Smith masking `2 / (1 + erf(a) + e^(−a²) / (a √π))`,
    /// `a = 1 / (α tan θ)`.
    fn g1_beckmann_exact(&self, v: Vec3, m: Vec3) -> f64 {
        if v.dot(m) * v.z <= 0.0 {
            return 0.0;
        }
        let a2tan2 = ((v.x * self.alpha_u).powi(2) + (v.y * self.alpha_v).powi(2)) / (v.z * v.z);
        if a2tan2 == 0.0 {
            return 1.0;
        }
        let a = 1.0 / a2tan2.sqrt();
        2.0 / (1.0 + erf(a) + (-a * a).exp() / (a * std::f64::consts::PI.sqrt()))
    }

    /// `G(wo, wi, m) = G1(wo) G1(wi)`.
    pub fn g(&self, wo: Vec3, wi: Vec3, m: Vec3) -> f64 {
        self.g1(wo, m) * self.g1(wi, m)
    }

    /// Density of `sample_normal` producing `m` (solid angle of normals).
    pub fn normal_pdf(&self, wo: Vec3, m: Vec3) -> f64 {
        self.normal_pdf_given_d(wo, m, self.d(m))
    }

    /// [`normal_pdf`](Self::normal_pdf) given `d = self.d(m)`, for a caller that has it.
    #[inline]
    pub fn normal_pdf_given_d(&self, wo: Vec3, m: Vec3, d: f64) -> f64 {
        if self.visible() {
            if wo.z <= 0.0 {
                return 0.0;
            }
            // The sampler draws the exact visible distribution, so its density needs the
            // exact Smith G1 (Beckmann's rational G1 of `g1` is the BSDF's, as in Mitsuba).
            let g1 = match self.kind {
                Kind::Beckmann => self.g1_beckmann_exact(wo, m),
                Kind::Ggx => self.g1(wo, m),
            };
            g1 * wo.dot(m).abs() * d / wo.z
        } else {
            d * m.z
        }
    }

    fn visible(&self) -> bool {
        self.sample_visible
    }

    /// Draws a microfacet normal.
    pub fn sample_normal(&self, wo: Vec3, u: [f64; 2]) -> Vec3 {
        let (au, av) = (self.alpha_u, self.alpha_v);
        if self.visible() && self.kind == Kind::Beckmann {
            // Stretch to the unit-roughness configuration.
            let w = Vec3::new(au * wo.x, av * wo.y, wo.z).normalize();
            let cos_t = w.z.clamp(-1.0, 1.0);
            let xy = (w.x * w.x + w.y * w.y).sqrt();
            let (cos_p, sin_p) = if xy > 0.0 {
                (w.x / xy, w.y / xy)
            } else {
                (1.0, 0.0)
            };
            let (sx, sy) = beckmann_visible_slopes(cos_t, u);
            // Rotate and unstretch.
            let (rx, ry) = (cos_p * sx - sin_p * sy, sin_p * sx + cos_p * sy);
            return Vec3::new(-rx * au, -ry * av, 1.0).normalize();
        }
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

/// Inverse error function (Giles 2010, single-precision-grade rational approximations,
/// refined by two Newton steps to double precision).
fn erfinv(x: f64) -> f64 {
    let x = x.clamp(-1.0 + 1e-15, 1.0 - 1e-15);
    let w = -((1.0 - x) * (1.0 + x)).ln();
    let mut p;
    if w < 5.0 {
        let w = w - 2.5;
        p = 2.810_226_36e-08;
        p = 3.432_739_39e-07 + p * w;
        p = -3.523_387_7e-06 + p * w;
        p = -4.391_506_54e-06 + p * w;
        p = 0.000_218_580_87 + p * w;
        p = -0.001_253_725_03 + p * w;
        p = -0.004_177_681_64 + p * w;
        p = 0.246_640_727 + p * w;
        p = 1.501_409_41 + p * w;
    } else {
        let w = w.sqrt() - 3.0;
        p = -0.000_200_214_257;
        p = 0.000_100_950_558 + p * w;
        p = 0.001_349_343_22 + p * w;
        p = -0.003_673_428_44 + p * w;
        p = 0.005_739_507_73 + p * w;
        p = -0.007_622_461_3 + p * w;
        p = 0.009_438_870_47 + p * w;
        p = 1.001_674_06 + p * w;
        p = 2.832_976_82 + p * w;
    }
    let mut y = p * x;
    for _ in 0..2 {
        let err = erf(y) - x;
        y -= err / (2.0 / std::f64::consts::PI.sqrt() * (-y * y).exp());
    }
    y
}

/// Slopes of a visible normal of the unit-roughness Beckmann distribution for an incident
/// direction with cosine `cos_t` (Heitz & d'Eon 2014): x by inverting its CDF
/// `C(x) ∝ 1 + erf(x) + tan θ / √π · e^(−x²)` (x ≤ cot θ), y from its normal marginal.
fn beckmann_visible_slopes(cos_t: f64, u: [f64; 2]) -> (f64, f64) {
    let u1 = u[0].clamp(1e-9, 1.0 - 1e-9);
    let sy = erfinv(2.0 * u[1].clamp(1e-9, 1.0 - 1e-9) - 1.0);
    if cos_t > 0.999_999 {
        // Normal incidence: the slope density itself.
        let r = (-(1.0 - u1).ln()).sqrt();
        let phi = 2.0 * std::f64::consts::PI * u[1];
        return (r * phi.cos(), r * phi.sin());
    }
    let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
    let tan_t = sin_t / cos_t;
    let cot_t = cos_t / sin_t;
    let inv_sqrt_pi = 1.0 / std::f64::consts::PI.sqrt();
    let cdf = |b: f64| 1.0 + b + inv_sqrt_pi * tan_t * (-erfinv(b).powi(2)).exp();
    let (mut lo, mut hi) = (-1.0, erf(cot_t));
    let total = cdf(hi);
    let target = u1 * total;
    let mut b = 0.5 * (lo + hi);
    for _ in 0..60 {
        let v = cdf(b) - target;
        if v.abs() < 1e-12 * total {
            break;
        }
        if v > 0.0 {
            hi = b;
        } else {
            lo = b;
        }
        let deriv = 1.0 - erfinv(b) * tan_t;
        let next = b - v / deriv;
        b = if next > lo && next < hi && deriv > 0.0 {
            next
        } else {
            0.5 * (lo + hi)
        };
    }
    (erfinv(b), sy)
}

/// Roughness given by textures (Mitsuba's `alpha`, `alpha_u`, `alpha_v` may be textures),
/// read as scalars at each hit.
#[derive(Debug, Clone, PartialEq)]
pub struct AlphaTextures {
    /// Roughness along the tangent.
    pub alpha_u: Texture,
    /// Roughness along the bitangent.
    pub alpha_v: Texture,
}

impl Microfacet {
    /// This distribution at `uv`: its own alphas, or the textures' there (clamped to ≥ 1e-4
    /// as in Mitsuba).
    #[inline]
    pub fn at(&self, textures: Option<&AlphaTextures>, uv: [f64; 2]) -> Self {
        match textures {
            None => *self,
            Some(t) => Self {
                alpha_u: t.alpha_u.eval_scalar(uv).max(1e-4),
                alpha_v: t.alpha_v.eval_scalar(uv).max(1e-4),
                ..*self
            },
        }
    }

    /// [`from_props`](Self::from_props) that also accepts textures for the alphas (then
    /// returned, the distribution's own alphas being their means).
    pub fn from_props_textured<'a>(
        l: &mut Loader<'a>,
        p: &mut Props<'a>,
        anisotropic: bool,
    ) -> SceneResult<(Self, Option<Box<AlphaTextures>>)> {
        let names: &[&str] = if anisotropic && (p.has("alpha_u") || p.has("alpha_v")) {
            &["alpha_u", "alpha_v"]
        } else {
            &["alpha"]
        };
        if !names.iter().any(|n| p.is_object(n)) {
            return Ok((Self::from_props(p, anisotropic)?, None));
        }
        let dist = p.choice("distribution", "beckmann", &["beckmann", "ggx"])?;
        let alpha_u = l.texture(p, names[0], Color::splat(0.1))?;
        let alpha_v = match names.get(1) {
            Some(n) => l.texture(p, n, Color::splat(0.1))?,
            None => alpha_u.clone(),
        };
        let base = Self {
            kind: if dist == "ggx" {
                Kind::Ggx
            } else {
                Kind::Beckmann
            },
            alpha_u: alpha_u.mean_value().luminance().max(1e-4),
            alpha_v: alpha_v.mean_value().luminance().max(1e-4),
            sample_visible: p.bool("sample_visible", true)?,
        };
        Ok((base, Some(Box::new(AlphaTextures { alpha_u, alpha_v }))))
    }

    /// A microfacet distribution: `distribution`, `alpha` (or, when `anisotropic`, `alpha_u`
    /// and `alpha_v`), `sample_visible`; alpha clamped to ≥ 1e-4 as in Mitsuba.
    pub fn from_props(p: &mut Props<'_>, anisotropic: bool) -> SceneResult<Self> {
        let dist = p.choice("distribution", "beckmann", &["beckmann", "ggx"])?;
        let (au, av) = if anisotropic && (p.has("alpha_u") || p.has("alpha_v")) {
            (p.float_required("alpha_u")?, p.float_required("alpha_v")?)
        } else {
            let a = p.float("alpha", 0.1)?;
            (a, a)
        };
        if au < 0.0 || av < 0.0 {
            return Err(SceneError::at(
                &p.node().loc,
                "roughness alpha must be >= 0",
            ));
        }
        Ok(Self {
            kind: if dist == "ggx" {
                Kind::Ggx
            } else {
                Kind::Beckmann
            },
            alpha_u: au.max(1e-4),
            alpha_v: av.max(1e-4),
            sample_visible: p.bool("sample_visible", true)?,
        })
    }
}
