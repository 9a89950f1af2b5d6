//! `thindielectric`: a thin sheet of glass (Mitsuba 3's `thindielectric`) — a window pane
//! of two parallel smooth interfaces that reflects and transmits without refracting.
//!
//! | parameter | type | default |
//! |---|---|---|
//! | `int_ior` | float or name (`"bk7"`, `"acrylic glass"`, ...) | `bk7` (1.5046) |
//! | `ext_ior` | float or name | `air` (1.000277) |
//! | `specular_reflectance` | rgb, float or texture | 1 |
//! | `specular_transmittance` | rgb, float or texture | 1 |
//!
//! With `R` the Fresnel reflectance of one interface at `|cos θ|`, the internal
//! reflections sum to `R' = R + T²R / (1 − R²) = 2R / (1 + R)` reflected and `1 − R'`
//! transmitted along `−wo` (no shift, no refraction). Both lobes are Dirac; the sheet is
//! the same from both sides. Sampling picks reflection with probability `R'` (weight: the
//! reflectance tint), else transmission (weight: the transmittance tint), as Mitsuba does.
//! Shadow rays are blocked by the sheet in `direct`, `path` and `dms`, as in Mitsuba's
//! `direct` and `path`; the transmission is a *null* lobe, so `volpath`'s shadow rays
//! cross the sheet weighted by `1 − R'` times the transmittance tint.
//!
//! ```xml
//! <bsdf type="thindielectric"><string name="int_ior" value="bk7"/></bsdf>
//! ```

use super::fresnel::{self, mirror};
use super::{BsdfPlugin, BsdfSample, ShadingPoint};
use crate::math::{Color, Vec3};
use crate::scene::load::Loader;
use crate::scene::props::Props;
use crate::scene::SceneResult;
use crate::texture::Texture;

/// Thin dielectric sheet.
#[derive(Debug, Clone, PartialEq)]
pub struct ThinDielectric {
    /// Relative index of refraction `int_ior / ext_ior`.
    pub eta: f64,
    /// Tint of the reflected light.
    pub specular_reflectance: Texture,
    /// Tint of the transmitted light.
    pub specular_transmittance: Texture,
}

impl ThinDielectric {
    /// `R'`, the sheet's total reflectance at incidence cosine `cos` (either side).
    pub fn reflectance(&self, cos: f64) -> f64 {
        let r = fresnel::dielectric(cos.abs(), self.eta);
        if r < 1.0 {
            2.0 * r / (1.0 + r)
        } else {
            1.0
        }
    }
}

impl BsdfPlugin for ThinDielectric {
    const NAME: &'static str = "thindielectric";

