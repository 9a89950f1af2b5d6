//! `roughplastic`: a diffuse base under a rough dielectric coating (Mitsuba 3 semantics).
//!
//! | parameter | type | default |
//! |---|---|---|
//! | `distribution` | `beckmann` / `ggx` | `beckmann` |
//! | `alpha` | float | 0.1 |
//! | `diffuse_reflectance` | rgb, float or texture | 0.5 |
//! | `specular_reflectance` | rgb, float or texture | 1 |
//! | `int_ior`, `ext_ior` | float or name | 1.49, 1.000277 |
//! | `nonlinear` | boolean | false |
//! | `sample_visible` | boolean | true |
//!
//! Specular lobe: `F(wo·m) D(m) G(wo, wi) / (4 cos θ_o)` with the dielectric Fresnel term.
//! Diffuse lobe: `R / (1 − F_int) · (1/η²) T(cos θ_o) T(cos θ_i) cos θ_i / π`, where `T` is
//! the rough interface's directional transmittance (tabulated at 64 cosines and
//! interpolated linearly, as Mitsuba does) and `F_int` its internal diffuse reflectance.
//! Both integrals are computed here by a 128 × 128 quadrature over microfacet normals.
//! The specular lobe is chosen with probability `(1 − T(cos θ_o)) s` normalised against
//! `T(cos θ_o)(1 − s)`, `s = mean(specular) / (mean(diffuse) + mean(specular))`.
//!
//! ```xml
//! <bsdf type="roughplastic"><string name="distribution" value="ggx"/><float name="alpha" value="0.2"/></bsdf>
//! ```

use std::f64::consts::FRAC_1_PI;

use super::fresnel;
use super::microfacet::Microfacet;
use super::BsdfSample;
use crate::math::{Color, Vec3};
use crate::sampling::{cosine_hemisphere_pdf, square_to_cosine_hemisphere};
use crate::texture::Texture;
use super::plastic::Coating;
use super::{BsdfPlugin, ShadingPoint};
use crate::scene::load::Loader;
use crate::scene::props::Props;
use crate::scene::SceneResult;

/// Resolution of the transmittance table (Mitsuba's `MI_ROUGH_TRANSMITTANCE_RES`).
const TABLE: usize = 64;
/// Quadrature points per dimension over microfacet normals.
const QUAD: usize = 128;

/// Rough plastic.
#[derive(Debug, Clone, PartialEq)]
pub struct RoughPlastic {
    /// Coating microfacet distribution.
    pub distribution: Microfacet,
    /// Base colour.
    pub diffuse_reflectance: Texture,
    /// Coating tint.
    pub specular_reflectance: Texture,
    /// Relative index of refraction.
    pub eta: f64,
    /// Nonlinear colour shift of the base.
    pub nonlinear: bool,
    transmittance: Vec<f64>,
    internal_reflectance: f64,
    specular_weight: f64,
}

/// The quadrature's microfacet normals, drawn from `D(m) cos θ_m` at the midpoints of a
/// `QUAD` × `QUAD` grid, row by row. Drawn from the full distribution they do not depend
/// on the direction they are seen from, so one set serves every cosine of both tables
/// (drawn again for each, they were 55% of loading a rough-plastic scene's instructions).
fn quadrature_normals(d: &Microfacet) -> Vec<Vec3> {
    let full = Microfacet {
        sample_visible: false,
        ..*d
    };
    let mut normals = Vec::with_capacity(QUAD * QUAD);
    for a in 0..QUAD {
        for b in 0..QUAD {
            let u = [
                (a as f64 + 0.5) / QUAD as f64,
                (b as f64 + 0.5) / QUAD as f64,
            ];
            // (The direction is not read without visible-normal sampling.)
            normals.push(full.sample_normal(Vec3::new(0.0, 0.0, 1.0), u));
        }
    }
    normals
}

/// Directional albedo of the rough dielectric interface seen from `wi` (z up, relative
/// index `eta` across it): `(reflectance, transmittance)`, by quadrature over the
/// microfacet `normals` of [`quadrature_normals`], drawn from `D(m) cos θ_m`. Only the
/// parts asked for are summed (the other is 0): each table needs one.
fn albedo<const REFLECT: bool, const TRANSMIT: bool>(
    d: &Microfacet,
    normals: &[Vec3],
    wi: Vec3,
    eta: f64,
) -> (f64, f64) {
    let full = Microfacet {
        sample_visible: false,
        ..*d
    };
    // Every normal counted is one `wi` sees (`wi·m > 0`, `wi.z > 0`), so `wi`'s masking
    // `G1(wi, m)` is the same for all of them.
    let g1_i = full.g1_along(wi);
    let (mut r, mut t) = (0.0, 0.0);
    for &m in normals {
        let c = wi.dot(m);
        if c <= 0.0 || m.z <= 0.0 {
            continue;
        }
        // ∫ F D G |wi·m| / cos θ_i dω_m with dω_m-density D cos θ_m of the draws.
        let w = c / (wi.z * m.z);
        let f = fresnel::dielectric(c, eta);
        if REFLECT {
            let wr = m * (2.0 * c) - wi;
            if wr.z > 0.0 {
                r += f * (g1_i * full.g1(wr, m)) * w;
            }
        }
        // Refraction through m.
        let sin2_t = (1.0 - c * c) / (eta * eta);
        if TRANSMIT && sin2_t < 1.0 {
            let cos_t = (1.0 - sin2_t).sqrt();
            let wt = m * (c / eta - cos_t) - wi / eta;
            if wt.z < 0.0 {
                let g = g1_i * full.g1(wt, m);
                t += (1.0 - f) * g * w;
            }
        }
    }
    let n = (QUAD * QUAD) as f64;
    (r / n, t / n)
}

