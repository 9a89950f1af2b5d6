//! BSDFs in Mitsuba 3's conventions, in the local shading frame (z = shading normal).
//!
//! Directions follow the literature: `wo` points towards the viewer, `wi` towards the light
//! (the sampled direction). As in Mitsuba, `eval` **includes the cosine** `|cos θ_wi|`, and
//! `sample` returns the weight `eval / pdf`.

pub mod blend;
pub mod conductor;
pub mod diffuse;
pub mod fresnel;
pub mod microfacet;
pub mod plastic;
pub mod presets;
pub mod roughconductor;
pub mod roughplastic;
pub mod twosided;

use crate::math::{Color, Vec3};

pub use blend::Blend;
pub use conductor::Conductor;
pub use diffuse::Diffuse;
pub use plastic::Plastic;
pub use roughconductor::RoughConductor;
pub use roughplastic::RoughPlastic;
pub use twosided::TwoSided;

/// A sampled direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BsdfSample {
    /// Direction towards the light (local frame).
    pub wi: Vec3,
    /// `f · |cos θ_wi| / pdf`.
    pub weight: Color,
    /// Solid-angle density (meaningless for delta lobes).
    pub pdf: f64,
    /// Drawn from a Dirac lobe.
    pub delta: bool,
}

/// A non-Dirac sample of direction `wi` drawn with density `pdf`, weighted `value / pdf`;
/// `None` (a failed draw) when the density vanishes or the weight is not finite.
pub(crate) fn smooth_sample(wi: Vec3, pdf: f64, value: Color) -> Option<BsdfSample> {
    if !(pdf > 0.0) {
        return None;
    }
    let weight = value / pdf;
    weight.is_finite().then_some(BsdfSample {
        wi,
        weight,
        pdf,
        delta: false,
    })
}

/// Every BSDF (enum dispatch).
#[derive(Debug, Clone, PartialEq)]
pub enum Bsdf {
    /// Lambertian.
    Diffuse(Diffuse),
    /// Smooth conductor (Dirac reflection).
    Conductor(Conductor),
    /// Rough conductor (microfacet).
    RoughConductor(RoughConductor),
    /// Two-sided adapter.
    TwoSided(TwoSided),
    /// Smooth plastic.
    Plastic(Plastic),
    /// Blend of two BSDFs.
    Blend(Blend),
    /// Rough plastic.
    RoughPlastic(RoughPlastic),
}

impl Bsdf {
    /// `f(wo, wi) · |cos θ_wi|` (zero for Dirac lobes).
    pub fn eval(&self, uv: [f64; 2], wo: Vec3, wi: Vec3) -> Color {
        match self {
            Self::Diffuse(b) => b.eval(uv, wo, wi),
            Self::Conductor(_) => Color::ZERO,
            Self::RoughConductor(b) => b.eval(uv, wo, wi),
            Self::TwoSided(b) => b.eval(uv, wo, wi),
            Self::Plastic(b) => b.eval(uv, wo, wi),
            Self::Blend(b) => b.eval(uv, wo, wi),
            Self::RoughPlastic(b) => b.eval(uv, wo, wi),
        }
    }

    /// Density of `sample` producing `wi` (zero for Dirac lobes).
    pub fn pdf(&self, uv: [f64; 2], wo: Vec3, wi: Vec3) -> f64 {
        match self {
            Self::Diffuse(b) => b.pdf(wo, wi),
            Self::Conductor(_) => 0.0,
            Self::RoughConductor(b) => b.pdf(wo, wi),
            Self::TwoSided(b) => b.pdf(uv, wo, wi),
            Self::Plastic(b) => b.pdf(wo, wi),
            Self::Blend(b) => b.pdf(uv, wo, wi),
            Self::RoughPlastic(b) => b.pdf(wo, wi),
        }
    }

    /// Draws `wi` given `wo`; `None` when the draw fails (e.g. below the horizon).
    pub fn sample(&self, uv: [f64; 2], wo: Vec3, u1: f64, u2: [f64; 2]) -> Option<BsdfSample> {
        match self {
            Self::Diffuse(b) => b.sample(uv, wo, u2),
            Self::Conductor(b) => b.sample(uv, wo),
            Self::RoughConductor(b) => b.sample(uv, wo, u2),
            Self::TwoSided(b) => b.sample(uv, wo, u1, u2),
            Self::Plastic(b) => b.sample(uv, wo, u1, u2),
            Self::Blend(b) => b.sample(uv, wo, u1, u2),
            Self::RoughPlastic(b) => b.sample(uv, wo, u1, u2),
        }
    }

    /// Calls `f(wi, weight)` for every Dirac lobe at `wo`, with the lobe's full weight
    /// (`∫` of the lobe, e.g. Fresnel × tint for a mirror) — the part of the BSDF that a
    /// mixture of densities cannot represent and an integrator handles by tracing `wi`.
    pub fn delta_lobes(&self, uv: [f64; 2], wo: Vec3, f: &mut dyn FnMut(Vec3, Color)) {
        let mirror = Vec3::new(-wo.x, -wo.y, wo.z);
        match self {
            Self::Conductor(b) if wo.z > 0.0 => f(
                mirror,
                b.ior.fresnel(wo.z) * b.specular_reflectance.eval(uv),
            ),
            Self::Plastic(b) if wo.z > 0.0 => {
                f(mirror, b.specular_reflectance.eval(uv) * b.fresnel_o(wo.z))
            }
            Self::TwoSided(b) => {
                if wo.z >= 0.0 {
                    b.front.delta_lobes(uv, wo, f)
                } else {
                    let flip = |v: Vec3| Vec3::new(v.x, v.y, -v.z);
                    b.back
                        .delta_lobes(uv, flip(wo), &mut |wi, w| f(flip(wi), w))
                }
            }
            Self::Blend(b) => {
                let w = b.weight_at(uv);
                b.b0.delta_lobes(uv, wo, &mut |wi, c| f(wi, c * (1.0 - w)));
                b.b1.delta_lobes(uv, wo, &mut |wi, c| f(wi, c * w));
            }
            _ => {}
        }
    }

    /// True when every lobe is a Dirac delta (no density to combine in a mixture).
    pub fn is_delta(&self) -> bool {
        match self {
            Self::Conductor(_) => true,
            Self::Diffuse(_)
            | Self::RoughConductor(_)
            | Self::Plastic(_)
            | Self::RoughPlastic(_) => false,
            Self::TwoSided(b) => b.front.is_delta() && b.back.is_delta(),
            Self::Blend(b) => b.b0.is_delta() && b.b1.is_delta(),
        }
    }

    /// Short name (the Mitsuba plugin name).
    pub fn name(&self) -> &'static str {
        match self {
            Self::Diffuse(_) => "diffuse",
            Self::Conductor(_) => "conductor",
            Self::RoughConductor(_) => "roughconductor",
            Self::TwoSided(_) => "twosided",
            Self::Plastic(_) => "plastic",
            Self::Blend(_) => "blendbsdf",
            Self::RoughPlastic(_) => "roughplastic",
        }
    }
}
