//! `twosided`: makes a one-sided BSDF two-sided.
//!
//! For a back-face hit (`wo.z < 0`) both directions are mirrored to the front and the back
//! BSDF (the second child, or the first if only one is given) is used.
//!
//! ```xml
//! <bsdf type="twosided"><bsdf type="diffuse"/></bsdf>
//! ```

use super::{Bsdf, BsdfSample};
use crate::math::{Color, Vec3};

/// Two-sided adapter.
#[derive(Debug, Clone, PartialEq)]
pub struct TwoSided {
    /// BSDF of the front side.
    pub front: Box<Bsdf>,
    /// BSDF of the back side.
    pub back: Box<Bsdf>,
}

fn flip(v: Vec3) -> Vec3 {
    Vec3::new(v.x, v.y, -v.z)
}

impl TwoSided {
    pub(crate) fn eval(&self, uv: [f64; 2], wo: Vec3, wi: Vec3) -> Color {
        if wo.z >= 0.0 {
            self.front.eval(uv, wo, wi)
        } else {
            self.back.eval(uv, flip(wo), flip(wi))
        }
    }

    pub(crate) fn pdf(&self, uv: [f64; 2], wo: Vec3, wi: Vec3) -> f64 {
        if wo.z >= 0.0 {
            self.front.pdf(uv, wo, wi)
        } else {
            self.back.pdf(uv, flip(wo), flip(wi))
        }
    }

    pub(crate) fn sample(
        &self,
        uv: [f64; 2],
        wo: Vec3,
        u1: f64,
        u2: [f64; 2],
    ) -> Option<BsdfSample> {
        if wo.z >= 0.0 {
            self.front.sample(uv, wo, u1, u2)
        } else {
            self.back.sample(uv, flip(wo), u1, u2).map(|s| BsdfSample {
                wi: flip(s.wi),
                ..s
            })
        }
    }
}