    fn from_props<'a>(l: &mut Loader<'a>, p: &mut Props<'a>) -> SceneResult<Self> {
        let eta = fresnel::relative_ior(p)?;
        let (specular_reflectance, specular_transmittance) = fresnel::specular_tints(l, p)?;
        Ok(Self {
            eta,
            specular_reflectance,
            specular_transmittance,
        })
    }

    fn eval(&self, _at: &ShadingPoint, _wo: Vec3, _wi: Vec3) -> Color {
        Color::ZERO
    }

    fn pdf(&self, _at: &ShadingPoint, _wo: Vec3, _wi: Vec3) -> f64 {
        0.0
    }

    fn sample(&self, at: &ShadingPoint, wo: Vec3, u1: f64, _u2: [f64; 2]) -> Option<BsdfSample> {
        if wo.z == 0.0 {
            return None;
        }
        let r = self.reflectance(wo.z);
        Some(if u1 < r {
            BsdfSample {
                wi: mirror(wo),
                weight: self.specular_reflectance.eval(at.uv),
                pdf: r,
                delta: true,
                null: false,
            }
        } else {
            BsdfSample {
                wi: -wo,
                weight: self.specular_transmittance.eval(at.uv),
                pdf: 1.0 - r,
                delta: true,
                null: true,
            }
        })
    }

    fn delta_lobes(&self, at: &ShadingPoint, wo: Vec3, f: &mut dyn FnMut(Vec3, Color)) {
        if wo.z == 0.0 {
            return;
        }
        let r = self.reflectance(wo.z);
        if r > 0.0 {
            f(mirror(wo), self.specular_reflectance.eval(at.uv) * r);
        }
        if r < 1.0 {
            f(-wo, self.specular_transmittance.eval(at.uv) * (1.0 - r));
        }
    }

    fn is_delta(&self) -> bool {
        true
    }

    fn has_null_lobe(&self) -> bool {
        true
    }

    fn null_transmission(&self, at: &ShadingPoint, wo: Vec3) -> Color {
        self.specular_transmittance.eval(at.uv) * (1.0 - self.reflectance(wo.z))
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "test code")]

    use super::*;
    use crate::bsdf::Bsdf;

    fn pane(eta: f64) -> Bsdf {
        Bsdf::ThinDielectric(ThinDielectric {
            eta,
            specular_reflectance: Texture::Constant(Color::ONE),
            specular_transmittance: Texture::Constant(Color::splat(0.5)),
        })
    }

    #[test]
    fn normal_incidence_matches_the_closed_form_and_conserves_energy() {
        let eta: f64 = 1.5;
        let r = ((eta - 1.0) / (eta + 1.0)).powi(2);
        let want = 2.0 * r / (1.0 + r);
        let b = pane(eta);
        let mut lobes = Vec::new();
        b.delta_lobes(&ShadingPoint::flat([0.5; 2]), Vec3::new(0.0, 0.0, 1.0), &mut |wi, w| lobes.push((wi, w)));
        assert_eq!(lobes.len(), 2);
        assert!((lobes[0].1.to_array()[0] - want).abs() < 1e-12);
        assert_eq!(lobes[0].0, Vec3::new(0.0, 0.0, 1.0));
        assert_eq!(lobes[1].0, Vec3::new(0.0, 0.0, -1.0));
        // Transmission tinted 0.5: R' + 0.5 (1 − R').
        assert!((lobes[1].1.to_array()[0] - 0.5 * (1.0 - want)).abs() < 1e-12);
        assert!(b.is_delta());
        assert_eq!(b.eval(&ShadingPoint::flat([0.5; 2]), Vec3::new(0.0, 0.0, 1.0), Vec3::new(0.0, 0.0, 1.0)), Color::ZERO);
    }

    #[test]
    fn sampling_picks_each_lobe_with_its_weight_from_both_sides() {
        let b = pane(1.5046);
        for z in [0.9, 0.3, -0.3, -0.9] {
            let wo = Vec3::new((1.0f64 - z * z).sqrt(), 0.0, z);
            let mut lobes = Vec::new();
            b.delta_lobes(&ShadingPoint::flat([0.5; 2]), wo, &mut |wi, w| lobes.push((wi, w)));
            // E[weight] of one sample per lobe direction, over a fine u1 grid, equals
            // the lobe's full weight (sample and delta_lobes describe the same BSDF).
            let n = 100_000;
            let mut sum = [Color::ZERO, Color::ZERO];
            for i in 0..n {
                let u1 = (i as f64 + 0.5) / n as f64;
                let s = b.sample(&ShadingPoint::flat([0.5; 2]), wo, u1, [0.5; 2]).unwrap();
                assert!(s.delta);
                let k = usize::from(s.wi != lobes[0].0);
                // Transmission is the null lobe (volpath does not count it as a bounce).
                assert_eq!(s.null, k == 1);
                assert_eq!(s.wi, lobes[k].0);
                sum[k] += s.weight / n as f64;
            }
            for k in 0..2 {
                let (got, want) = (sum[k].to_array()[0], lobes[k].1.to_array()[0]);
                assert!((got - want).abs() < 1e-4, "z {z} lobe {k}: {got} vs {want}");
            }
            // A shadow ray crossing the sheet carries the transmission lobe's weight.
            assert!(b.has_null_lobe());
            assert_eq!(b.null_transmission(&ShadingPoint::flat([0.5; 2]), wo), lobes[1].1);
        }
        // The sheet is symmetric: the same reflectance from either side.
        let t = ThinDielectric {
            eta: 1.5,
            specular_reflectance: Texture::Constant(Color::ONE),
            specular_transmittance: Texture::Constant(Color::ONE),
        };
        assert_eq!(t.reflectance(0.4), t.reflectance(-0.4));
        assert!(t.reflectance(0.05) > t.reflectance(0.9));
    }
}
