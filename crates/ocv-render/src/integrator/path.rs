//! `path`: unidirectional path tracing with Mitsuba 3's semantics
//! (src/integrators/path.cpp): the ground truth for global illumination here.
//!
//! | parameter | type | default |
//! |---|---|---|
//! | `max_depth` | integer: longest path, in vertices; −1 = unbounded, 1 = emitters seen directly only, 2 = direct lighting | −1 |
//! | `rr_depth` | integer: depth from which Russian roulette may end a path | 5 |
//! | `hide_emitters` | boolean: camera rays pass through area emitters and see no environment (Mitsuba ≥ 3.6) | false |
//!
//! At every vertex with a non-Dirac BSDF: one emitter sample (an emitter chosen
//! uniformly, visibility tested), weighted by the power heuristic against the BSDF's
//! density (point lights weight 1); then one BSDF sample, which continues the path and
//! whose hit on an emitter is weighted by the power heuristic against the emitter density
//! from the previous vertex (weight 1 after a Dirac lobe). From depth `rr_depth` on, a
//! path continues with probability min(max channel of the throughput, 0.95), dividing
//! the throughput by it (Mitsuba also multiplies the throughput by η² there, which
//! changes the variance behind refractive interfaces, not the expectation; `ocv`'s BSDF
//! samples do not report η, so it does not). A path ends at `max_depth` vertices, when it leaves the scene (the
//! environment is added, if any) or when a BSDF draw fails.
//!
//! Random numbers per vertex: 2 (emitter sample; only at non-Dirac BSDFs), 3 (BSDF
//! sample), 1 (Russian roulette, drawn at every vertex).
//!
//! ```xml
//! <integrator type="path"><integer name="max_depth" value="8"/></integrator>
//! ```

use super::emitter_sampling::{emitter_pdf, power_heuristic, sample_emitter, trace, EmitterChoice};
use super::IntegratorPlugin;
use crate::math::{Color, Ray, Vec3};
use crate::sampler::PixelSampler;
use crate::scene::props::Props;
use crate::scene::{Interaction, Scene, SceneResult};

/// Settings of `path`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PathSettings {
    /// Longest path in vertices (`None`: unbounded, Mitsuba's −1).
    pub max_depth: Option<u32>,
    /// Depth from which Russian roulette applies.
    pub rr_depth: u32,
    /// Do not show emitters seen directly by the camera.
    pub hide_emitters: bool,
}

impl Default for PathSettings {
    fn default() -> Self {
        Self {
            max_depth: None,
            rr_depth: 5,
            hide_emitters: false,
        }
    }
}

/// Reads Mitsuba's `max_depth` (−1 = unbounded) and `rr_depth`.
pub(crate) fn depth_props(p: &mut Props<'_>, default_max: i64) -> SceneResult<(Option<u32>, u32)> {
    let max_depth = p.int("max_depth", default_max, -1, 1 << 20)?;
    let rr_depth = p.int("rr_depth", 5, 1, 1 << 20)? as u32;
    Ok((u32::try_from(max_depth).ok(), rr_depth))
}

/// True when a vertex at `depth` (0: the camera ray's hit) may not continue the path.
#[inline]
pub(crate) fn last_vertex(max_depth: Option<u32>, depth: u32) -> bool {
    max_depth.is_some_and(|m| depth + 1 >= m)
}

/// Mitsuba's Russian roulette after the vertex at `depth` − 1 has scattered: from
/// `rr_depth` on, continue with probability min(max channel of `throughput`, 0.95),
/// reading `u`; the factor to divide the throughput by, or `None` to end the path (also
/// when the throughput is black).
#[inline]
pub(crate) fn russian_roulette(
    throughput: Color,
    depth: u32,
    rr_depth: u32,
    u: f64,
) -> Option<f64> {
    let t = throughput.max_component();
    if !(t > 0.0) {
        return None;
    }
    if depth < rr_depth {
        return Some(1.0);
    }
    let q = t.min(0.95);
    (u < q).then_some(q)
}

/// Moves a path to the next vertex after the sample towards `d` (unit, world) reached
/// `hit`: the new vertex and the direction back along the ray, with the depth counted and
/// Russian roulette applied to `throughput` (one number of `sampler`); `None` when the path
/// leaves the scene or ends.
#[inline]
pub(crate) fn advance(
    hit: Option<Interaction>,
    d: Vec3,
    throughput: &mut Color,
    depth: &mut u32,
    rr_depth: u32,
    sampler: &mut PixelSampler,
) -> Option<(Interaction, Vec3)> {
    let next = hit?;
    *depth += 1;
    let q = russian_roulette(*throughput, *depth, rr_depth, sampler.next_1d())?;
    *throughput /= q;
    Some((next, -d))
}

impl IntegratorPlugin for PathSettings {
    const NAME: &'static str = "path";

    fn shading_samples(&self) -> u32 {
        2
    }

    fn from_props(p: &mut Props<'_>) -> SceneResult<Self> {
        let (max_depth, rr_depth) = depth_props(p, -1)?;
        Ok(Self {
            max_depth,
            rr_depth,
            hide_emitters: p.bool("hide_emitters", false)?,
        })
    }

    #[inline]
    fn li(&self, scene: &Scene, ray: &Ray, sampler: &mut PixelSampler, _aov: &mut [f64]) -> Color {
        li(self, scene, ray, sampler)
    }
}

/// Radiance along `ray`.
pub fn li(s: &PathSettings, scene: &Scene, ray: &Ray, sampler: &mut PixelSampler) -> Color {
    if s.max_depth == Some(0) {
        return Color::ZERO;
    }
    let (mut si, mut result) = match super::camera_hit(scene, ray, s.hide_emitters) {
        Ok(hit) => hit,
        Err(background) => return background,
    };
    let mut wo_world = -ray.d;
    let mut throughput = Color::splat(1.0);
    let mut depth = 0;
    let choice = EmitterChoice::new(scene.emitters.len(), sampler.strata());
    while !last_vertex(s.max_depth, depth) {
        let bsdf = &scene.bsdfs[scene.shapes[si.shape].bsdf];
        let at = si.shading_point();
        let wo = si.frame.to_local(wo_world);

        if !bsdf.is_delta() {
            let u = sampler.next_2d();
            if let Some(lit) = sample_emitter(scene, &choice, &si, u, (bsdf, &at, wo)) {
                result += throughput * lit.contribution();
            }
        }

        let u1 = sampler.next_1d();
        let u2 = sampler.next_2d();
        let Some(bs) = bsdf.sample(&at, wo, u1, u2) else {
            break;
        };
        throughput *= bs.weight;
        let d = si.frame.to_world(bs.wi);
        let reached = trace(scene, &Scene::spawn_ray(si.sp.p, si.sp.ng, d));
        if let Some((e, le)) = reached.emission {
            let mis = if bs.delta {
                1.0
            } else {
                power_heuristic(
                    bs.pdf,
                    emitter_pdf(
                        scene,
                        &choice,
                        si.sp.p,
                        d,
                        e,
                        reached.hit.as_ref().map(|h| h.sp.normals()).as_ref(),
                    ),
                )
            };
            result += throughput * le * mis;
        }
        match advance(
            reached.hit,
            d,
            &mut throughput,
            &mut depth,
            s.rr_depth,
            sampler,
        ) {
            Some((next, back)) => (si, wo_world) = (next, back),
            None => break,
        }
    }
    result
}
