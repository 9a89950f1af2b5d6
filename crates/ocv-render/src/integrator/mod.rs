//! Integrators: compute the radiance arriving along a camera ray.
//!
//! One integrator = one file plus one variant of [`IntegratorSpec`] and one line in
//! [`crate::scene::load`]'s integrator registry.

pub mod direct;

use crate::math::{Color, Ray};
use crate::sampler::PixelSampler;
use crate::scene::Scene;

pub use direct::DirectSettings;

/// A configured integrator.
#[derive(Debug, Clone, PartialEq)]
pub enum IntegratorSpec {
    /// Mitsuba's `direct`.
    Direct(DirectSettings),
}

impl IntegratorSpec {
    /// Radiance along `ray`.
    #[inline]
    pub fn li(&self, scene: &Scene, ray: &Ray, sampler: &mut PixelSampler) -> Color {
        match self {
            Self::Direct(s) => direct::li(s, scene, ray, sampler),
        }
    }

    /// Plugin name.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Direct(_) => "direct",
        }
    }
}
