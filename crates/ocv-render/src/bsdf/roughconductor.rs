//! `roughconductor`: a microfacet metal (Mitsuba 3 semantics).
//!
//! | parameter | type | default |
//! |---|---|---|
//! | `distribution` | string `beckmann` / `ggx` | `beckmann` |
//! | `alpha` or `alpha_u` + `alpha_v` | float | 0.1 (clamped to ≥ 1e-4) |
//! | `eta`, `k` | rgb or float | — (with `material` "none": F = 1) |
//! | `material` | string | `none` |
//! | `specular_reflectance` | rgb, float or texture | 1 |
//! | `sample_visible` | boolean | true |
//!
//! Value `D(m) G(wo, wi) F(wo·m) / (4 cos θ_wo)` (the cosine of `wi` included).
//!
//! ```xml
//! <bsdf type="roughconductor"><string name="distribution" value="ggx"/><float name="alpha" value="0.2"/></bsdf>
//! ```

use super::conductor::Ior;
use super::microfacet::{AlphaTextures, Microfacet};
use super::BsdfSample;
use crate::math::{Color, Vec3};
use crate::texture::Texture;
use super::{BsdfPlugin, ShadingPoint};
use crate::scene::load::Loader;
use crate::scene::props::Props;
use crate::scene::SceneResult;

/// Rough conductor.
#[derive(Debug, Clone, PartialEq)]
pub struct RoughConductor {
    /// Microfacet distribution.
    pub distribution: Microfacet,
    /// Texture-valued roughness, when given (then it replaces the distribution's alphas).
    pub alpha_textures: Option<Box<AlphaTextures>>,
    /// Index of refraction.
    pub ior: Ior,
    /// Multiplier.
    pub specular_reflectance: Texture,
}

impl RoughConductor {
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
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return (Color::ZERO, 0.0);
        }
        let m = (wo + wi).normalize();
        let dist = self.dist(at);
        let d = dist.d(m);
        let value = if EVAL && d != 0.0 {
            let g = dist.g(wo, wi, m);
            let f = self.ior.fresnel(wo.dot(m)) * self.specular_reflectance.eval(at.uv);
            f * (d * g / (4.0 * wo.z))
        } else {
            Color::ZERO
        };
        let pdf = if PDF {
            let p = dist.normal_pdf_given_d(wo, m, d) / (4.0 * wo.dot(m).abs());
            super::finite_or_zero(p)
        } else {
            0.0
        };
        (value, pdf)
    }
}

impl BsdfPlugin for RoughConductor {
    const NAME: &'static str = "roughconductor";

    fn sample_is_eval_pdf(&self) -> bool {
        // (Its sample evaluates `evaluate::<true, true>` at the drawn direction.)
        true
    }

    fn from_props<'a>(l: &mut Loader<'a>, p: &mut Props<'a>) -> SceneResult<Self> {
        let (distribution, alpha_textures) = Microfacet::from_props_textured(l, p, true)?;
        Ok(Self {
            distribution,
            alpha_textures,
            ior: Ior::from_props(p)?,
            specular_reflectance: l.texture(p, "specular_reflectance", Color::ONE)?,
        })
    }

    super::fused_eval_methods!();

    fn sample(&self, at: &ShadingPoint, wo: Vec3, _u1: f64, u: [f64; 2]) -> Option<BsdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        let m = self.dist(at).sample_normal(wo, u);
        let wi = m * (2.0 * wo.dot(m)) - wo;
        if wi.z <= 0.0 || wo.dot(m) <= 0.0 {
            return None;
        }
        let (value, pdf) = self.evaluate::<true, true>(at, wo, wi);
        super::smooth_sample(wi, pdf, value)
    }
}
