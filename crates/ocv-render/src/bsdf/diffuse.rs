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

/// Lambertian BSDF.
#[derive(Debug, Clone, PartialEq)]
pub struct Diffuse {
    /// Albedo.
    pub reflectance: Texture,
}

impl Diffuse {
    pub(crate) fn eval(&self, uv: [f64; 2], wo: Vec3, wi: Vec3) -> Color {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return Color::ZERO;
        }
        self.reflectance.eval(uv) * (FRAC_1_PI * wi.z)
    }

    pub(crate) fn pdf(&self, wo: Vec3, wi: Vec3) -> f64 {
        if wo.z <= 0.0 {
            return 0.0;
        }
        cosine_hemisphere_pdf(wi)
    }

    pub(crate) fn sample(&self, uv: [f64; 2], wo: Vec3, u: [f64; 2]) -> Option<BsdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        let wi = square_to_cosine_hemisphere(u);
        let pdf = cosine_hemisphere_pdf(wi);
        (pdf > 0.0).then(|| BsdfSample {
            wi,
            weight: self.reflectance.eval(uv),
            pdf,
            delta: false,
        })
    }
}