/// The transmittance table of the interface and its internal (diffuse) reflectance: a pure
/// function of the distribution and `eta`, so it is computed once per process for each
/// distinct pair (real scenes reuse a few roughnesses across many materials), its entries
/// in parallel. About 2 million microfacet terms: the transmittance table sums only
/// transmission and the internal reflectance only reflection (each once summed both and
/// dropped one, twice the work: 436 → 210 M instructions a load); it was a third of a
/// second of every load with a rough plastic.
fn interface_tables(distribution: &Microfacet, eta: f64) -> (Vec<f64>, f64) {
    use rayon::prelude::*;
    use std::collections::HashMap;
    use std::sync::{LazyLock, Mutex};
    type Tables = HashMap<String, (Vec<f64>, f64)>;
    static CACHE: LazyLock<Mutex<Tables>> = LazyLock::new(|| Mutex::new(HashMap::new()));
    // Debug prints every f64 exactly (shortest round trip), so the key is exact.
    let key = format!("{distribution:?} {eta:?}");
    if let Some(hit) = CACHE.lock().ok().and_then(|c| c.get(&key).cloned()) {
        return hit;
    }
    let at = |i: usize| {
        let mu = (i as f64 / (TABLE - 1) as f64).max(1e-6);
        Vec3::new((1.0 - mu * mu).sqrt(), 0.0, mu)
    };
    let normals = quadrature_normals(distribution);
    let transmittance: Vec<f64> = (0..TABLE)
        .into_par_iter()
        .map(|i| albedo::<false, true>(distribution, &normals, at(i), eta).1)
        .collect();
    let inside: Vec<f64> = (0..TABLE)
        .into_par_iter()
        .map(|i| albedo::<true, false>(distribution, &normals, at(i), 1.0 / eta).0 * at(i).z)
        .collect();
    // Summed in index order, as before: the result does not depend on the threads.
    let internal_reflectance = 2.0 * inside.iter().sum::<f64>() / TABLE as f64;
    let tables = (transmittance, internal_reflectance);
    if let Ok(mut c) = CACHE.lock() {
        c.insert(key, tables.clone());
    }
    tables
}

impl RoughPlastic {
    /// A rough plastic BSDF (computes its transmittance table).
    pub fn new(
        distribution: Microfacet,
        diffuse_reflectance: Texture,
        specular_reflectance: Texture,
        eta: f64,
        nonlinear: bool,
    ) -> Self {
        let (transmittance, internal_reflectance) = interface_tables(&distribution, eta);
        let mean = |t: &Texture| {
            let c = t.mean_value();
            (c.r + c.g + c.b) / 3.0
        };
        let (d, s) = (mean(&diffuse_reflectance), mean(&specular_reflectance));
        Self {
            distribution,
            diffuse_reflectance,
            specular_reflectance,
            eta,
            nonlinear,
            transmittance,
            internal_reflectance,
            specular_weight: if d + s > 0.0 { s / (d + s) } else { 0.5 },
        }
    }

    fn t(&self, cos: f64) -> f64 {
        let x = cos.clamp(0.0, 1.0) * (TABLE - 1) as f64;
        let i = (x as usize).min(TABLE - 2);
        let f = x - i as f64;
        self.transmittance[i] * (1.0 - f) + self.transmittance[i + 1] * f
    }

    fn prob_specular(&self, cos_o: f64) -> f64 {
        self.prob_specular_given(self.t(cos_o))
    }

    /// [`prob_specular`](Self::prob_specular) given `T(cos θ_o)`.
    fn prob_specular_given(&self, t: f64) -> f64 {
        let ps = (1.0 - t) * self.specular_weight;
        let pd = t * (1.0 - self.specular_weight);
        if ps + pd > 0.0 {
            ps / (ps + pd)
        } else {
            0.0
        }
    }

