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

use std::sync::Arc;

use super::{Bsdf, BsdfSample};
use crate::math::{Color, Vec3};
use crate::texture::Texture;
use super::{BsdfPlugin, ShadingPoint};
use crate::scene::load::Loader;
use crate::scene::props::Props;
use crate::scene::{SceneError, SceneResult};

/// Blend of two BSDFs.
#[derive(Debug, Clone, PartialEq)]
pub struct Blend {
    /// Weight of `b1` in [0, 1] (read as a scalar, see [`Texture::eval_scalar`]).
    pub weight: Texture,
    /// First BSDF.
    pub b0: Arc<Bsdf>,
    /// Second BSDF.
    pub b1: Arc<Bsdf>,
}

impl Blend {
    /// The blend weight at `uv`.
    pub fn weight_at(&self, uv: [f64; 2]) -> f64 {
        self.w(uv)
    }

    fn w(&self, uv: [f64; 2]) -> f64 {
        self.weight.eval_scalar(uv).clamp(0.0, 1.0)
    }
}

/// What a blend weighs: a value, a density or both.
trait Weighed: Copy {
    fn weigh(self, w: f64) -> Self;
    fn plus(self, o: Self) -> Self;
}

impl Weighed for f64 {
    fn weigh(self, w: f64) -> Self {
        self * w
    }
    fn plus(self, o: Self) -> Self {
        self + o
    }
}

impl Weighed for Color {
    fn weigh(self, w: f64) -> Self {
        self * w
    }
    fn plus(self, o: Self) -> Self {
        self + o
    }
}

impl Weighed for (Color, f64) {
    fn weigh(self, w: f64) -> Self {
        (self.0 * w, self.1 * w)
    }
    fn plus(self, o: Self) -> Self {
        (self.0 + o.0, self.1 + o.1)
    }
}

/// `a · (1 − w) + b · w`, evaluating only the BSDF of nonzero weight where the other's is
/// zero: a checkerboard of two materials (the paper's scene) evaluates one per point, not
/// both. The same numbers: with `b`'s weight 0 the sum is `a · 1 + (+0)` (`zero`, what
/// `b · 0` is for a finite value ≥ 0), and with `a`'s, `(+0) + b · 1`; only a NaN or
/// infinite value of the BSDF skipped, which made the sum NaN, is no longer read.
#[inline]
fn mix<T: Weighed>(w: f64, zero: T, a: impl FnOnce() -> T, b: impl FnOnce() -> T) -> T {
    match alone(w) {
        Some(false) => a().weigh(1.0).plus(zero),
        Some(true) => zero.plus(b().weigh(1.0)),
        None => a().weigh(1.0 - w).plus(b().weigh(w)),
    }
}

/// Which nested BSDF alone makes up a blend of weight `w`: `Some(false)` for the first
/// (`w` 0), `Some(true)` for the second (`w` 1), `None` for a weight between (both).
#[inline]
fn alone(w: f64) -> Option<bool> {
    if w == 0.0 {
        Some(false)
    } else if w == 1.0 {
        Some(true)
    } else {
        None
    }
}

impl Blend {
    /// The nested BSDF that alone makes up the blend where its weight is `w` (0: the
    /// first, 1: the second); `None` for a weight between.
    #[inline]
    pub fn alone(&self, w: f64) -> Option<&Bsdf> {
        alone(w).map(|second| if second { &*self.b1 } else { &*self.b0 })
    }

    /// [`BsdfPlugin::eval_pdf`] given the weight `w` at `at` (a sample has read it).
    #[inline]
    fn eval_pdf_weighed(&self, w: f64, at: &ShadingPoint, wo: Vec3, wi: Vec3) -> (Color, f64) {
        mix(
            w,
            (Color::ZERO, 0.0),
            || self.b0.eval_pdf(at, wo, wi),
            || self.b1.eval_pdf(at, wo, wi),
        )
    }
}

