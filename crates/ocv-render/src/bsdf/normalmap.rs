//! `normalmap`: perturbs the shading normal of a nested BSDF by a normal map (Mitsuba 3's
//! `normalmap`).
//!
//! | parameter | type | default |
//! |---|---|---|
//! | `normalmap` | texture (usually a `bitmap` with `raw` = true) | required |
//! | (nested) | one BSDF | required |
//! | `flip_invalid_normals` | boolean | true |
//! | `use_shadowing_function` | boolean | true |
//!
//! The texture's RGB at the hit encodes the normal in the local shading frame
//! (x along `dp/du`, z the shading normal) as `(x + 1) / 2`, so (0.5, 0.5, 1) changes
//! nothing. With `flip_invalid_normals` a normal facing away from the viewer has its
//! tangential part mirrored; with `use_shadowing_function` Estévez et al.'s term smooths the
//! terminator; a light direction on different sides of the two frames gives zero
//! ([`super::perturb`]).
//!
//! ```xml
//! <bsdf type="normalmap">
//!     <texture name="normalmap" type="bitmap">
//!         <boolean name="raw" value="true"/>
//!         <string name="filename" value="textures/normalmap.png"/>
//!     </texture>
//!     <bsdf type="roughplastic"/>
//! </bsdf>
//! ```

use std::sync::Arc;

use super::perturb::{flip_invalid, frame_around, Perturbed};
use super::{Bsdf, BsdfPlugin, BsdfSample, ShadingPoint};
use crate::math::{Color, Frame, Vec3};
use crate::scene::load::Loader;
use crate::scene::props::Props;
use crate::scene::{SceneError, SceneResult};
use crate::texture::Texture;

/// Normal-mapped BSDF.
#[derive(Debug, Clone, PartialEq)]
pub struct NormalMap {
    /// The normals, encoded as `(n + 1) / 2`.
    pub normalmap: Texture,
    /// The BSDF whose frame is perturbed.
    pub nested: Arc<Bsdf>,
    /// Mirror normals that face away from the viewer.
    pub flip_invalid_normals: bool,
    /// Estévez et al.'s shadowing term.
    pub use_shadowing_function: bool,
}

/// The one nested BSDF of a bump or normal map.
pub(super) fn single_nested<'a>(
    l: &mut Loader<'a>,
    p: &mut Props<'a>,
    plugin: &str,
) -> SceneResult<Arc<Bsdf>> {
    let children = p.objects(&["bsdf"]);
    match children.as_slice() {
        [c] => l.nested_bsdf(c),
        _ => Err(SceneError::at(
            &p.node().loc,
            format!("{plugin} needs exactly one nested BSDF, got {}", children.len()),
        )
        .hint(format!("nest the BSDF whose shading normal the {plugin} perturbs"))),
    }
}

impl NormalMap {
    /// The perturbed frame at `at` seen from `wo` (local).
    fn frame(&self, at: &ShadingPoint, wo: Vec3) -> Frame {
        let c = self.normalmap.eval(at.uv);
        let mut n = Vec3::new(2.0 * c.r - 1.0, 2.0 * c.g - 1.0, 2.0 * c.b - 1.0);
        if self.flip_invalid_normals {
            n = flip_invalid(n, wo);
        }
        frame_around(n, Vec3::new(1.0, 0.0, 0.0))
    }

    fn perturbed(&self, at: &ShadingPoint, wo: Vec3) -> Perturbed<'_> {
        Perturbed {
            bsdf: &self.nested,
            f: self.frame(at, wo),
            shadowing: self.use_shadowing_function,
        }
    }
}

impl BsdfPlugin for NormalMap {
    const NAME: &'static str = "normalmap";

    fn from_props<'a>(l: &mut Loader<'a>, p: &mut Props<'a>) -> SceneResult<Self> {
        if !p.has("normalmap") {
            return Err(SceneError::at(
                &p.node().loc,
                "normalmap needs a \"normalmap\" texture",
            )
            .hint("<texture name=\"normalmap\" type=\"bitmap\"><boolean name=\"raw\" value=\"true\"/><string name=\"filename\" value=\"...\"/></texture>"));
        }
        let normalmap = l.texture(p, "normalmap", Color::ZERO)?;
        Ok(Self {
            normalmap,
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
    use crate::bsdf::Diffuse;

    fn diffuse_under(c: Color) -> NormalMap {
        NormalMap {
            normalmap: Texture::Constant(c),
            nested: Arc::new(Bsdf::Diffuse(Diffuse {
                reflectance: Texture::Constant(Color::splat(0.5)),
            })),
            flip_invalid_normals: true,
            use_shadowing_function: false,
        }
    }

    #[test]
    fn a_flat_map_changes_nothing() {
        let m = diffuse_under(Color::new(0.5, 0.5, 1.0));
        let at = ShadingPoint::flat([0.3, 0.7]);
        let wo = Vec3::new(0.3, -0.2, 0.9).normalize();
        let wi = Vec3::new(-0.5, 0.1, 0.6).normalize();
        let got = m.eval(&at, wo, wi);
        let want = m.nested.eval(&at, wo, wi);
        assert!((got - want).to_array().iter().all(|d| d.abs() < 1e-12), "{got:?} vs {want:?}");
    }

    #[test]
    fn a_tilted_normal_tilts_the_lambertian_cosine() {
        // n = (sin 30°, 0, cos 30°): a diffuse BSDF's cosine is taken about it.
        let n = Vec3::new(0.5, 0.0, 0.75f64.sqrt());
        let m = diffuse_under(Color::new((n.x + 1.0) / 2.0, 0.5, (n.z + 1.0) / 2.0));
        let at = ShadingPoint::flat([0.0, 0.0]);
        let wo = Vec3::new(0.0, 0.0, 1.0);
        let wi = Vec3::new(0.6, 0.0, 0.8);
        let got = m.eval(&at, wo, wi).r;
        let want = 0.5 / std::f64::consts::PI * wi.dot(n);
        assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        // Below the perturbed horizon: zero, and never drawn.
        let grazing = Vec3::new(-0.9, 0.0, 0.1f64.sqrt() * 0.5).normalize();
        assert!(grazing.dot(n) < 0.0);
        assert_eq!(m.eval(&at, wo, grazing), Color::ZERO);
    }

    #[test]
    fn a_degenerate_normal_falls_back_to_the_surface() {
        let m = diffuse_under(Color::splat(0.5));
        let at = ShadingPoint::flat([0.0, 0.0]);
        let wo = Vec3::new(0.0, 0.0, 1.0);
        let v = m.eval(&at, wo, Vec3::new(0.0, 0.6, 0.8));
        assert!(v.is_finite() && (v.r - 0.4 / std::f64::consts::PI).abs() < 1e-12);
    }
}
