//! `plastic`: a diffuse base under a smooth dielectric coating (Mitsuba 3 semantics).
//!
//! | parameter | type | default |
//! |---|---|---|
//! | `diffuse_reflectance` | rgb, float or texture | 0.5 |
//! | `specular_reflectance` | rgb, float or texture | 1 |
//! | `int_ior`, `ext_ior` | float or name (`polypropylene`, `air`, ...) | 1.49, 1.000277 |
//! | `nonlinear` | boolean | false |
//!
//! Specular lobe: Dirac reflection weighted by the Fresnel reflectance `F(cos θ_o)`.
//! Diffuse lobe: `R / (1 − F_dr) · (1/η²) (1 − F_i)(1 − F_o) cos θ_i / π` (with
//! `nonlinear`: `R / (1 − R F_dr)`), `F_dr` the diffuse internal Fresnel reflectance.
//! The specular lobe is chosen with probability `F_o s / (F_o s + (1 − F_o)(1 − s))`,
//! `s = mean(specular) / (mean(diffuse) + mean(specular))`.
//!
//! ```xml
//! <bsdf type="plastic"><rgb name="diffuse_reflectance" value="0.1, 0.27, 0.36"/></bsdf>
//! ```

use std::f64::consts::FRAC_1_PI;

use super::fresnel;
use super::BsdfSample;
use crate::math::{Color, Vec3};
use crate::sampling::{cosine_hemisphere_pdf, square_to_cosine_hemisphere};
use crate::texture::Texture;
use super::{BsdfPlugin, ShadingPoint};
use crate::scene::load::Loader;
use crate::scene::props::Props;
use crate::scene::SceneResult;

/// Smooth plastic.
#[derive(Debug, Clone, PartialEq)]
pub struct Plastic {
    /// Base colour.
    pub diffuse_reflectance: Texture,
    /// Coating tint.
    pub specular_reflectance: Texture,
    /// Relative index of refraction (interior / exterior).
    pub eta: f64,
    /// Nonlinear colour shift of the base.
    pub nonlinear: bool,
    fdr_int: f64,
    specular_weight: f64,
}

impl Plastic {
    /// A plastic BSDF.
    pub fn new(
        diffuse_reflectance: Texture,
        specular_reflectance: Texture,
        eta: f64,
        nonlinear: bool,
    ) -> Self {
        let mean = |t: &Texture| {
            let c = t.mean_value();
            (c.r + c.g + c.b) / 3.0
        };
        let (d, s) = (mean(&diffuse_reflectance), mean(&specular_reflectance));
        Self {
            fdr_int: fresnel::diffuse_reflectance(1.0 / eta),
            specular_weight: if d + s > 0.0 { s / (d + s) } else { 0.5 },
            diffuse_reflectance,
            specular_reflectance,
            eta,
            nonlinear,
        }
    }

    /// Fresnel reflectance of the coating at `cos θ_o`.
    pub fn fresnel_o(&self, cos_o: f64) -> f64 {
        fresnel::dielectric(cos_o, self.eta)
    }

    fn prob_specular(&self, f_o: f64) -> f64 {
        let ps = f_o * self.specular_weight;
        let pd = (1.0 - f_o) * (1.0 - self.specular_weight);
        if ps + pd > 0.0 {
            ps / (ps + pd)
        } else {
            0.0
        }
    }

    fn diffuse(&self, uv: [f64; 2], f_o: f64, cos_i: f64) -> Color {
        let r = self.diffuse_reflectance.eval(uv);
        let r = if self.nonlinear {
            r.map(|v| v / (1.0 - v * self.fdr_int))
        } else {
            r / (1.0 - self.fdr_int)
        };
        let f_i = fresnel::dielectric(cos_i, self.eta);
        r * (FRAC_1_PI * cos_i * (1.0 - f_o) * (1.0 - f_i) / (self.eta * self.eta))
    }
}

impl BsdfPlugin for Plastic {
    const NAME: &'static str = "plastic";

    fn from_props<'a>(l: &mut Loader<'a>, p: &mut Props<'a>) -> SceneResult<Self> {
        let c = Coating::from_props(l, p)?;
        Ok(Self::new(c.diffuse, c.specular, c.eta, c.nonlinear))
    }

    fn eval(&self, at: &ShadingPoint, wo: Vec3, wi: Vec3) -> Color {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return Color::ZERO;
        }
        self.diffuse(at.uv, fresnel::dielectric(wo.z, self.eta), wi.z)
    }

    fn pdf(&self, _at: &ShadingPoint, wo: Vec3, wi: Vec3) -> f64 {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return 0.0;
        }
        (1.0 - self.prob_specular(fresnel::dielectric(wo.z, self.eta))) * cosine_hemisphere_pdf(wi)
    }

    fn sample(&self, at: &ShadingPoint,
        wo: Vec3,
        u1: f64,
        u2: [f64; 2],
    ) -> Option<BsdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        let f_o = fresnel::dielectric(wo.z, self.eta);
        let ps = self.prob_specular(f_o);
        if u1 < ps {
            return Some(BsdfSample {
                wi: Vec3::new(-wo.x, -wo.y, wo.z),
                weight: self.specular_reflectance.eval(at.uv) * (f_o / ps),
                pdf: ps,
                delta: true,
                null: false,
            });
        }
        let wi = square_to_cosine_hemisphere(u2);
        super::smooth_sample(
            wi,
            (1.0 - ps) * cosine_hemisphere_pdf(wi),
            self.diffuse(at.uv, f_o, wi.z),
        )
    }

    fn delta_lobes(&self, at: &ShadingPoint, wo: Vec3, f: &mut dyn FnMut(Vec3, Color)) {
        if wo.z > 0.0 {
            let mirror = Vec3::new(-wo.x, -wo.y, wo.z);
            f(mirror, self.specular_reflectance.eval(at.uv) * self.fresnel_o(wo.z));
        }
    }

    fn diffuse_reflectance(&self, at: &ShadingPoint, _wo: Vec3) -> Color {
        self.diffuse_reflectance.eval(at.uv)
    }
}

/// Parameters shared by the plastic BSDFs.
pub(crate) struct Coating {
    pub(crate) eta: f64,
    pub(crate) diffuse: Texture,
    pub(crate) specular: Texture,
    pub(crate) nonlinear: bool,
}

impl Coating {
    /// The parameters of a dielectric coating over a diffuse base (`plastic`, `roughplastic`).
    pub(crate) fn from_props<'a>(l: &mut Loader<'a>, p: &mut Props<'a>) -> SceneResult<Self> {
        let int_ior = super::fresnel::ior_value(p, "int_ior", 1.49)?;
        let ext_ior = super::fresnel::ior_value(p, "ext_ior", 1.000_277)?;
        Ok(Self {
            eta: int_ior / ext_ior,
            diffuse: l.texture(p, "diffuse_reflectance", Color::splat(0.5))?,
            specular: l.texture(p, "specular_reflectance", Color::ONE)?,
            nonlinear: p.bool("nonlinear", false)?,
        })
    }
}