impl BsdfPlugin for Blend {
    const NAME: &'static str = "blendbsdf";

    fn sample_is_eval_pdf(&self) -> bool {
        // (Its sample is `smooth_sample` of its `eval_pdf`, or a nested sample that is.)
        true
    }

    fn from_props<'a>(l: &mut Loader<'a>, p: &mut Props<'a>) -> SceneResult<Self> {
        let n = p.node();
        if !p.has("weight") {
            return Err(SceneError::at(
                &n.loc,
                "blendbsdf needs a \"weight\" (float or texture)",
            ));
        }
        let weight = l.texture(p, "weight", Color::ZERO)?;
        let children = p.objects(&["bsdf"]);
        if children.len() != 2 {
            return Err(SceneError::at(
                &n.loc,
                format!(
                    "blendbsdf needs exactly 2 nested BSDFs, got {}",
                    children.len()
                ),
            ));
        }
        let b0 = l.nested_bsdf(children[0])?;
        let b1 = l.nested_bsdf(children[1])?;
        Ok(Self {
            weight,
            b0,
            b1,
        })
    }

    fn eval(&self, at: &ShadingPoint, wo: Vec3, wi: Vec3) -> Color {
        let w = self.w(at.uv);
        mix(
            w,
            Color::ZERO,
            || self.b0.eval(at, wo, wi),
            || self.b1.eval(at, wo, wi),
        )
    }

    fn pdf(&self, at: &ShadingPoint, wo: Vec3, wi: Vec3) -> f64 {
        let w = self.w(at.uv);
        mix(
            w,
            0.0,
            || self.b0.pdf(at, wo, wi),
            || self.b1.pdf(at, wo, wi),
        )
    }

    fn eval_pdf(&self, at: &ShadingPoint, wo: Vec3, wi: Vec3) -> (Color, f64) {
        self.eval_pdf_weighed(self.w(at.uv), at, wo, wi)
    }

    fn sample(&self, at: &ShadingPoint,
        wo: Vec3,
        u1: f64,
        u2: [f64; 2],
    ) -> Option<BsdfSample> {
        let w = self.w(at.uv);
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
        let s = chosen.sample(at, wo, u1.min(1.0 - f64::EPSILON), u2)?;
        if s.delta {
            return Some(BsdfSample {
                weight: s.weight,
                pdf: s.pdf * p_choice,
                ..s
            });
        }
        if alone(w).is_some() && chosen.sample_is_eval_pdf() {
            // The blend's value and density there are the chosen BSDF's (`+ 0`), from
            // which its sample already is: not evaluated again.
            return Some(s);
        }
        let (value, pdf) = self.eval_pdf_weighed(w, at, wo, s.wi);
        super::smooth_sample(s.wi, pdf, value)
    }

    fn delta_lobes(&self, at: &ShadingPoint, wo: Vec3, f: &mut dyn FnMut(Vec3, Color)) {
        let w = self.weight_at(at.uv);
        self.b0.delta_lobes(at, wo, &mut |wi, c| f(wi, c * (1.0 - w)));
        self.b1.delta_lobes(at, wo, &mut |wi, c| f(wi, c * w));
    }

    fn is_delta(&self) -> bool {
        self.b0.is_delta() && self.b1.is_delta()
    }

    fn has_null_lobe(&self) -> bool {
        self.b0.has_null_lobe() || self.b1.has_null_lobe()
    }

    fn null_transmission(&self, at: &ShadingPoint, wo: Vec3) -> Color {
        let w = self.weight_at(at.uv);
        self.b0.null_transmission(at, wo) * (1.0 - w) + self.b1.null_transmission(at, wo) * w
    }

    fn diffuse_reflectance(&self, at: &ShadingPoint, wo: Vec3) -> Color {
        let w = self.weight_at(at.uv);
        self.b0.diffuse_reflectance(at, wo) * (1.0 - w) + self.b1.diffuse_reflectance(at, wo) * w
    }
}
