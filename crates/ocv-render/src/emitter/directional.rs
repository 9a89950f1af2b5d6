//! `directional`: a distant light arriving from one direction with the same irradiance
//! everywhere (Mitsuba 3's `directional`, the sun without its disk).
//!
//! | parameter | type | default |
//! |---|---|---|
//! | `irradiance` | rgb, float or spectrum: irradiance on a surface facing the light | 1 |
//! | `direction` (vector) or `to_world` (its +z) | the direction the light travels in | +z |
//!
//! A Dirac emitter: it cannot be hit by rays, has no density to combine in a mixture
//! (`dms` adds its one sample outside the mixture, as for point lights) and its shadow
//! rays run to infinity.
//!
//! ```xml
//! <emitter type="directional"><vector name="direction" x="0" y="-1" z="-1"/><rgb name="irradiance" value="3"/></emitter>
//! ```

use super::{DirectionSample, Emitter};
use crate::math::{Color, Vec3};
use crate::scene::props::Props;
use crate::scene::{SceneError, SceneResult};

/// Directional light.
#[derive(Debug, Clone, PartialEq)]
pub struct DirectionalLight {
    /// Unit direction the light travels in.
    pub direction: Vec3,
    /// Irradiance on a surface facing the light.
    pub irradiance: Color,
}

/// `directional`: `irradiance` (1), `direction` (or +z of `to_world`).
pub fn from_props(p: &mut Props<'_>) -> SceneResult<Emitter> {
    let has_transform = p.get("to_world").is_some();
    let to_world = p.transform("to_world")?;
    let direction = match p.vec3_opt("direction")? {
        Some(_) if has_transform => {
            return Err(SceneError::at(
                &p.node().loc,
                "a directional light takes a \"direction\" or a \"to_world\", not both",
            )
            .hint("remove one of them"))
        }
        Some(d) => d,
        None => to_world.vector(Vec3::new(0.0, 0.0, 1.0)),
    };
    let len = direction.length();
    if !(len > 0.0 && len.is_finite()) {
        return Err(SceneError::at(
            &p.node().loc,
            "the directional light's direction has zero or non-finite length",
        ));
    }
    Ok(Emitter::Directional(DirectionalLight {
        direction: direction / len,
        irradiance: p.emission("irradiance", Color::ONE)?,
    }))
}

impl DirectionalLight {
    pub(crate) fn sample_direction(&self) -> DirectionSample {
        let d = -self.direction;
        DirectionSample {
            d,
            dist: f64::INFINITY,
            p: d * f64::INFINITY,
            n: Vec3::ZERO,
            pdf: 1.0,
            weight: self.irradiance,
            delta: true,
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "test code")]

    use super::*;
    use crate::scene::{load_str, LoadOptions};

    fn light(body: &str) -> DirectionalLight {
        let xml = format!(
            "<scene version=\"3.0.0\"><emitter type=\"directional\">{body}</emitter></scene>"
        );
        let s = load_str(std::path::Path::new("d.xml"), &xml, &LoadOptions::default()).unwrap();
        match &s.emitters[0] {
            Emitter::Directional(e) => e.clone(),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn direction_from_the_vector_or_the_transform() {
        let a = light(
            r#"<vector name="direction" x="0" y="-2" z="0"/><rgb name="irradiance" value="3"/>"#,
        );
        let s = a.sample_direction();
        assert_eq!(s.d, Vec3::new(0.0, 1.0, 0.0));
        assert_eq!(s.weight, Color::splat(3.0));
        assert!(s.delta && s.dist.is_infinite());
        // to_world's +z: rotated 90° about x, +z becomes −y.
        let b = light(r#"<transform name="to_world"><rotate x="1" angle="90"/></transform>"#);
        assert!((b.direction - Vec3::new(0.0, -1.0, 0.0)).length() < 1e-12);
        assert_eq!(b.irradiance, Color::ONE);
    }
}
