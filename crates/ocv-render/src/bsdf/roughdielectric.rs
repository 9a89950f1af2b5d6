//! `roughdielectric`: a rough interface between two dielectrics (Mitsuba 3's
//! `roughdielectric`; Walter et al. 2007): frosted glass, rough water.
//!
//! | parameter | type | default |
//! |---|---|---|
//! | `distribution` | `beckmann` / `ggx` | `beckmann` |
//! | `alpha`, or `alpha_u` and `alpha_v` | float: roughness | 0.1 |
//! | `sample_visible` | boolean: sample visible normals | true |
//! | `int_ior`, `ext_ior` | float or name (`"bk7"`, `"water"`, ...) | `bk7`, `air` |
//! | `specular_reflectance`, `specular_transmittance` | rgb, float or texture | 1 |
//!
//! Values follow Mitsuba 3 in radiance mode. With `wo` towards the viewer, `wi` the other
//! direction, `η` = `int_ior / ext_ior` seen from `wo`'s side (inverted inside), the
//! generalised half vector `m = ±normalise(wo + wi · (1 or η))` (1 for reflection),
//! Fresnel `F` at `wo·m`, `D` and Smith `G` of the distribution:
//! reflection `F D G / (4 |cos θ_o|)`, refraction
//! `|(1 − F) D G (wo·m)(wi·m) / (cos θ_o (wo·m + η wi·m)²)|` (Mitsuba's `η² / η²`
//! radiance scale cancels), each times its tint; back-facing microfacets give 0.
//! Sampling draws a normal from the visible distribution seen from `wo` (flipped to the
//! upper side), reflects with probability `F` and refracts otherwise; the density is
//! that of the normal times the half-vector Jacobian and the lobe's probability. (Mitsuba
//! widens α by `1.2 − 0.2 √|cos θ|` when `sample_visible` is false; here visible normals
//! are always drawn, an equally unbiased choice with its own noise.)
//!
//! ```xml
//! <bsdf type="roughdielectric"><string name="distribution" value="ggx"/><float name="alpha" value="0.2"/></bsdf>
//! ```

use super::microfacet::{AlphaTextures, Microfacet};
use super::{fresnel, BsdfPlugin, BsdfSample, ShadingPoint};
use crate::math::{Color, Vec3};
use crate::scene::load::Loader;
use crate::scene::props::Props;
use crate::scene::SceneResult;
use crate::texture::Texture;

/// Rough dielectric interface.
#[derive(Debug, Clone, PartialEq)]
pub struct RoughDielectric {
    /// Microfacet distribution (its normals are always sampled visible).
    pub distribution: Microfacet,
    /// Texture-valued roughness, when given (then it replaces the distribution's alphas).
    pub alpha_textures: Option<Box<AlphaTextures>>,
    /// Relative index of refraction `int_ior / ext_ior`.
    pub eta: f64,
    /// Tint of the reflected light.
    pub specular_reflectance: Texture,
    /// Tint of the refracted light.
    pub specular_transmittance: Texture,
}

/// What `eval` and `pdf` share: the half vector and the index ratio seen from `wo`.
struct Half {
    m: Vec3,
    reflect: bool,
    eta: f64,
}

impl RoughDielectric {
    fn half(&self, wo: Vec3, wi: Vec3) -> Option<Half> {
        let (ci, co) = (wo.z, wi.z);
        if ci == 0.0 || co == 0.0 {
            return None;
        }
        let reflect = ci * co > 0.0;
        let eta = if ci > 0.0 { self.eta } else { 1.0 / self.eta };
        let m = (wo + wi * if reflect { 1.0 } else { eta }).normalize();
        if !m.is_finite() || m.length_squared() == 0.0 {
            return None;
        }
        let m = if m.z < 0.0 { -m } else { m };
        // No back-facing microfacets from either side.
        if wo.dot(m) * ci <= 0.0 || wi.dot(m) * co <= 0.0 {
            return None;
        }
        Some(Half { m, reflect, eta })
    }
}

