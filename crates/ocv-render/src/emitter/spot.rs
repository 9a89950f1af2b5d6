//! `spot`: a point light shining a cone (Mitsuba 3's `spot`): full intensity inside
//! `beam_width`, falling linearly in angle to zero at `cutoff_angle`, optionally
//! modulated by a texture projected over the cone.
//!
//! | parameter | type | default |
//! |---|---|---|
//! | `intensity` | rgb, float or spectrum: radiant intensity on the axis | 1 |
//! | `cutoff_angle` | float, degrees: half-angle where the light ends | 20 |
//! | `beam_width` | float, degrees: half-angle of full intensity | ¾ `cutoff_angle` |
//! | `texture` | texture: projected with uv = ½ + ½ (x, y) / (z tan `cutoff_angle`) in the light's frame | none |
//! | `to_world` | transform: the light at its origin, shining along its +z | identity |
//!
//! A Dirac emitter, like `point`: it cannot be hit and has no density to combine in a
//! mixture.
//!
//! ```xml
//! <emitter type="spot">
//!     <transform name="to_world"><lookat origin="0, 3, 0" target="0, 0, 0" up="0, 0, 1"/></transform>
//!     <rgb name="intensity" value="10"/><float name="cutoff_angle" value="30"/>
//! </emitter>
//! ```

use super::{DirectionSample, Emitter};
use crate::math::{Color, Vec3};
use crate::scene::load::Loader;
use crate::scene::props::Props;
use crate::scene::{SceneError, SceneResult};
use crate::texture::Texture;

/// Spot light.
#[derive(Debug, Clone, PartialEq)]
pub struct SpotLight {
    /// Position (the origin of `to_world`).
    pub position: Vec3,
    /// The linear part of world → light, rows (directions are normalised after it).
    pub to_local: [Vec3; 3],
    /// Radiant intensity on the axis.
    pub intensity: Color,
    /// Cutoff half-angle (radians).
    pub cutoff: f64,
    /// Full-intensity half-angle (radians).
    pub beam: f64,
    /// Projected texture.
    pub texture: Option<Box<Texture>>,
}

/// `spot`: `intensity`, `cutoff_angle`, `beam_width`, `texture`, `to_world`.
pub fn from_props<'a>(l: &mut Loader<'a>, p: &mut Props<'a>) -> SceneResult<Emitter> {
    let to_world = p.transform("to_world")?;
    let cutoff_deg = p.float("cutoff_angle", 20.0)?;
    let beam_deg = p.float("beam_width", cutoff_deg * 0.75)?;
    if !(cutoff_deg > 0.0 && cutoff_deg < 90.0) {
        return Err(SceneError::at(
            &p.node().loc,
            format!("cutoff_angle must lie in (0, 90) degrees, got {cutoff_deg}"),
        ));
    }
    if !(beam_deg > 0.0 && beam_deg <= cutoff_deg) {
        return Err(SceneError::at(
            &p.node().loc,
            format!(
                "beam_width must lie in (0, cutoff_angle = {cutoff_deg}] degrees, got {beam_deg}"
            ),
        ));
    }
    let texture = if p.get("texture").is_some() {
        Some(Box::new(l.texture(p, "texture", Color::ONE)?))
    } else {
        None
    };
    let inv = to_world.inverse();
    let col = |v: Vec3| inv.vector(v);
    let (x, y, z) = (
        col(Vec3::new(1.0, 0.0, 0.0)),
        col(Vec3::new(0.0, 1.0, 0.0)),
        col(Vec3::new(0.0, 0.0, 1.0)),
    );
    Ok(Emitter::Spot(SpotLight {
        position: to_world.point(Vec3::ZERO),
        to_local: [
            Vec3::new(x.x, y.x, z.x),
            Vec3::new(x.y, y.y, z.y),
            Vec3::new(x.z, y.z, z.z),
        ],
        intensity: p.emission("intensity", Color::ONE)?,
        cutoff: cutoff_deg.to_radians(),
        beam: beam_deg.to_radians(),
        texture,
    }))
}

