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

use crate::math::{Color, Vec3};

use super::DirectionSample;

/// Point light.
#[derive(Debug, Clone, PartialEq)]
pub struct PointLight {
    /// Position.
    pub position: Vec3,
    /// Radiant intensity.
    pub intensity: Color,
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
