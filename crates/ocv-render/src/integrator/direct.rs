//! `direct`: direct illumination with Mitsuba 3's semantics (src/integrators/direct.cpp).
//!
//! | parameter | type | default |
//! |---|---|---|
//! | `emitter_samples` | integer | 1 (or `shading_samples`) |
//! | `bsdf_samples` | integer | 1 (or `shading_samples`) |
//! | `shading_samples` | integer | sets both |
//! | `hide_emitters` | boolean: camera rays pass through area emitters and see no environment (Mitsuba ≥ 3.6) | false |
//!
//! At the first hit: `emitter_samples` emitter samples (one emitter chosen per sample,
//! uniformly or stratified by emitter, see [`EmitterChoice`]; visibility tested) and
//! `bsdf_samples` BSDF samples, combined with the power heuristic (β = 2) on densities
//! scaled by the sample fractions, each weighted by 1/count; non-finite weights become 0.
//! Camera rays that hit an emitter add its radiance.
//!
//! ```xml
//! <integrator type="direct"><integer name="emitter_samples" value="4"/></integrator>
//! ```

use super::emitter_sampling::{
    emitter_pdf, power_heuristic, sample_emitter, trace_emission, EmitterChoice,
};
use super::IntegratorPlugin;
use crate::math::{Color, Ray};
use crate::sampler::PixelSampler;
use crate::scene::props::Props;
use crate::scene::{Scene, SceneResult};

/// Settings of `direct`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DirectSettings {
    /// Emitter samples per hit.
    pub emitter_samples: u32,
    /// BSDF samples per hit.
    pub bsdf_samples: u32,
    /// Do not show emitters seen directly by the camera.
    pub hide_emitters: bool,
}

impl IntegratorPlugin for DirectSettings {
    const NAME: &'static str = "direct";

    fn shading_samples(&self) -> u32 {
        self.emitter_samples + self.bsdf_samples
    }

    fn from_props(p: &mut Props<'_>) -> SceneResult<Self> {
        let shading = p.int("shading_samples", 1, 0, 1 << 16)? as u32;
        Ok(Self {
            emitter_samples: p.int("emitter_samples", i64::from(shading), 0, 1 << 16)? as u32,
            bsdf_samples: p.int("bsdf_samples", i64::from(shading), 0, 1 << 16)? as u32,
            hide_emitters: p.bool("hide_emitters", false)?,
        })
    }

    #[inline]
    fn li(&self, scene: &Scene, ray: &Ray, sampler: &mut PixelSampler, _aov: &mut [f64]) -> Color {
        li(self, scene, ray, sampler)
    }
}

impl Default for DirectSettings {
    fn default() -> Self {
        Self {
            emitter_samples: 1,
            bsdf_samples: 1,
            hide_emitters: false,
        }
    }
}

/// Radiance along `ray`.
pub fn li(s: &DirectSettings, scene: &Scene, ray: &Ray, sampler: &mut PixelSampler) -> Color {
    let (si, mut result) = match super::camera_hit(scene, ray, s.hide_emitters) {
        Ok(hit) => hit,
        Err(background) => return background,
    };
    let info = &scene.shapes[si.shape];
    let total = f64::from(s.emitter_samples + s.bsdf_samples);
    if total == 0.0 {
        return result;
    }
    let (frac_bsdf, frac_lum) = (
        f64::from(s.bsdf_samples) / total,
        f64::from(s.emitter_samples) / total,
    );
    let bsdf = &scene.bsdfs[info.bsdf];
    let at = si.shading_point();
    let wo = si.frame.to_local(-ray.d);

    let choice = EmitterChoice::new(scene.emitters.len(), sampler.strata());
    if !scene.emitters.is_empty() {
        for _ in 0..s.emitter_samples {
            let u = sampler.next_2d();
            let Some(lit) = sample_emitter(scene, &choice, &si, u, (bsdf, &at, wo)) else {
                continue;
            };
            let es = &lit.es;
            let mis = if es.delta {
                1.0
            } else {
                power_heuristic(es.pdf * frac_lum, lit.bsdf_pdf * frac_bsdf)
            };
            result += lit.f * es.value * (mis / f64::from(s.emitter_samples));
        }
    }

    for _ in 0..s.bsdf_samples {
        let u1 = sampler.next_1d();
        let u2 = sampler.next_2d();
        let Some(bs) = bsdf.sample(&at, wo, u1, u2) else {
            continue;
        };
        let d = si.frame.to_world(bs.wi);
        let Some((emitter, le, hit)) =
            trace_emission(scene, &Scene::spawn_ray(si.sp.p, si.sp.ng, d))
        else {
            continue;
        };
        let emitter_pdf = if bs.delta {
            0.0
        } else {
            emitter_pdf(scene, &choice, si.sp.p, d, emitter, hit.as_ref())
        };
        let mis = power_heuristic(bs.pdf * frac_bsdf, emitter_pdf * frac_lum);
        result += bs.weight * le * (mis / f64::from(s.bsdf_samples));
    }
    result
}
