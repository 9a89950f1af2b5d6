//! `point`: an isotropic point light.
//!
//! | parameter | type | default |
//! |---|---|---|
//! | `intensity` | rgb, float or spectrum | 1 |
//! | `position` (point) or `to_world` | | origin |
//!
//! ```xml
//! <emitter type="point"><point name="position" x="0" y="2" z="0"/><rgb name="intensity" value="5"/></emitter>
//! ```

use super::Emitter;
use crate::math::{Color, Vec3};
use crate::scene::props::Props;
use crate::scene::SceneResult;

use super::DirectionSample;

/// Point light.
#[derive(Debug, Clone, PartialEq)]
pub struct PointLight {
    /// Position.
    pub position: Vec3,
    /// Radiant intensity.
    pub intensity: Color,
}

/// `point`: `intensity` (1), `position` (or the origin of `to_world`).
pub fn from_props(p: &mut Props<'_>) -> SceneResult<Emitter> {
    let to_world = p.transform("to_world")?;
    let position = p
        .vec3_opt("position")?
        .unwrap_or_else(|| to_world.point(Vec3::ZERO));
    Ok(Emitter::Point(PointLight {
        position,
        intensity: p.emission("intensity", Color::ONE)?,
    }))
}

impl PointLight {
    pub(crate) fn sample_direction(&self, p: Vec3) -> Option<DirectionSample> {
        let to = self.position - p;
        let dist2 = to.length_squared();
        if dist2 == 0.0 {
            return None;
        }
        let dist = dist2.sqrt();
        Some(DirectionSample {
            d: to / dist,
            dist,
            p: self.position,
            n: Vec3::ZERO,
            pdf: 1.0,
            weight: self.intensity / dist2,
            delta: true,
        })
    }
}
