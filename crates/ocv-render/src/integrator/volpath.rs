//! `volpath`: Mitsuba 3's volumetric path tracer (src/integrators/volpath.cpp) on scenes
//! without participating media: `path` whose shadow rays cross *null* surfaces (a mask's
//! holes, a thin sheet's transmission) instead of stopping there.
//!
//! | parameter | type | default |
//! |---|---|---|
//! | `max_depth` | integer: longest path, in scattering vertices; −1 = unbounded, 1 = emitters seen directly only, 2 = direct lighting | −1 |
//! | `rr_depth` | integer: depth after which Russian roulette may end a path | 5 |
//! | `hide_emitters` | boolean: camera rays pass through area emitters and see no environment | false |
//!
//! It differs from `path` where a surface has a null lobe ([`Bsdf::has_null_lobe`]:
//! `mask`, `thindielectric`, and `twosided`/`blendbsdf` over them):
//! - an emitter sample's shadow ray is multiplied by the null transmission of every
//!   surface it crosses (`1 − opacity` for a mask over an opaque BSDF, `(1 − R′)` times the
//!   transmittance tint for a thin sheet, [`Scene::transmittance`]) and stops only at a
//!   surface without one, so light reaches a point through masks and windows by emitter
//!   sampling too;
//! - a BSDF sample of a null lobe is not a bounce: the depth is not counted, and an emitter
//!   reached beyond it is weighted against the emitter density from the last real vertex
//!   (full weight if that was a camera ray or a Dirac lobe), so both strategies see the same
//!   light and combine with the power heuristic;
//! - Russian roulette is applied before every intersection once more than `rr_depth` real
//!   vertices have scattered, continuing with probability min(max channel of the
//!   throughput, 0.95).
//!
//! On a scene without null surfaces it computes the same image as `path` (its Russian
//! roulette starts one vertex later). Like `path`, it does not carry Mitsuba's η² factor in
//! the roulette (that changes variance, not the expectation). Participating media are not
//! supported: a scene with a `<medium>` is refused when it loads.
//!
//! Random numbers per intersection: 1 (Russian roulette, only once it applies), 2 (emitter
//! sample; at non-Dirac BSDFs), 3 (BSDF sample).
//!
//! ```xml
//! <integrator type="volpath"><integer name="max_depth" value="8"/></integrator>
//! ```

use super::emitter_sampling::{
    emitter_pdf, power_heuristic, sample_emitter_through, EmitterChoice,
};
use super::path::{depth_props, last_vertex};
use super::IntegratorPlugin;
#[cfg(doc)]
use crate::bsdf::Bsdf;
use crate::math::{Color, Ray};
use crate::sampler::PixelSampler;
use crate::scene::props::Props;
use crate::scene::{Scene, SceneResult};

/// Settings of `volpath`.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct VolpathSettings {
    /// Longest path in scattering vertices (`None`: unbounded, Mitsuba's −1).
    pub max_depth: Option<u32>,
    /// Russian roulette applies once more than this many vertices have scattered.
    pub rr_depth: u32,
    /// Do not show emitters seen directly by the camera.
    pub hide_emitters: bool,
    /// Per BSDF of the prepared scene: whether it has a null lobe; empty when none has
    /// (shadow rays are then plain occlusion tests).
    pub null_bsdfs: Vec<bool>,
}

impl IntegratorPlugin for VolpathSettings {
    const NAME: &'static str = "volpath";

    fn shading_samples(&self) -> u32 {
        2
    }

    fn from_props(p: &mut Props<'_>) -> SceneResult<Self> {
        let (max_depth, rr_depth) = depth_props(p, -1)?;
        Ok(Self {
            max_depth,
            rr_depth,
            hide_emitters: p.bool("hide_emitters", false)?,
            null_bsdfs: Vec::new(),
        })
    }

    fn prepare(&mut self, scene: &Scene) -> Result<(), String> {
        self.null_bsdfs = scene.bsdfs.iter().map(|b| b.has_null_lobe()).collect();
        if !self.null_bsdfs.contains(&true) {
            self.null_bsdfs.clear();
        }
        Ok(())
    }

    #[inline]
    fn li(&self, scene: &Scene, ray: &Ray, sampler: &mut PixelSampler, _aov: &mut [f64]) -> Color {
        li(self, scene, ray, sampler)
    }
}

/// Radiance along `ray`.
pub fn li(s: &VolpathSettings, scene: &Scene, ray: &Ray, sampler: &mut PixelSampler) -> Color {
    let mut result = Color::ZERO;
    let mut throughput = Color::ONE;
    let mut ray = *ray;
    // Scattering vertices so far (null crossings do not count).
    let mut depth: u32 = 0;
    let choice = EmitterChoice::new(scene.emitters.len(), sampler.strata());
    // Every vertex since the camera was Dirac or null: emitters reached count fully.
    let mut specular_chain = !s.hide_emitters;
    // The last real scattering vertex and the density of its BSDF sample.
    let mut last_p = ray.o;
    let mut last_pdf = 1.0;
    loop {
        if throughput.is_black() {
            break;
        }
        if depth > s.rr_depth {
            let q = throughput.max_component().min(0.95);
            if !(sampler.next_1d() < q) {
                break;
            }
            throughput /= q;
        }
        if s.max_depth.is_some_and(|m| depth >= m) {
            break;
        }
        let mut hit = scene.intersect(&ray);
        let hidden = s.hide_emitters && depth == 0;
        if hidden {
            hit = hit.and_then(|h| super::skip_area_emitters(scene, h, ray.d));
        }
        let emitter = match &hit {
            Some(h) => scene.shapes[h.shape].emitter,
            None => scene.environment,
        };
        if let Some(e) = emitter.filter(|_| !hidden) {
            let q = hit.as_ref().map(|h| h.sp.normals());
            let le = scene.emitters[e].eval(q.as_ref().map(|q| &q.ns), ray.d);
            if !le.is_black() {
                let mis = if depth == 0 || specular_chain {
                    1.0
                } else {
                    power_heuristic(
                        last_pdf,
                        emitter_pdf(scene, &choice, last_p, ray.d, e, q.as_ref()),
                    )
                };
                result += throughput * le * mis;
            }
        }
        let Some(si) = hit else {
            break;
        };
        let bsdf = &scene.bsdfs[scene.shapes[si.shape].bsdf];
        let at = si.shading_point();
        let wo = si.frame.to_local(-ray.d);

        if !bsdf.is_delta() && !last_vertex(s.max_depth, depth) {
            let u = sampler.next_2d();
            let lit = sample_emitter_through(scene, &choice, &si, u, (bsdf, &at, wo), |ds| {
                scene.transmittance(si.sp.p, si.sp.ng, ds, &s.null_bsdfs)
            });
            if let Some(lit) = lit {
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
        ray = Scene::spawn_ray(si.sp.p, si.sp.ng, d);
        if !bs.null {
            depth += 1;
            last_p = si.sp.p;
            last_pdf = bs.pdf;
            specular_chain = bs.delta;
        }
    }
    result
}
