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
use super::{BsdfPlugin, ShadingPoint};
use crate::scene::load::Loader;
use crate::scene::props::Props;
use crate::scene::{SceneError, SceneResult};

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
    /// `eta` and `k`, or a `material` preset name (`none`: a perfect mirror).
    pub fn from_props(p: &mut Props<'_>) -> SceneResult<Self> {
        let material = p.string("material")?;
        let eta = p.unbounded_opt("eta")?;
        let k = p.unbounded_opt("k")?;
        match (eta, k, material) {
            (Some(eta), Some(k), _) => Ok(Ior::Complex { eta, k }),
            (Some(_), None, _) | (None, Some(_), _) => Err(SceneError::at(
                &p.node().loc,
                "give both \"eta\" and \"k\" for a conductor",
            )),
            (None, None, None) => Ok(Ior::None),
            (None, None, Some((m, _))) if m == "none" => Ok(Ior::None),
            (None, None, Some((m, node))) => match crate::bsdf::presets::conductor(&m) {
                Some((eta, k)) => Ok(Ior::Complex {
                    eta: Color::from_array(eta),
                    k: Color::from_array(k),
                }),
                None => {
                    let names: Vec<&str> = crate::bsdf::presets::CONDUCTORS
                        .iter()
                        .map(|(n, _, _)| *n)
                        .collect();
                    Err(SceneError::at(
                        node.attr("value").map_or(&node.loc, |a| &a.loc),
                        format!("unknown conductor material \"{m}\""),
                    )
                    .hint(format!("use \"none\" or one of: {}", names.join(", "))))
                }
            },
        }
    }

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

impl BsdfPlugin for Conductor {
    const NAME: &'static str = "conductor";

    fn from_props<'a>(l: &mut Loader<'a>, p: &mut Props<'a>) -> SceneResult<Self> {
        Ok(Self {
            ior: Ior::from_props(p)?,
            specular_reflectance: l.texture(p, "specular_reflectance", Color::ONE)?,
        })
    }

    fn eval(&self, _at: &ShadingPoint, _wo: Vec3, _wi: Vec3) -> Color {
        Color::ZERO
    }

    fn pdf(&self, _at: &ShadingPoint, _wo: Vec3, _wi: Vec3) -> f64 {
        0.0
    }

    fn sample(&self, at: &ShadingPoint, wo: Vec3, _u1: f64, _u2: [f64; 2]) -> Option<BsdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        Some(BsdfSample {
            wi: Vec3::new(-wo.x, -wo.y, wo.z),
            weight: self.ior.fresnel(wo.z) * self.specular_reflectance.eval(at.uv),
            pdf: 1.0,
            delta: true,
            null: false,
        })
    }

    fn delta_lobes(&self, at: &ShadingPoint, wo: Vec3, f: &mut dyn FnMut(Vec3, Color)) {
        if wo.z > 0.0 {
            let mirror = Vec3::new(-wo.x, -wo.y, wo.z);
            f(mirror, self.ior.fresnel(wo.z) * self.specular_reflectance.eval(at.uv));
        }
    }

    fn is_delta(&self) -> bool {
        true
    }
}
