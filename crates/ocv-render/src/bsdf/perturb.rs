//! A nested BSDF seen through a perturbed shading frame: what `normalmap` and `bumpmap`
//! share (Mitsuba 3's `normalmap.cpp` / `bumpmap.cpp`).
//!
//! The plugin gives a frame relative to the surface's shading frame (its `n` is the
//! perturbed normal in local coordinates). Directions are rotated into it and handed to the
//! nested BSDF; a direction whose side of the surface differs between the two frames gives
//! zero (`cos θ · cos θ' > 0`, as Mitsuba), and with `use_shadowing_function` the value is
//! scaled by the microfacet shadowing term of Estévez et al. 2019 (Mitsuba's
//! `eval_shadow_terminator`), which smooths the shading terminator. A rotation keeps solid
//! angles, so densities are the nested BSDF's.

use super::{Bsdf, BsdfSample, ShadingPoint};
use crate::math::{Color, Frame, Vec3};

/// The shading point as the nested BSDF sees it: its geometry in the perturbed frame.
fn nested_point(f: &Frame, at: &ShadingPoint) -> ShadingPoint {
    ShadingPoint {
        uv: at.uv,
        dpdu: f.to_local(at.dpdu),
        dpdv: f.to_local(at.dpdv),
        ng: f.to_local(at.ng),
    }
}

fn tan2(v: Vec3) -> f64 {
    (1.0 - v.z * v.z).max(0.0) / (v.z * v.z)
}

/// Estévez et al.'s shadowing of a direction `w` (local, unperturbed) by a bump whose normal
/// is `n` (local): `2 / (1 + √(1 + α² tan²θ_w))` with `α² = min(tan²θ_n / 8, 1)`.
pub fn shadow_terminator(n: Vec3, w: Vec3) -> f64 {
    let a2 = (0.125 * tan2(n)).min(1.0);
    let s = 2.0 / (1.0 + (1.0 + a2 * tan2(w)).sqrt());
    if s.is_finite() {
        s
    } else {
        0.0
    }
}

/// The frame around the perturbed local normal `n` with `s` along `dir` projected (the
/// unperturbed frame's x when `dir` is degenerate).
pub fn frame_around(n: Vec3, dir: Vec3) -> Frame {
    let n = n.normalize();
    if !n.is_finite() || n.length_squared() < 0.5 {
        return Frame::from_normal(Vec3::new(0.0, 0.0, 1.0));
    }
    Frame::from_normal_tangent(n, dir)
}

/// `n` with its tangential part mirrored when it faces away from the viewer `wo`
/// (Mitsuba's `flip_invalid_normals`, after Schüssler et al. 2017).
pub fn flip_invalid(n: Vec3, wo: Vec3) -> Vec3 {
    if wo.z * wo.dot(n) <= 0.0 {
        Vec3::new(-n.x, -n.y, n.z)
    } else {
        n
    }
}

/// The `BsdfPlugin` methods of a plugin with a `perturbed(at, wo) -> Perturbed` method and
/// a `nested` BSDF: everything goes through the perturbed frame (`bumpmap`, `normalmap`).
macro_rules! perturbed_bsdf_methods {
    () => {
        fn eval(&self, at: &ShadingPoint, wo: Vec3, wi: Vec3) -> Color {
            self.perturbed(at, wo).eval(at, wo, wi)
        }

        fn pdf(&self, at: &ShadingPoint, wo: Vec3, wi: Vec3) -> f64 {
            self.perturbed(at, wo).pdf(at, wo, wi)
        }

        fn eval_pdf(&self, at: &ShadingPoint, wo: Vec3, wi: Vec3) -> (Color, f64) {
            self.perturbed(at, wo).eval_pdf(at, wo, wi)
        }

        fn sample(&self, at: &ShadingPoint, wo: Vec3, u1: f64, u2: [f64; 2]) -> Option<BsdfSample> {
            self.perturbed(at, wo).sample(at, wo, u1, u2)
        }

        fn delta_lobes(&self, at: &ShadingPoint, wo: Vec3, f: &mut dyn FnMut(Vec3, Color)) {
            self.perturbed(at, wo).delta_lobes(at, wo, f)
        }

        fn is_delta(&self) -> bool {
            self.nested.is_delta()
        }

        fn diffuse_reflectance(&self, at: &ShadingPoint, wo: Vec3) -> Color {
            self.nested.diffuse_reflectance(at, wo)
        }
    };
}
pub(crate) use perturbed_bsdf_methods;

/// A nested BSDF under the perturbed frame `f`.
pub struct Perturbed<'b> {
    /// The nested BSDF.
    pub bsdf: &'b Bsdf,
    /// The perturbed frame, relative to the shading frame.
    pub f: Frame,
    /// Apply the shadowing term.
    pub shadowing: bool,
}

impl Perturbed<'_> {
    fn shadow(&self, wi: Vec3) -> f64 {
        if self.shadowing {
            shadow_terminator(self.f.n, wi)
        } else {
            1.0
        }
    }

    /// `f · |cos θ_wi|` of the nested BSDF, rotated.
    pub fn eval(&self, at: &ShadingPoint, wo: Vec3, wi: Vec3) -> Color {
        let pwi = self.f.to_local(wi);
        if !(wi.z * pwi.z > 0.0) {
            return Color::ZERO;
        }
        let v = self
            .bsdf
            .eval(&nested_point(&self.f, at), self.f.to_local(wo), pwi);
        v * self.shadow(wi)
    }

    /// The nested BSDF's density, rotated.
    pub fn pdf(&self, at: &ShadingPoint, wo: Vec3, wi: Vec3) -> f64 {
        let pwi = self.f.to_local(wi);
        if !(wi.z * pwi.z > 0.0) {
            return 0.0;
        }
        self.bsdf
            .pdf(&nested_point(&self.f, at), self.f.to_local(wo), pwi)
    }

    /// `(eval, pdf)` of the nested BSDF, rotated (one call to the nested BSDF).
    pub fn eval_pdf(&self, at: &ShadingPoint, wo: Vec3, wi: Vec3) -> (Color, f64) {
        let pwi = self.f.to_local(wi);
        if !(wi.z * pwi.z > 0.0) {
            return (Color::ZERO, 0.0);
        }
        let (v, p) = self
            .bsdf
            .eval_pdf(&nested_point(&self.f, at), self.f.to_local(wo), pwi);
        (v * self.shadow(wi), p)
    }

    /// A draw of the nested BSDF, rotated back; a direction on the wrong side fails.
    pub fn sample(&self, at: &ShadingPoint, wo: Vec3, u1: f64, u2: [f64; 2]) -> Option<BsdfSample> {
        let s = self
            .bsdf
            .sample(&nested_point(&self.f, at), self.f.to_local(wo), u1, u2)?;
        let wi = self.f.to_world(s.wi);
        if !(wi.z * s.wi.z > 0.0) {
            return None;
        }
        let weight = s.weight * self.shadow(wi);
        (!weight.is_black()).then_some(BsdfSample { wi, weight, ..s })
    }

    /// The nested BSDF's Dirac lobes, rotated back (those on the wrong side dropped).
    pub fn delta_lobes(&self, at: &ShadingPoint, wo: Vec3, out: &mut dyn FnMut(Vec3, Color)) {
        self.bsdf.delta_lobes(
            &nested_point(&self.f, at),
            self.f.to_local(wo),
            &mut |pwi, w| {
                let wi = self.f.to_world(pwi);
                if wi.z * pwi.z > 0.0 {
                    out(wi, w * self.shadow(wi));
                }
            },
        );
    }
}
