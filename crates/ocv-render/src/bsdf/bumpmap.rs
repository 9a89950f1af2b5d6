//! `bumpmap`: perturbs the shading normal of a nested BSDF by the gradient of a height
//! texture (Mitsuba 3's `bumpmap`).
//!
//! | parameter | type | default |
//! |---|---|---|
//! | (nested) | one texture: the height, read as a scalar (luminance) | required |
//! | (nested) | one BSDF | required |
//! | `scale` | float: multiplies the height | 1 |
//! | `flip_invalid_normals` | boolean | true |
//! | `use_shadowing_function` | boolean | true |
//!
//! With `h` the scaled height and `∇h` its (u, v) gradient (bilinear images:
//! [`Texture::eval_grad`]), the surface is displaced along its shading normal: `∂p/∂u`
//! gets `∂h/∂u` along the normal in place of its own normal component (likewise v), the
//! bumped normal is `∂p/∂u × ∂p/∂v`, turned to the geometric normal's side. Then as
//! `normalmap` ([`super::perturb`]): flipped when it faces away from the viewer, the
//! shadowing term, zero for a light direction on different sides of the two frames.
//!
//! ```xml
//! <bsdf type="bumpmap">
//!     <texture type="bitmap"><boolean name="raw" value="true"/>
//!         <string name="filename" value="textures/bumps.png"/></texture>
//!     <float name="scale" value="0.5"/>
//!     <bsdf type="roughplastic"/>
//! </bsdf>
//! ```

use std::sync::Arc;

use super::normalmap::single_nested;
use super::perturb::{flip_invalid, frame_around, Perturbed};
use super::{Bsdf, BsdfPlugin, BsdfSample, ShadingPoint};
use crate::math::{Color, Frame, Vec3};
use crate::scene::load::Loader;
use crate::scene::props::Props;
use crate::scene::{SceneError, SceneResult};
use crate::texture::Texture;

/// Bump-mapped BSDF.
#[derive(Debug, Clone, PartialEq)]
pub struct BumpMap {
    /// The height.
    pub height: Texture,
    /// Multiplies the height.
    pub scale: f64,
    /// The BSDF whose frame is perturbed.
    pub nested: Arc<Bsdf>,
    /// Mirror normals that face away from the viewer.
    pub flip_invalid_normals: bool,
    /// Estévez et al.'s shadowing term.
    pub use_shadowing_function: bool,
}

impl BumpMap {
    /// The perturbed frame at `at` seen from `wo` (local).
    fn frame(&self, at: &ShadingPoint, wo: Vec3) -> Frame {
        let [gu, gv] = self.height.eval_grad(at.uv);
        let dpdu = Vec3::new(at.dpdu.x, at.dpdu.y, self.scale * gu);
        let dpdv = Vec3::new(at.dpdv.x, at.dpdv.y, self.scale * gv);
        let mut n = dpdu.cross(dpdv).normalize();
        if at.ng.dot(n) < 0.0 {
            n = -n;
        }
        if self.flip_invalid_normals {
            n = flip_invalid(n, wo);
        }
        frame_around(n, at.dpdu)
    }

    fn perturbed(&self, at: &ShadingPoint, wo: Vec3) -> Perturbed<'_> {
        Perturbed {
            bsdf: &self.nested,
            f: self.frame(at, wo),
            shadowing: self.use_shadowing_function,
        }
    }
}

impl BsdfPlugin for BumpMap {
    const NAME: &'static str = "bumpmap";

    fn from_props<'a>(l: &mut Loader<'a>, p: &mut Props<'a>) -> SceneResult<Self> {
        let textures = p.objects(&["texture"]);
        let height = match textures.as_slice() {
            [t] => l.texture_node(t)?,
            _ => {
                return Err(SceneError::at(
                    &p.node().loc,
                    format!("bumpmap needs exactly one nested texture, got {}", textures.len()),
                )
                .hint("nest the height texture, e.g. <texture type=\"bitmap\">...</texture>"))
            }
        };
        Ok(Self {
            height,
            scale: p.float("scale", 1.0)?,
            nested: single_nested(l, p, Self::NAME)?,
            flip_invalid_normals: p.bool("flip_invalid_normals", true)?,
            use_shadowing_function: p.bool("use_shadowing_function", true)?,
        })
    }

    super::perturb::perturbed_bsdf_methods!();
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bitmap::{Bitmap, FilterType, WrapMode};
    use crate::bsdf::Diffuse;
    use crate::math::Transform;

    /// A height ramp h(u, v) = k·u on a 4×4 image (bilinear, clamped).
    fn ramp(k: f64) -> Texture {
        let data = (0..16)
            .map(|i| Color::splat(k * ((i % 4) as f64 + 0.5) / 4.0))
            .collect();
        Texture::Bitmap(Box::new(Bitmap::new(
            4,
            4,
            data,
            FilterType::Bilinear,
            WrapMode::Clamp,
            Transform::IDENTITY,
        )))
    }

    #[test]
    fn a_height_ramp_tilts_the_normal_against_its_slope() {
        let k = 0.7;
        let g = ramp(k).eval_grad([0.5, 0.5]);
        assert!((g[0] - k).abs() < 1e-9 && g[1].abs() < 1e-12, "{g:?}");
        let b = BumpMap {
            height: ramp(k),
            scale: 1.0,
            nested: Arc::new(Bsdf::Diffuse(Diffuse {
                reflectance: Texture::Constant(Color::splat(1.0)),
            })),
            flip_invalid_normals: true,
            use_shadowing_function: false,
        };
        let at = ShadingPoint::flat([0.5, 0.5]);
        let wo = Vec3::new(0.0, 0.0, 1.0);
        // The displaced surface p = (u, v, k u) has normal (−k, 0, 1)/√(1+k²).
        let n = Vec3::new(-k, 0.0, 1.0).normalize();
        let f = b.frame(&at, wo);
        assert!((f.n - n).length() < 1e-9, "{:?}", f.n);
        let wi = Vec3::new(-0.6, 0.0, 0.8);
        let want = wi.dot(n) / std::f64::consts::PI;
        assert!((b.eval(&at, wo, wi).r - want).abs() < 1e-9);
        // Twice the scale: twice the slope.
        let b2 = BumpMap { scale: 2.0, ..b };
        let n2 = Vec3::new(-2.0 * k, 0.0, 1.0).normalize();
        assert!((b2.frame(&at, wo).n - n2).length() < 1e-9);
    }
}