impl SpotLight {
    /// The intensity towards the light-frame direction `local` (unit).
    pub fn falloff(&self, local: Vec3) -> Color {
        let cos = local.z;
        if cos <= self.cutoff.cos() {
            return Color::ZERO;
        }
        let mut value = self.intensity;
        if let Some(t) = &self.texture {
            let f = 0.5 / (cos * self.cutoff.tan());
            value *= t.eval([0.5 + f * local.x, 0.5 + f * local.y]);
        }
        if cos >= self.beam.cos() {
            value
        } else {
            value * ((self.cutoff - cos.clamp(-1.0, 1.0).acos()) / (self.cutoff - self.beam))
        }
    }

    pub(crate) fn sample_direction(&self, p: Vec3) -> Option<DirectionSample> {
        let position = self.position;
        let to = position - p;
        let dist2 = to.length_squared();
        if dist2 == 0.0 {
            return None;
        }
        let dist = dist2.sqrt();
        let w = -to;
        let [r0, r1, r2] = self.to_local;
        let local = Vec3::new(r0.dot(w), r1.dot(w), r2.dot(w)).normalize();
        Some(DirectionSample {
            d: to / dist,
            dist,
            p: position,
            n: Vec3::ZERO,
            pdf: 1.0,
            weight: self.falloff(local) / dist2,
            delta: true,
        })
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "test code")]

    use super::*;
    use crate::scene::{load_str, LoadOptions};

    fn spot(body: &str) -> SpotLight {
        let xml =
            format!("<scene version=\"3.0.0\"><emitter type=\"spot\">{body}</emitter></scene>");
        let s = load_str(
            std::path::Path::new("spot.xml"),
            &xml,
            &LoadOptions::default(),
        )
        .unwrap();
        match &s.emitters[0] {
            Emitter::Spot(e) => e.clone(),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn cone_falloff_and_inverse_square() {
        let s = spot(
            r#"<transform name="to_world"><lookat origin="0, 3, 0" target="0, 0, 0" up="0, 0, 1"/></transform>
               <rgb name="intensity" value="8"/><float name="cutoff_angle" value="30"/><float name="beam_width" value="10"/>"#,
        );
        // Straight below at distance 3: the full intensity over 3².
        let d = s.sample_direction(Vec3::ZERO).unwrap();
        assert!((d.weight.r - 8.0 / 9.0).abs() < 1e-12);
        assert!((d.d - Vec3::new(0.0, 1.0, 0.0)).length() < 1e-12);
        assert!(d.delta && d.dist == 3.0);
        // At 20° off the axis: halfway through the linear falloff from 10° to 30°.
        let t = 20f64.to_radians();
        let p = Vec3::new(3.0 * t.tan(), 0.0, 0.0);
        let d = s.sample_direction(p).unwrap();
        let want = 8.0 * 0.5 / (p - s.position).length_squared();
        assert!((d.weight.r - want).abs() < 1e-9, "{} vs {want}", d.weight.r);
        // Outside the cutoff and behind the light: nothing.
        let t = 31f64.to_radians();
        assert!(s
            .sample_direction(Vec3::new(3.0 * t.tan(), 0.0, 0.0))
            .unwrap()
            .weight
            .is_black());
        assert!(s
            .sample_direction(Vec3::new(0.0, 5.0, 0.0))
            .unwrap()
            .weight
            .is_black());
    }

    #[test]
    fn the_texture_spans_the_cone() {
        // A checkerboard of 2×2 cells over uv: the axis sits at a corner of four cells,
        // and directions just inside the cutoff reach the texture's edges.
        let s = spot(
            r#"<float name="cutoff_angle" value="40"/><float name="beam_width" value="40"/>
               <texture type="checkerboard" name="texture"><rgb name="color0" value="1"/><rgb name="color1" value="0"/></texture>"#,
        );
        let c = s.cutoff.tan();
        let at = |x: f64, y: f64| s.falloff(Vec3::new(x * c, y * c, 1.0).normalize()).r;
        // uv = ½ + ½ (x, y): quadrants of the cone pick alternating cells.
        assert_ne!(at(0.5, 0.5), at(-0.5, 0.5));
        assert_eq!(at(0.5, 0.5), at(-0.5, -0.5));
        assert_eq!(at(0.5, -0.5), at(-0.5, 0.5));
    }
}