impl RoughDielectric {
    /// The distribution at `at` (textured roughness read there).
    #[inline]
    fn dist(&self, at: &ShadingPoint) -> Microfacet {
        self.distribution.at(self.alpha_textures.as_deref(), at.uv)
    }

    /// `(eval, pdf)`, each only when asked for (see [`super::fused_eval_methods`]).
    #[inline(always)]
    fn evaluate<const EVAL: bool, const PDF: bool>(
        &self,
        at: &ShadingPoint,
        wo: Vec3,
        wi: Vec3,
    ) -> (Color, f64) {
        let Some(Half { m, reflect, eta }) = self.half(wo, wi) else {
            return (Color::ZERO, 0.0);
        };
        let dist = self.dist(at);
        let d = dist.d(m);
        let (om, im) = (wo.dot(m), wi.dot(m));
        let f = fresnel::dielectric(om, self.eta);
        let value = if EVAL && d != 0.0 {
            let g = dist.g(wo, wi, m);
            if reflect {
                self.specular_reflectance.eval(at.uv) * (f * d * g / (4.0 * wo.z.abs()))
            } else {
                let denom = om + eta * im;
                let v = ((1.0 - f) * d * g * om * im / (wo.z * denom * denom)).abs();
                if v.is_finite() {
                    self.specular_transmittance.eval(at.uv) * v
                } else {
                    Color::ZERO
                }
            }
        } else {
            Color::ZERO
        };
        let pdf = if PDF {
            let jacobian = if reflect {
                1.0 / (4.0 * im)
            } else {
                let denom = om + eta * im;
                eta * eta * im / (denom * denom)
            };
            let up = if wo.z < 0.0 { -wo } else { wo };
            let lobe = if reflect { f } else { 1.0 - f };
            let p = (dist.normal_pdf_given_d(up, m, d) * lobe * jacobian).abs();
            super::finite_or_zero(p)
        } else {
            0.0
        };
        (value, pdf)
    }
}

impl BsdfPlugin for RoughDielectric {
    const NAME: &'static str = "roughdielectric";

    fn from_props<'a>(l: &mut Loader<'a>, p: &mut Props<'a>) -> SceneResult<Self> {
        let (mut distribution, alpha_textures) = Microfacet::from_props_textured(l, p, true)?;
        distribution.sample_visible = true;
        let eta = fresnel::relative_ior(p)?;
        let (specular_reflectance, specular_transmittance) = fresnel::specular_tints(l, p)?;
        Ok(Self {
            distribution,
            alpha_textures,
            eta,
            specular_reflectance,
            specular_transmittance,
        })
    }

    super::fused_eval_methods!();

    fn sample(&self, at: &ShadingPoint, wo: Vec3, u1: f64, u2: [f64; 2]) -> Option<BsdfSample> {
        if wo.z == 0.0 {
            return None;
        }
        let up = if wo.z < 0.0 { -wo } else { wo };
        let m = self.dist(at).sample_normal(up, u2);
        let cos = wo.dot(m);
        let f = fresnel::dielectric(cos, self.eta);
        let reflect = u1 < f;
        let wi = if reflect {
            m * (2.0 * cos) - wo
        } else {
            // Refraction about m (the facet normal on wo's side is n).
            let eta_t = if cos > 0.0 { self.eta } else { 1.0 / self.eta };
            let n = if cos > 0.0 { m } else { -m };
            let c = cos.abs();
            let sin2_t = (1.0 - c * c) / (eta_t * eta_t);
            if sin2_t >= 1.0 {
                return None;
            }
            -wo / eta_t + n * (c / eta_t - (1.0 - sin2_t).sqrt())
        };
        // A reflection that leaves through the surface, or a refraction that stays on
        // wo's side, is a failed draw (as in Mitsuba): the density of each side is then
        // the one lobe's, which is what `pdf` reports.
        if (wi.z * wo.z > 0.0) != reflect {
            return None;
        }
        let (value, pdf) = self.evaluate::<true, true>(at, wo, wi);
        super::smooth_sample(wi, pdf, value)
    }
}
