//! `blendbsdf`: `(1 − w) · bsdf₀ + w · bsdf₁` with a blend `weight` (float or texture,
//! required).
//!
//! Sampling picks `bsdf₁` with probability `w`, then reports the mixture's total value and
//! density for the drawn direction (Dirac lobes keep their component's weight).
//!
//! ```xml
//! <bsdf type="blendbsdf"><float name="weight" value="0.3"/>
//!     <bsdf type="diffuse"/><bsdf type="roughconductor"/></bsdf>
//! ```

use super::{Bsdf, BsdfSample};
use crate::math::{Color, Vec3};
use crate::texture::Texture;

/// Blend of two BSDFs.
#[derive(Debug, Clone, PartialEq)]
pub struct Blend {
    /// Weight of `b1` in [0, 1] (read as a scalar, see [`Texture::eval_scalar`]).
    pub weight: Texture,
    /// First BSDF.
    pub b0: Box<Bsdf>,
    /// Second BSDF.
    pub b1: Box<Bsdf>,
}

impl Blend {
    /// The blend weight at `uv`.
    pub fn weight_at(&self, uv: [f64; 2]) -> f64 {
        self.w(uv)
    }

    fn w(&self, uv: [f64; 2]) -> f64 {
        self.weight.eval_scalar(uv).clamp(0.0, 1.0)
    }

    pub(crate) fn eval(&self, uv: [f64; 2], wo: Vec3, wi: Vec3) -> Color {
        let w = self.w(uv);
        self.b0.eval(uv, wo, wi) * (1.0 - w) + self.b1.eval(uv, wo, wi) * w
    }

    pub(crate) fn pdf(&self, uv: [f64; 2], wo: Vec3, wi: Vec3) -> f64 {
        let w = self.w(uv);
        self.b0.pdf(uv, wo, wi) * (1.0 - w) + self.b1.pdf(uv, wo, wi) * w
    }

    pub(crate) fn sample(
        &self,
        uv: [f64; 2],
        wo: Vec3,
        u1: f64,
        u2: [f64; 2],
    ) -> Option<BsdfSample> {
        let w = self.w(uv);
        let (first, u1) = if u1 < w {
            (false, u1 / w)
        } else {
            (true, (u1 - w) / (1.0 - w))
        };
        let (chosen, p_choice) = if first {
            (&self.b0, 1.0 - w)
        } else {
            (&self.b1, w)
        };
        let s = chosen.sample(uv, wo, u1.min(1.0 - f64::EPSILON), u2)?;
        if s.delta {
            return Some(BsdfSample {
                weight: s.weight,
                pdf: s.pdf * p_choice,
                ..s
            });
        }
        super::smooth_sample(s.wi, self.pdf(uv, wo, s.wi), self.eval(uv, wo, s.wi))
    }
}
