//! Mitsuba 3's light sampling for `direct` and `path`: one emitter chosen uniformly per
//! emitter sample (`Scene::sample_emitter_direction`), its density including the choice
//! (`Scene::pdf_emitter_direction`), the emitter a BSDF-sampled ray reaches, and the power
//! heuristic that combines the two. (`dms` samples lights as mixture components instead,
//! see [`super::lights`].)

use crate::bsdf::{Bsdf, ShadingPoint};
use crate::emitter::DirectionSample;
use crate::math::{Color, Ray, Vec3};
use crate::scene::{Interaction, Scene};

/// The power heuristic (β = 2) of density `a` against `b`; non-finite weights become 0,
/// as in Mitsuba's `mis_weight`.
#[inline]
pub fn power_heuristic(a: f64, b: f64) -> f64 {
    let w = a * a / (a * a + b * b);
    if w.is_finite() {
        w
    } else {
        0.0
    }
}

/// An unoccluded emitter sample.
#[derive(Debug, Clone, Copy)]
pub struct EmitterSample {
    /// Unit direction towards the emitter (world).
    pub d: Vec3,
    /// Incident radiance divided by the density, the emitter's choice included.
    pub value: Color,
    /// Solid-angle density, the emitter's choice included (meaningless when `delta`).
    pub pdf: f64,
    /// A point light (no density to combine).
    pub delta: bool,
}

/// One emitter sample from the shading point `si`: an emitter chosen uniformly by `u[0]`
/// (the rescaled `u[0]` and `u[1]` then place the point on it, as Mitsuba reuses the one
/// 2-D sample), visibility tested. `None` when the scene has no emitter, the draw fails or
/// the emitter is occluded.
pub fn sample_emitter(scene: &Scene, si: &Interaction, u: [f64; 2]) -> Option<EmitterSample> {
    sample_emitter_through(scene, si, u, |ds| {
        if scene.unoccluded(si.sp.p, si.sp.ng, ds) {
            Color::ONE
        } else {
            Color::ZERO
        }
    })
}

/// [`sample_emitter`] with the visibility test replaced by `transmittance`, the fraction
/// of the sampled light that reaches `si` (e.g. [`Scene::transmittance`] through null
/// surfaces, for `volpath`); `None` also when that is black.
pub fn sample_emitter_through(
    scene: &Scene,
    si: &Interaction,
    mut u: [f64; 2],
    transmittance: impl FnOnce(&DirectionSample) -> Color,
) -> Option<EmitterSample> {
    let n = scene.emitters.len();
    if n == 0 {
        return None;
    }
    let idx = ((u[0] * n as f64) as usize).min(n - 1);
    u[0] = (u[0] * n as f64 - idx as f64).clamp(0.0, 1.0 - f64::EPSILON);
    let ds = scene.emitters[idx].sample_direction(&scene.geometry, si.sp.p, u)?;
    if ds.weight.is_black() {
        return None;
    }
    let tr = transmittance(&ds);
    if tr.is_black() {
        return None;
    }
    let select = 1.0 / n as f64;
    Some(EmitterSample {
        d: ds.d,
        value: ds.weight * tr / select,
        pdf: ds.pdf * select,
        delta: ds.delta,
    })
}

/// The contribution of emitter sample `es` at the vertex `si` seen from `wo` (local) with
/// BSDF `bsdf` at `at`: `f · value`, weighted by the power heuristic against the BSDF's
/// density (weight 1 for a point light). What `path` and `volpath` add per vertex.
#[inline]
pub fn emitter_contribution(
    bsdf: &Bsdf,
    at: &ShadingPoint,
    si: &Interaction,
    wo: Vec3,
    es: &EmitterSample,
) -> Color {
    let wi = si.frame.to_local(es.d);
    let (f, mis) = if es.delta {
        (bsdf.eval(at, wo, wi), 1.0)
    } else {
        let (f, pdf) = bsdf.eval_pdf(at, wo, wi);
        (f, power_heuristic(es.pdf, pdf))
    };
    if f.is_black() {
        return Color::ZERO;
    }
    f * es.value * mis
}

/// What a ray leaving a surface sees first: the next surface (if any) and the radiance
/// emitted towards the ray's origin there (an area light seen from its front, or the
/// environment when the ray leaves the scene), with the emitter's index.
pub struct RayHit {
    /// The next surface, `None` when the ray leaves the scene.
    pub hit: Option<Interaction>,
    /// The emitter reached and its radiance along the ray (`None`: no emitter, or black).
    pub emission: Option<(usize, Color)>,
}

/// Traces `ray` and reports what it reaches ([`RayHit`]).
pub fn trace(scene: &Scene, ray: &Ray) -> RayHit {
    let hit = scene.intersect(ray);
    let emission = emitter_reached(scene, hit.as_ref().map(|h| h.shape))
        .and_then(|e| radiance(scene, e, hit.as_ref(), ray.d));
    RayHit { hit, emission }
}

/// The emitter a ray meets on shape `shape`, or on leaving the scene (`None`).
#[inline]
fn emitter_reached(scene: &Scene, shape: Option<usize>) -> Option<usize> {
    match shape {
        Some(s) => scene.shapes[s].emitter,
        None => scene.environment,
    }
}

/// The radiance emitter `e` sends along `d` from the hit `si` (`None`: the environment),
/// with `e`; `None` where it is black.
#[inline]
fn radiance(scene: &Scene, e: usize, si: Option<&Interaction>, d: Vec3) -> Option<(usize, Color)> {
    let le = scene.emitters[e].eval(si.map(|h| &h.sp), d);
    (!le.is_black()).then_some((e, le))
}

/// What `ray` reaches when only its emission matters: the emitter, its radiance along the
/// ray and the hit on it (`None` for the environment); `None` when no emitter is reached
/// or its radiance is black. The same as [`trace`], but the surface of a hit is computed
/// only when the shape emits, which saves that work on every other hit.
pub fn trace_emission(scene: &Scene, ray: &Ray) -> Option<(usize, Color, Option<Interaction>)> {
    let hit = scene.accel.intersect(&scene.geometry, ray);
    let e = emitter_reached(scene, hit.map(|h| h.shape as usize))?;
    let si = hit.map(|h| scene.interaction(ray, &h));
    radiance(scene, e, si.as_ref(), ray.d).map(|(e, le)| (e, le, si))
}

/// Mitsuba's `pdf_emitter_direction`: the density with which [`sample_emitter`] from `p`
/// produces direction `d` reaching emitter `e` (at `q` on an area light; `None` for the
/// environment), the uniform choice of the emitter included.
pub fn emitter_pdf(scene: &Scene, p: Vec3, d: Vec3, e: usize, q: Option<&Interaction>) -> f64 {
    scene.emitters[e].pdf_direction(&scene.geometry, p, d, q.map(|h| &h.sp))
        / scene.emitters.len() as f64
}
