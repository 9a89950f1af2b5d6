//! `dielectric`: a smooth interface between two dielectrics (Mitsuba 3's `dielectric`):
//! glass, water, a diamond — Dirac reflection and Dirac refraction by Snell's law.
//!
//! | parameter | type | default |
//! |---|---|---|
//! | `int_ior` | float or name (`"bk7"`, `"acrylic glass"`, `"water"`, ...) | `bk7` (1.5046) |
//! | `ext_ior` | float or name | `air` (1.000277) |
//! | `specular_reflectance` | rgb, float or texture | 1 |
//! | `specular_transmittance` | rgb, float or texture | 1 |
//!
//! The interior is the side the shading normal points away from (`wo.z < 0` is inside).
//! With `R` the unpolarised Fresnel reflectance at the incidence cosine, reflection has
//! weight `R · specular_reflectance` and refraction `(1 − R) · specular_transmittance /
//! η_t²`, with `η_t` the index of the far side over that of `wo`'s side: radiance carried
//! along a camera path into the denser medium is divided by `η²` (`η = int_ior /
//! ext_ior`) and multiplied by `η²` on the way out, as Mitsuba 3 does in radiance mode
//! (the solid-angle compression at the interface). Past the critical angle all light is
//! reflected. Sampling picks reflection with probability `R`, as Mitsuba does, so the
//! sampled weights are the tint (and the tint over `η_t²`). Shadow rays are blocked by the interface, as in Mitsuba's
//! `direct` and `path` (caustics through glass come only from BSDF-sampled paths).
//!
//! ```xml
//! <bsdf type="dielectric"><string name="int_ior" value="water"/></bsdf>
//! ```

use super::fresnel::{self, mirror};
use super::{BsdfPlugin, BsdfSample, ShadingPoint};
use crate::math::{Color, Vec3};
use crate::scene::load::Loader;
use crate::scene::props::Props;
use crate::scene::SceneResult;
use crate::texture::Texture;

/// Smooth dielectric interface.
#[derive(Debug, Clone, PartialEq)]
pub struct Dielectric {
    /// Relative index of refraction `int_ior / ext_ior`.
    pub eta: f64,
    /// Tint of the reflected light.
    pub specular_reflectance: Texture,
    /// Tint of the refracted light.
    pub specular_transmittance: Texture,
}

