//! `constant`: a uniform environment of the given `radiance`, sampled uniformly over the
//! sphere (density `1/(4π)`).
//!
//! | parameter | type | default |
//! |---|---|---|
//! | `radiance` | rgb, float or spectrum | 1 |
//!
//! ```xml
//! <emitter type="constant"><rgb name="radiance" value="0.5"/></emitter>
//! ```

use super::Emitter;
use crate::scene::props::Props;
use crate::scene::SceneResult;
use std::f64::consts::PI;

use crate::math::{Color, Vec3};
use crate::sampling::square_to_uniform_sphere;

use super::DirectionSample;

/// Constant environment.
#[derive(Debug, Clone, PartialEq)]
pub struct ConstantLight {
    /// Radiance from every direction.
    pub radiance: Color,
}

/// `constant`: `radiance` (1).
pub fn from_props(p: &mut Props<'_>) -> SceneResult<Emitter> {
    Ok(Emitter::Constant(ConstantLight {
        radiance: p.emission("radiance", Color::ONE)?,
    }))
}

/// Density of a direction.
pub fn pdf(_d: Vec3) -> f64 {
    0.25 / PI
}

impl ConstantLight {
    pub(crate) fn sample_direction(&self, u: [f64; 2]) -> Option<DirectionSample> {
        let d = square_to_uniform_sphere(u);
        Some(DirectionSample {
            d,
            dist: f64::INFINITY,
            p: d * f64::INFINITY,
            n: Vec3::ZERO,
            pdf: pdf(d),
            weight: self.radiance / pdf(d),
            delta: false,
        })
    }
}
