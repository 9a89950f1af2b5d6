//! `twosided`: makes a one-sided BSDF two-sided.
//!
//! For a back-face hit (`wo.z < 0`) both directions are mirrored to the front and the back
//! BSDF (the second child, or the first if only one is given) is used.
//!
//! ```xml
//! <bsdf type="twosided"><bsdf type="diffuse"/></bsdf>
//! ```

use std::sync::Arc;

use super::{Bsdf, BsdfSample};
use crate::math::{Color, Vec3};
use super::{BsdfPlugin, ShadingPoint};
use crate::scene::load::Loader;
use crate::scene::props::Props;
use crate::scene::{SceneError, SceneResult};

/// Two-sided adapter.
#[derive(Debug, Clone, PartialEq)]
pub struct TwoSided {
    /// BSDF of the front side.
    pub front: Arc<Bsdf>,
    /// BSDF of the back side.
    pub back: Arc<Bsdf>,
}

fn flip(v: Vec3) -> Vec3 {
    Vec3::new(v.x, v.y, -v.z)
}

impl BsdfPlugin for TwoSided {
    const NAME: &'static str = "twosided";

    fn from_props<'a>(l: &mut Loader<'a>, p: &mut Props<'a>) -> SceneResult<Self> {
        let children = p.objects(&["bsdf"]);
        let inner: Vec<Arc<Bsdf>> = children
            .iter()
            .map(|c| l.nested_bsdf(c))
            .collect::<SceneResult<_>>()?;
        match inner.len() {
            1 => Ok(Self {
                front: inner[0].clone(),
                back: inner[0].clone(),
            }),
            2 => Ok(Self {
                front: inner[0].clone(),
                back: inner[1].clone(),
            }),
            k => Err(SceneError::at(
                &p.node().loc,
                format!("twosided needs 1 or 2 nested BSDFs, got {k}"),
            )),
        }
    }

    fn eval(&self, at: &ShadingPoint, wo: Vec3, wi: Vec3) -> Color {
        if wo.z >= 0.0 {
            self.front.eval(at, wo, wi)
        } else {
            self.back.eval(at, flip(wo), flip(wi))
        }
    }

    fn pdf(&self, at: &ShadingPoint, wo: Vec3, wi: Vec3) -> f64 {
        if wo.z >= 0.0 {
            self.front.pdf(at, wo, wi)
        } else {
            self.back.pdf(at, flip(wo), flip(wi))
        }
    }

    fn eval_pdf(&self, at: &ShadingPoint, wo: Vec3, wi: Vec3) -> (Color, f64) {
        if wo.z >= 0.0 {
            self.front.eval_pdf(at, wo, wi)
        } else {
            self.back.eval_pdf(at, flip(wo), flip(wi))
        }
    }

    fn sample(&self, at: &ShadingPoint,
        wo: Vec3,
        u1: f64,
        u2: [f64; 2],
    ) -> Option<BsdfSample> {
        if wo.z >= 0.0 {
            self.front.sample(at, wo, u1, u2)
        } else {
            self.back.sample(at, flip(wo), u1, u2).map(|s| BsdfSample {
                wi: flip(s.wi),
                ..s
            })
        }
    }

    fn delta_lobes(&self, at: &ShadingPoint, wo: Vec3, f: &mut dyn FnMut(Vec3, Color)) {
        if wo.z >= 0.0 {
            self.front.delta_lobes(at, wo, f)
        } else {
            self.back
                .delta_lobes(at, flip(wo), &mut |wi, w| f(flip(wi), w))
        }
    }

    fn is_delta(&self) -> bool {
        self.front.is_delta() && self.back.is_delta()
    }

    fn sample_is_eval_pdf(&self) -> bool {
        // Either side's sample is its nested BSDF's (mirrored below), as its `eval_pdf`.
        self.front.sample_is_eval_pdf() && self.back.sample_is_eval_pdf()
    }

    fn has_null_lobe(&self) -> bool {
        self.front.has_null_lobe() || self.back.has_null_lobe()
    }

    fn null_transmission(&self, at: &ShadingPoint, wo: Vec3) -> Color {
        if wo.z >= 0.0 {
            self.front.null_transmission(at, wo)
        } else {
            self.back.null_transmission(at, flip(wo))
        }
    }

    fn diffuse_reflectance(&self, at: &ShadingPoint, wo: Vec3) -> Color {
        if wo.z >= 0.0 {
            self.front.diffuse_reflectance(at, wo)
        } else {
            self.back.diffuse_reflectance(at, flip(wo))
        }
    }
}