/// The refracted direction of `wo` and the radiance scale `1 / η_t²` it carries, with
/// `η_t` the index ratio (far side / near side); `None` past the critical angle.
pub fn refract(wo: Vec3, eta: f64) -> Option<(Vec3, f64)> {
    // Ratio of the index on the far side to the one on wo's side.
    let eta_t = if wo.z >= 0.0 { eta } else { 1.0 / eta };
    let sin2_t = (1.0 - wo.z * wo.z).max(0.0) / (eta_t * eta_t);
    if sin2_t >= 1.0 {
        return None;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    let inv = 1.0 / eta_t;
    let wi = Vec3::new(
        -wo.x * inv,
        -wo.y * inv,
        if wo.z >= 0.0 { -cos_t } else { cos_t },
    );
    Some((wi, inv * inv))
}

impl BsdfPlugin for Dielectric {
    const NAME: &'static str = "dielectric";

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
        let r = fresnel::dielectric(wo.z, self.eta);
        match refract(wo, self.eta) {
            Some((wi, scale)) if u1 >= r => Some(BsdfSample {
                wi,
                weight: self.specular_transmittance.eval(at.uv) * scale,
                pdf: 1.0 - r,
                delta: true,
                null: false,
            }),
            _ => Some(BsdfSample {
                wi: mirror(wo),
                weight: self.specular_reflectance.eval(at.uv),
                pdf: r,
                delta: true,
                null: false,
            }),
        }
    }

    fn delta_lobes(&self, at: &ShadingPoint, wo: Vec3, f: &mut dyn FnMut(Vec3, Color)) {
        if wo.z == 0.0 {
            return;
        }
        let r = fresnel::dielectric(wo.z, self.eta);
        if r > 0.0 {
            f(mirror(wo), self.specular_reflectance.eval(at.uv) * r);
        }
        if let Some((wi, scale)) = refract(wo, self.eta) {
            if r < 1.0 {
                f(wi, self.specular_transmittance.eval(at.uv) * ((1.0 - r) * scale));
            }
        }
    }

    fn is_delta(&self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "test code")]

    use super::*;
    use crate::bsdf::Bsdf;

    fn glass(eta: f64) -> Bsdf {
        Bsdf::Dielectric(Dielectric {
            eta,
            specular_reflectance: Texture::Constant(Color::ONE),
            specular_transmittance: Texture::Constant(Color::ONE),
        })
    }

    fn lobes(b: &Bsdf, wo: Vec3) -> Vec<(Vec3, f64)> {
        let mut out = Vec::new();
        b.delta_lobes(&ShadingPoint::flat([0.5; 2]), wo, &mut |wi, w| out.push((wi, w.to_array()[0])));
        out
    }

    #[test]
    fn snell_fresnel_and_the_radiance_scale() {
        let eta: f64 = 1.5;
        // Normal incidence from outside: R = ((η−1)/(η+1))², T = 1 − R, scaled by 1/η².
        let r0 = ((eta - 1.0) / (eta + 1.0)).powi(2);
        let l = lobes(&glass(eta), Vec3::new(0.0, 0.0, 1.0));
        assert_eq!(l.len(), 2);
        assert!((l[0].1 - r0).abs() < 1e-12);
        assert_eq!(l[1].0, Vec3::new(0.0, 0.0, -1.0));
        assert!((l[1].1 - (1.0 - r0) / (eta * eta)).abs() < 1e-12);
        // Oblique, from outside and from inside: sin θ_i · n_i = sin θ_t · n_t, the
        // refracted ray on the far side, unit length, in the plane of incidence.
        for (z, n_i, n_t) in [(0.6, 1.0, eta), (-0.95, eta, 1.0)] {
            let wo = Vec3::new((1.0f64 - z * z).sqrt(), 0.0, z);
            let (wi, scale) = refract(wo, eta).unwrap();
            let sin_i = (1.0 - wo.z * wo.z).sqrt();
            let sin_t = (1.0 - wi.z * wi.z).sqrt();
            assert!((sin_i * n_i - sin_t * n_t).abs() < 1e-12);
            assert!(wi.z * wo.z < 0.0 && wi.x * wo.x < 0.0 && wi.y == 0.0);
            assert!((wi.length() - 1.0).abs() < 1e-12);
            assert!((scale - (n_i / n_t).powi(2)).abs() < 1e-12);
            // Refraction is reversible: wi refracts back into wo.
            let (back, back_scale) = refract(wi, eta).unwrap();
            assert!((back - wo).length() < 1e-12);
            assert!((scale * back_scale - 1.0).abs() < 1e-12);
            // Energy: R + T = 1 (before the radiance scale).
            let l = lobes(&glass(eta), wo);
            assert!((l[0].1 + l[1].1 / scale - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn total_internal_reflection_past_the_critical_angle() {
        let eta: f64 = 1.5;
        let crit = (1.0 / eta).asin();
        let theta = crit + 0.05;
        let wo = Vec3::new(theta.sin(), 0.0, -theta.cos());
        assert!(refract(wo, eta).is_none());
        let l = lobes(&glass(eta), wo);
        assert_eq!(l.len(), 1);
        assert!((l[0].1 - 1.0).abs() < 1e-12);
        let s = glass(eta).sample(&ShadingPoint::flat([0.5; 2]), wo, 0.99, [0.5; 2]).unwrap();
        assert_eq!(s.wi, Vec3::new(-wo.x, -wo.y, wo.z));
        assert!(s.delta);
    }

    #[test]
    fn sampling_picks_each_lobe_with_its_weight() {
        let b = glass(1.33);
        for z in [0.9, 0.2, -0.3, -0.9] {
            let wo = Vec3::new((1.0f64 - z * z).sqrt(), 0.0, z);
            let l = lobes(&b, wo);
            let n = 100_000;
            let mut sum = vec![0.0; l.len()];
            for i in 0..n {
                let u1 = (i as f64 + 0.5) / n as f64;
                let s = b.sample(&ShadingPoint::flat([0.5; 2]), wo, u1, [0.5; 2]).unwrap();
                assert!(s.delta && s.pdf > 0.0);
                let k = l.iter().position(|(wi, _)| *wi == s.wi).unwrap();
                sum[k] += s.weight.to_array()[0] / n as f64;
            }
            for (k, (_, want)) in l.iter().enumerate() {
                assert!((sum[k] - want).abs() < 1e-4, "z {z} lobe {k}: {} vs {want}", sum[k]);
            }
        }
    }
}
