//! `conductor`: a perfectly smooth metal (Dirac reflection).
//!
//! | parameter | type | default |
//! |---|---|---|
//! | `eta`, `k` | rgb or float | — (with `material` "none": reflectance 1) |
//! | `material` | string | `none` |
//! | `specular_reflectance` | rgb, float or texture | 1 |
//!
//! ```xml
//! <bsdf type="conductor"><rgb name="eta" value="0.2, 0.9, 1.1"/><rgb name="k" value="3.9, 2.4, 2.2"/></bsdf>
//! ```

use super::fresnel;
use super::BsdfSample;
use crate::math::{Color, Vec3};
use crate::texture::Texture;

/// Complex index of refraction, or none (Fresnel factor 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Ior {
    /// `F = 1`.
    None,
    /// `eta + i k`.
    Complex {
        /// Real part.
        eta: Color,
        /// Imaginary part.
        k: Color,
    },
}

impl Ior {
    /// Fresnel reflectance at incidence cosine `cos_i`.
    pub fn fresnel(&self, cos_i: f64) -> Color {
        match self {
            Self::None => Color::ONE,
            Self::Complex { eta, k } => fresnel::conductor(cos_i, *eta, *k),
        }
    }
}

/// Smooth conductor.
#[derive(Debug, Clone, PartialEq)]
pub struct Conductor {
    /// Index of refraction.
    pub ior: Ior,
    /// Multiplier.
    pub specular_reflectance: Texture,
}

impl Conductor {
    pub(crate) fn sample(&self, uv: [f64; 2], wo: Vec3) -> Option<BsdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        Some(BsdfSample {
            wi: Vec3::new(-wo.x, -wo.y, wo.z),
            weight: self.ior.fresnel(wo.z) * self.specular_reflectance.eval(uv),
            pdf: 1.0,
            delta: true,
        })
    }
}
