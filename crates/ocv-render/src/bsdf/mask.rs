//! `mask`: an opacity mask over a nested BSDF (Mitsuba 3's `mask`), for leaves, fences and
//! cut-outs.
//!
//! | parameter | type | default |
//! |---|---|---|
//! | `opacity` | float or texture (read as a scalar, clipped to [0, 1]) | 0.5 |
//! | (nested) | one BSDF | required |
//!
//! With opacity `a` at the hit, the surface is the nested BSDF scaled by `a` plus a Dirac
//! "null" lobe of weight `1 − a` that lets the ray through unchanged (`wi = −wo`). Sampling
//! picks the nested BSDF with probability `a` (its weight unchanged, its density times `a`),
//! else the null lobe (weight 1). As in Mitsuba 3's `direct` and `path`, a shadow ray is
//! blocked by a masked surface whatever its opacity: light reaches a point through the
//! holes of a mask only along sampled paths that pass through it (the null lobe), so
//! `direct` (one bounce) sees masks as opaque to the lights behind them, and `path` is
//! unbiased but sees through them only by BSDF sampling. `volpath` instead attenuates
//! shadow rays by `1 − a·(1 − the nested BSDF's null transmission)`, as Mitsuba's
//! `volpath` (`eval_null_transmission`), and does not count a crossing as a bounce.
//!
//! ```xml
//! <bsdf type="mask">
//!     <texture name="opacity" type="bitmap"><string name="filename" value="leaf.png"/>
//!         <boolean name="raw" value="true"/></texture>
//!     <bsdf type="diffuse"/>
//! </bsdf>
//! ```

use std::sync::Arc;

use super::normalmap::single_nested;
use super::{Bsdf, BsdfPlugin, BsdfSample, ShadingPoint};
use crate::math::{Color, Vec3};
use crate::scene::load::Loader;
use crate::scene::props::Props;
use crate::scene::SceneResult;
use crate::texture::Texture;

/// Opacity mask.
#[derive(Debug, Clone, PartialEq)]
pub struct Mask {
    /// Opacity in [0, 1].
    pub opacity: Texture,
    /// The BSDF where the surface is opaque.
    pub nested: Arc<Bsdf>,
}

impl Mask {
    /// The opacity at `at`.
    #[inline]
    pub fn opacity_at(&self, at: &ShadingPoint) -> f64 {
        let a = self.opacity.eval_scalar(at.uv);
        if a.is_nan() {
            0.0
        } else {
            a.clamp(0.0, 1.0)
        }
    }
}

impl BsdfPlugin for Mask {
    const NAME: &'static str = "mask";

    fn from_props<'a>(l: &mut Loader<'a>, p: &mut Props<'a>) -> SceneResult<Self> {
        Ok(Self {
            opacity: l.texture(p, "opacity", Color::splat(0.5))?,
            nested: single_nested(l, p, Self::NAME)?,
        })
    }

    fn eval(&self, at: &ShadingPoint, wo: Vec3, wi: Vec3) -> Color {
        self.nested.eval(at, wo, wi) * self.opacity_at(at)
    }

    fn pdf(&self, at: &ShadingPoint, wo: Vec3, wi: Vec3) -> f64 {
        self.nested.pdf(at, wo, wi) * self.opacity_at(at)
    }

    fn eval_pdf(&self, at: &ShadingPoint, wo: Vec3, wi: Vec3) -> (Color, f64) {
        let a = self.opacity_at(at);
        let (f, p) = self.nested.eval_pdf(at, wo, wi);
        (f * a, p * a)
    }

    fn sample(&self, at: &ShadingPoint, wo: Vec3, u1: f64, u2: [f64; 2]) -> Option<BsdfSample> {
        let a = self.opacity_at(at);
        if u1 < a {
            let s = self
                .nested
                .sample(at, wo, (u1 / a).min(1.0 - f64::EPSILON), u2)?;
            return Some(BsdfSample {
                pdf: s.pdf * a,
                ..s
            });
        }
        Some(BsdfSample {
            wi: -wo,
            weight: Color::ONE,
            pdf: 1.0 - a,
            delta: true,
            null: true,
        })
    }

    fn delta_lobes(&self, at: &ShadingPoint, wo: Vec3, f: &mut dyn FnMut(Vec3, Color)) {
        let a = self.opacity_at(at);
        if a < 1.0 {
            f(-wo, Color::splat(1.0 - a));
        }
        if a > 0.0 {
            self.nested.delta_lobes(at, wo, &mut |wi, w| f(wi, w * a));
        }
    }

    fn is_delta(&self) -> bool {
        self.nested.is_delta()
    }

    fn has_null_lobe(&self) -> bool {
        true
    }

    fn null_transmission(&self, at: &ShadingPoint, wo: Vec3) -> Color {
        let a = self.opacity_at(at);
        Color::ONE - (Color::ONE - self.nested.null_transmission(at, wo)) * a
    }

    fn diffuse_reflectance(&self, at: &ShadingPoint, wo: Vec3) -> Color {
        self.nested.diffuse_reflectance(at, wo) * self.opacity_at(at)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bsdf::Diffuse;

    #[test]
    fn the_null_lobe_carries_the_transparency() {
        let m = Mask {
            opacity: Texture::Constant(Color::splat(0.3)),
            nested: Arc::new(Bsdf::Diffuse(Diffuse {
                reflectance: Texture::Constant(Color::ONE),
            })),
        };
        let at = ShadingPoint::flat([0.0; 2]);
        let wo = Vec3::new(0.2, 0.1, 0.9).normalize();
        let mut lobes = Vec::new();
        m.delta_lobes(&at, wo, &mut |wi, w| lobes.push((wi, w)));
        assert_eq!(lobes, vec![(-wo, Color::splat(0.7))]);
        // Draws above the opacity pass through with weight 1; below it, the diffuse lobe.
        let s = m.sample(&at, wo, 0.5, [0.3, 0.3]).unwrap();
        assert!(s.delta && s.null && s.wi == -wo && s.weight == Color::ONE);
        let s = m.sample(&at, wo, 0.1, [0.3, 0.3]).unwrap();
        assert!(!s.delta && !s.null && (s.pdf - m.pdf(&at, wo, s.wi)).abs() < 1e-12);
        // A shadow ray (volpath) passes with the null lobe's weight.
        assert!(m.has_null_lobe());
        assert_eq!(m.null_transmission(&at, wo), Color::splat(0.7));
        // Over a nested null surface (a mask in a mask), the holes compound.
        let outer = Mask {
            opacity: Texture::Constant(Color::splat(0.5)),
            nested: Arc::new(Bsdf::Mask(m.clone())),
        };
        let want = 1.0 - 0.5 * (1.0 - 0.7);
        let got = outer.null_transmission(&at, wo);
        assert!((got - Color::splat(want)).to_array().iter().all(|d| d.abs() < 1e-12));
        let want = m.eval(&at, wo, s.wi) / s.pdf;
        assert!((s.weight - want).to_array().iter().all(|d| d.abs() < 1e-12));
    }
}
