//! Integrators: compute the radiance arriving along a camera ray.
//!
//! One integrator = one file plus one variant of [`IntegratorSpec`] and one line in
//! [`crate::scene::load`]'s integrator registry.

pub mod control;
pub mod direct;
pub mod dms;

use crate::math::{Color, Ray};
use crate::sampler::PixelSampler;
use crate::scene::Interaction;
use crate::scene::Scene;

pub use direct::DirectSettings;
pub use dms::{DmsEstimator, DmsSettings};

/// The first hit of a camera ray and the emitted radiance seen there (unless emitters are
/// hidden); `Err` with the environment's radiance (or black) when the ray leaves the scene.
pub fn camera_hit(
    scene: &Scene,
    ray: &Ray,
    hide_emitters: bool,
) -> Result<(Interaction, Color), Color> {
    let Some(si) = scene.intersect(ray) else {
        return Err(match (scene.environment, hide_emitters) {
            (Some(e), false) => scene.emitters[e].eval(None, ray.d),
            _ => Color::ZERO,
        });
    };
    let emitted = match (scene.shapes[si.shape].emitter, hide_emitters) {
        (Some(e), false) => scene.emitters[e].eval(Some(&si.sp), ray.d),
        _ => Color::ZERO,
    };
    Ok((si, emitted))
}

/// A configured integrator.
#[derive(Debug, Clone, PartialEq)]
#[allow(
    clippy::large_enum_variant,
    reason = "one per scene, matched once per camera sample: boxing would add a pointer chase"
)]
pub enum IntegratorSpec {
    /// Mitsuba's `direct`.
    Direct(DirectSettings),
    /// The paper's deterministic-mixture integrator with any estimator.
    Dms(DmsSettings),
}

impl IntegratorSpec {
    /// Radiance along `ray`.
    #[inline]
    pub fn li(&self, scene: &Scene, ray: &Ray, sampler: &mut PixelSampler) -> Color {
        match self {
            Self::Direct(s) => direct::li(s, scene, ray, sampler),
            Self::Dms(s) => dms::li(s, scene, ray, sampler, &mut []),
        }
    }

    /// Names of the auxiliary per-pixel outputs (AOVs) of [`li_aov`](Self::li_aov).
    pub fn aov_names(&self) -> Vec<String> {
        match self {
            Self::Direct(_) => Vec::new(),
            Self::Dms(s) => s.aov_names(),
        }
    }

    /// Radiance along `ray`, also writing one value per AOV into `aov` (entries stay NaN
    /// for samples without one, e.g. a camera ray that leaves the scene).
    #[inline]
    pub fn li_aov(
        &self,
        scene: &Scene,
        ray: &Ray,
        sampler: &mut PixelSampler,
        aov: &mut [f64],
    ) -> Color {
        match self {
            Self::Direct(s) => direct::li(s, scene, ray, sampler),
            Self::Dms(s) => dms::li(s, scene, ray, sampler, aov),
        }
    }

    /// Plugin name.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Direct(_) => "direct",
            Self::Dms(_) => "dms",
        }
    }

    /// Derives what the integrator needs from the loaded scene.
    pub fn prepare(
        &mut self,
        geometry: &[crate::shape::Geometry],
        emitters: &[crate::emitter::Emitter],
    ) -> Result<(), String> {
        match self {
            Self::Direct(_) => Ok(()),
            Self::Dms(s) => s.prepare(geometry, emitters),
        }
    }
}
