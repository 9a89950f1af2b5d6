//! `diffuse`: Lambertian reflection, front side only.
//!
//! | parameter | type | default |
//! |---|---|---|
//! | `reflectance` | rgb, float, spectrum or texture | 0.5 |
//!
//! ```xml
//! <bsdf type="diffuse"><rgb name="reflectance" value="0.8, 0.2, 0.1"/></bsdf>
//! ```

use std::f64::consts::FRAC_1_PI;

use super::BsdfSample;
use crate::math::{Color, Vec3};
use crate::sampling::{cosine_hemisphere_pdf, square_to_cosine_hemisphere};
use crate::texture::Texture;
use super::{BsdfPlugin, ShadingPoint};
use crate::scene::load::Loader;
use crate::scene::props::Props;
use crate::scene::SceneResult;

/// Lambertian BSDF.
#[derive(Debug, Clone, PartialEq)]
pub struct Diffuse {
    /// Albedo.
    pub reflectance: Texture,
}

impl BsdfPlugin for Diffuse {
    const NAME: &'static str = "diffuse";

    fn from_props<'a>(l: &mut Loader<'a>, p: &mut Props<'a>) -> SceneResult<Self> {
        Ok(Self {
            reflectance: l.texture(p, "reflectance", Color::splat(0.5))?,
        })
    }

    fn eval(&self, at: &ShadingPoint, wo: Vec3, wi: Vec3) -> Color {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return Color::ZERO;
        }
        self.reflectance.eval(at.uv) * (FRAC_1_PI * wi.z)
    }

    fn pdf(&self, _at: &ShadingPoint, wo: Vec3, wi: Vec3) -> f64 {
        if wo.z <= 0.0 {
            return 0.0;
        }
        cosine_hemisphere_pdf(wi)
    }

    fn sample(&self, at: &ShadingPoint, wo: Vec3, _u1: f64, u: [f64; 2]) -> Option<BsdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        let wi = square_to_cosine_hemisphere(u);
        let pdf = cosine_hemisphere_pdf(wi);
        (pdf > 0.0).then(|| BsdfSample {
            wi,
            weight: self.reflectance.eval(at.uv),
            pdf,
            delta: false,
            null: false,
        })
    }

    fn diffuse_reflectance(&self, at: &ShadingPoint, _wo: Vec3) -> Color {
        self.reflectance.eval(at.uv)
    }
}
