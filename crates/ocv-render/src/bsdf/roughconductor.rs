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
use super::microfacet::Microfacet;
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
    /// Index of refraction.
    pub ior: Ior,
    /// Multiplier.
    pub specular_reflectance: Texture,
}

impl BsdfPlugin for RoughConductor {
    const NAME: &'static str = "roughconductor";

    fn from_props<'a>(l: &mut Loader<'a>, p: &mut Props<'a>) -> SceneResult<Self> {
        let distribution = Microfacet::from_props(p, true)?;
        Ok(Self {
            distribution,
            ior: Ior::from_props(p)?,
            specular_reflectance: l.texture(p, "specular_reflectance", Color::ONE)?,
        })
    }

    fn eval(&self, at: &ShadingPoint, wo: Vec3, wi: Vec3) -> Color {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return Color::ZERO;
        }
        let m = (wo + wi).normalize();
        let d = self.distribution.d(m);
        if d == 0.0 {
            return Color::ZERO;
        }
        let g = self.distribution.g(wo, wi, m);
        let f = self.ior.fresnel(wo.dot(m)) * self.specular_reflectance.eval(at.uv);
        f * (d * g / (4.0 * wo.z))
    }

    fn pdf(&self, _at: &ShadingPoint, wo: Vec3, wi: Vec3) -> f64 {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return 0.0;
        }
        let m = (wo + wi).normalize();
        let p = self.distribution.normal_pdf(wo, m) / (4.0 * wo.dot(m).abs());
        if p.is_finite() {
            p
        } else {
            0.0
        }
    }

    fn sample(&self, at: &ShadingPoint, wo: Vec3, _u1: f64, u: [f64; 2]) -> Option<BsdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        let m = self.distribution.sample_normal(wo, u);
        let wi = m * (2.0 * wo.dot(m)) - wo;
        if wi.z <= 0.0 || wo.dot(m) <= 0.0 {
            return None;
        }
        super::smooth_sample(wi, self.pdf(at, wo, wi), self.eval(at, wo, wi))
    }
}