    /// `(eval, pdf)`, each only when asked for (see [`super::fused_eval_methods`]).
    #[inline(always)]
    fn evaluate<const EVAL: bool, const PDF: bool>(
        &self,
        at: &ShadingPoint,
        wo: Vec3,
        wi: Vec3,
    ) -> (Color, f64) {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return (Color::ZERO, 0.0);
        }
        let m = (wo + wi).normalize();
        // D and G do not depend on `sample_visible` (only the sampling does).
        let d = self.distribution.d(m);
        let t_o = self.t(wo.z);
        let value = if EVAL {
            let spec = if d > 0.0 {
                self.specular_reflectance.eval(at.uv)
                    * (fresnel::dielectric(wo.dot(m), self.eta)
                        * d
                        * self.distribution.g(wo, wi, m)
                        / (4.0 * wo.z))
            } else {
                Color::ZERO
            };
            let r = self.diffuse_reflectance.eval(at.uv);
            let r = if self.nonlinear {
                r.map(|v| v / (1.0 - v * self.internal_reflectance))
            } else {
                r / (1.0 - self.internal_reflectance)
            };
            spec + r * (FRAC_1_PI * wi.z * t_o * self.t(wi.z) / (self.eta * self.eta))
        } else {
            Color::ZERO
        };
        let pdf = if PDF {
            let ps = self.prob_specular_given(t_o);
            let spec = self.distribution.normal_pdf_given_d(wo, m, d) / (4.0 * wo.dot(m).abs());
            let p = ps * super::finite_or_zero(spec) + (1.0 - ps) * cosine_hemisphere_pdf(wi);
            super::finite_or_zero(p)
        } else {
            0.0
        };
        (value, pdf)
    }
}

impl BsdfPlugin for RoughPlastic {
    const NAME: &'static str = "roughplastic";

    fn sample_is_eval_pdf(&self) -> bool {
        // (Its sample evaluates `evaluate::<true, true>` at the drawn direction.)
        true
    }

    fn from_props<'a>(l: &mut Loader<'a>, p: &mut Props<'a>) -> SceneResult<Self> {
        let distribution = Microfacet::from_props(p, false)?;
        let c = Coating::from_props(l, p)?;
        Ok(Self::new(
            distribution,
            c.diffuse,
            c.specular,
            c.eta,
            c.nonlinear,
        ))
    }

    super::fused_eval_methods!();

    fn sample(&self, at: &ShadingPoint,
        wo: Vec3,
        u1: f64,
        u2: [f64; 2],
    ) -> Option<BsdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        let wi = if u1 < self.prob_specular(wo.z) {
            let m = self.distribution.sample_normal(wo, u2);
            m * (2.0 * wo.dot(m)) - wo
        } else {
            square_to_cosine_hemisphere(u2)
        };
        if wi.z <= 0.0 {
            return None;
        }
        let (value, pdf) = self.evaluate::<true, true>(at, wo, wi);
        super::smooth_sample(wi, pdf, value)
    }

    fn diffuse_reflectance(&self, at: &ShadingPoint, _wo: Vec3) -> Color {
        self.diffuse_reflectance.eval(at.uv)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bsdf::microfacet::Kind;

    /// One set of quadrature normals for every direction gives each albedo bit for bit as
    /// drawing the normals again for that direction, in the same order, does: Beckmann and
    /// GGX, isotropic and not, visible sampling asked for or not, both relative indices.
    #[test]
    fn shared_quadrature_normals_give_the_same_albedo() {
        for kind in [Kind::Beckmann, Kind::Ggx] {
            for (alpha_u, alpha_v) in [(0.2, 0.2), (0.05, 0.4)] {
                for sample_visible in [false, true] {
                    let d = Microfacet {
                        kind,
                        alpha_u,
                        alpha_v,
                        sample_visible,
                    };
                    let normals = quadrature_normals(&d);
                    for (cos, eta) in [(0.9f64, 1.5f64), (0.3, 1.0 / 1.5), (1e-6, 1.33)] {
                        let wi = Vec3::new((1.0 - cos * cos).sqrt(), 0.0, cos);
                        // The normals drawn for this direction, as the tables once were.
                        let full = Microfacet {
                            sample_visible: false,
                            ..d
                        };
                        let mut again = Vec::new();
                        for a in 0..QUAD {
                            for b in 0..QUAD {
                                let u = [
                                    (a as f64 + 0.5) / QUAD as f64,
                                    (b as f64 + 0.5) / QUAD as f64,
                                ];
                                again.push(full.sample_normal(wi, u));
                            }
                        }
                        let (r, t) = albedo::<true, true>(&d, &normals, wi, eta);
                        let (wr, wt) = albedo::<true, true>(&d, &again, wi, eta);
                        assert_eq!(
                            (r.to_bits(), t.to_bits()),
                            (wr.to_bits(), wt.to_bits()),
                            "{d:?}, cos {cos}, eta {eta}"
                        );
                        // Each table sums one part alone, and `wi`'s masking is hoisted
                        // out of the sum: the same bits as the masking of each normal.
                        let alone = (
                            albedo::<true, false>(&d, &normals, wi, eta),
                            albedo::<false, true>(&d, &normals, wi, eta),
                        );
                        assert_eq!(alone, ((r, 0.0), (0.0, t)));
                        for &m in normals.iter().filter(|m| wi.dot(**m) > 0.0) {
                            assert_eq!(full.g1(wi, m).to_bits(), full.g1_along(wi).to_bits());
                        }
                        // (No transmittance under total internal reflection.)
                        assert!(r > 0.0 && t >= 0.0 && r + t <= 1.0 + 1e-9, "{r} {t}");
                    }
                }
            }
        }
    }
}
