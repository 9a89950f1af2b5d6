//! `irrcache`: irradiance caching (Ward, Rubinstein, Clear 1988, as in pbrt-v1/v2) with
//! the paper's estimators (`PAPER.md` §5, the Box row of Table 1).
//!
//! | parameter | type | default |
//! |---|---|---|
//! | `max_error` | float: Ward's accuracy a; a record serves points where its weight exceeds 1/a (smaller: more records, less interpolation error) | 0.2 |
//! | `min_pixel_spacing` | float: smallest region of influence of a record, in pixels at its distance from the camera | 2.5 |
//! | `max_pixel_spacing` | float: largest region of influence, in pixels | 15 |
//! | `indirect_samples` | integer: cosine-weighted rays per record for the indirect irradiance, stratified m × n with n ≈ πm | 64 |
//! | `overture` | integer: passes filling the cache before the image, every 2^(k−1), …, 2, 1 pixels (at least 1) | 3 |
//! | `gradients` | boolean: interpolate with Ward & Heckbert's rotational and translational gradients | false |
//! | every parameter of `dms` | the source estimate: `estimator` (default `ocv`, the paper's), `spe` (64), `bsdf_weight`, `light_weights`, `lambda`, …, `hide_emitters`, `max_depth` (default −1), `rr_depth` | as `dms` |
//!
//! - A record at a point `x` with normal `n` holds the irradiance `E = E_sources +
//!   E_indirect` (stored as `E / π`, what a white Lambertian surface reflects).
//!   `E_sources` is one `dms` estimate of `spe` samples with a white Lambertian BSDF
//!   standing in for the surface's: the mixture of a cosine component and one component
//!   per light (group), combined by `estimator`. `E_indirect` is `π / N Σ L` over
//!   `indirect_samples` stratified cosine-weighted rays, each `L` the light the surface
//!   it hits reflects towards `x` (its emission is in `E_sources`), path traced with the
//!   `dms` estimate at every vertex (`max_depth`, `rr_depth` as `dms`'s, `x` being depth 0).
//! - A record's R_i is the harmonic mean distance of those rays, clamped so that its
//!   region of influence on its plane, a·R_i, spans between `min_pixel_spacing` and
//!   `max_pixel_spacing` pixels at its distance from the camera.
//! - Interpolation: Ward's weight w_i = 1 / (|x − x_i| / R_i + √(1 − n·n_i)) over the
//!   records with w_i > 1/a that are not in front of `x` (Ward's d_i test); `E(x) = Σ w_i
//!   E_i(x) / Σ w_i`, with `E_i(x) = E_i + (n_i × n)·∇_r + (x − x_i)·∇_t` when
//!   `gradients` is on. Records live in an octree ([`octree`]).
//! - Only the surface a camera ray hits first reads the cache, when its BSDF is
//!   Lambertian on the side seen (`diffuse`, or `twosided` of one); the pixel's value is
//!   its emission plus albedo × E/π. Any other surface (glossy, specular, blends) is
//!   shaded as `dms` with the same settings (the estimate at every vertex, no cache).
//! - Deterministic: before each render (each random stream) the cache is filled in
//!   `overture` passes over the pixel centres, every 2^(k−1) pixels first, then every
//!   2^(k−2), …, 1. A pass looks up every pixel against the cache as the pass found it,
//!   evaluates a record for every miss (in parallel) and adds them in pixel order, so the
//!   records and the image are the same for any thread count. Camera samples that still
//!   miss (points between pixel centres) evaluate a record for themselves, which is not
//!   added to the cache. The cache's statistics (records, lookups, hits, time spent
//!   filling) are printed after a render.
//! - Estimators that learn per pixel (`ocv-pixel`, `mis-adapt`, `ocv-adapt`) are refused:
//!   a record serves many pixels. A record's estimates start an empty pool, so the pooled
//!   ones (`ocv-carry`, …) carry slopes only between the indirect vertices of one record.
//!
//! ```xml
//! <integrator type="irrcache"><string name="estimator" value="ocv"/><integer name="spe" value="18"/></integrator>
//! ```

pub mod octree;
pub mod record;

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, RwLock};
use std::time::Instant;

use rayon::prelude::*;

use super::dms::{pixel_state, radiance_from, shade, DmsSettings, PixelMemory, PixelState, Plan};
use super::emitter_sampling::trace;
use super::path::last_vertex;
use super::IntegratorPlugin;
use crate::bsdf::{Bsdf, Diffuse};
use crate::math::{Color, Frame, Ray, Vec3};
use crate::sampler::{PixelSampler, SamplerSpec};
use crate::scene::props::Props;
use crate::scene::{Interaction, Scene, SceneError, SceneResult};
use crate::texture::Texture;
use octree::Octree;
use record::{Record, Strata};

/// The estimator of an `irrcache` element that names none: the paper's OCV.
pub const DEFAULT_ESTIMATOR: &str = "ocv";

/// Settings of `irrcache`.
#[derive(Debug, Clone, PartialEq)]
pub struct IrrcacheSettings {
    /// The source estimate and the paths of the indirect rays.
    pub dms: DmsSettings,
    /// Ward's accuracy a.
    pub max_error: f64,
    /// Smallest region of influence, in pixels.
    pub min_pixel_spacing: f64,
    /// Largest region of influence, in pixels.
    pub max_pixel_spacing: f64,
    /// Indirect rays per record.
    pub indirect_samples: u32,
    /// Passes filling the cache.
    pub overture: u32,
    /// Interpolate with gradients.
    pub gradients: bool,
    /// The cache of the last render and its counters.
    pub cache: CacheSlot,
}

/// The cache of the latest random stream, and what it did (shared by clones).
#[derive(Clone, Default)]
pub struct CacheSlot(Arc<SlotInner>);

#[derive(Default)]
struct SlotInner {
    /// Read by every camera sample (a read lock), written once per fill.
    cache: RwLock<Option<(u64, Arc<Cache>)>>,
    lookups: AtomicU64,
    hits: AtomicU64,
    fill_nanos: AtomicU64,
    fills: AtomicU64,
}

impl std::fmt::Debug for CacheSlot {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "CacheSlot")
    }
}

/// Slots are the same when they are one allocation.
impl PartialEq for CacheSlot {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

/// What the cache did, all renders of this integrator together.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CacheStats {
    /// Records of the latest cache.
    pub records: usize,
    /// Caches filled (one per random stream rendered).
    pub fills: u64,
    /// Seconds spent filling caches.
    pub fill_seconds: f64,
    /// Camera samples that looked the cache up.
    pub lookups: u64,
    /// Lookups that found records (the others evaluated a record of their own).
    pub hits: u64,
}

impl std::fmt::Display for CacheStats {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let rate = if self.lookups > 0 {
            100.0 * self.hits as f64 / self.lookups as f64
        } else {
            0.0
        };
        write!(
            f,
            "irradiance cache: {} records, {} fill(s) in {:.2} s; {} lookups, {rate:.2}% hits ({} evaluated a record of their own)",
            self.records,
            self.fills,
            self.fill_seconds,
            self.lookups,
            self.lookups - self.hits
        )
    }
}

/// Records and their octree.
#[derive(Debug, Default)]
pub struct Cache {
    /// The records, in the order they were added.
    pub records: Vec<Record>,
    tree: Octree,
}

impl Cache {
    fn new(records: Vec<Record>, a: f64) -> Self {
        let items: Vec<(Vec3, f64)> = records.iter().map(|r| (r.p, r.extent(a))).collect();
        Self {
            tree: Octree::build(&items),
            records,
        }
    }

    /// The interpolated irradiance over π at `p` with normal `n`, `None` when no record
    /// serves it.
    pub fn lookup(&self, p: Vec3, n: Vec3, a: f64, gradients: bool) -> Option<Color> {
        let (mut sum, mut wsum) = (Color::ZERO, 0.0);
        self.tree.for_each_near(p, |i| {
            let r = &self.records[i as usize];
            if let Some(w) = r.weight(p, n, a) {
                let e = if gradients { r.value_at(p, n) } else { r.e };
                sum += e * w;
                wsum += w;
            }
        });
        (wsum > 0.0).then(|| (sum / wsum).map(|v| v.max(0.0)))
    }
}

/// The white Lambertian BSDF that stands in for a surface in a record's source estimate.
fn white() -> Bsdf {
    Bsdf::Diffuse(Diffuse {
        reflectance: Texture::Constant(Color::splat(1.0)),
    })
}

/// A point that reads the cache: its interaction turned to face the viewer and its albedo.
struct Cached {
    si: Interaction,
    albedo: Color,
}

/// `si` seen from `wo_world` reads the cache when its BSDF is Lambertian on that side: the
/// interaction with its frame on that side, and the albedo there.
fn cached(scene: &Scene, si: &Interaction, wo_world: Vec3) -> Option<Cached> {
    let back = si.frame.n.dot(wo_world) < 0.0;
    // `Some(None)`: Lambertian but seen from its black back side.
    let lambertian = match &scene.bsdfs[scene.shapes[si.shape].bsdf] {
        Bsdf::Diffuse(d) => Some((!back).then_some(d)),
        Bsdf::TwoSided(t) => match if back { &*t.back } else { &*t.front } {
            Bsdf::Diffuse(d) => Some(Some(d)),
            _ => None,
        },
        _ => None,
    }?;
    let mut front = *si;
    if back {
        let f = si.frame;
        front.frame = Frame {
            s: f.s,
            t: -f.t,
            n: -f.n,
        };
    }
    Some(Cached {
        si: front,
        albedo: lambertian.map_or(Color::ZERO, |d| d.reflectance.eval(si.sp.uv)),
    })
}

impl IntegratorPlugin for IrrcacheSettings {
    const NAME: &'static str = "irrcache";

    fn shading_samples(&self) -> u32 {
        self.dms.spe
    }

    fn from_props(p: &mut Props<'_>) -> SceneResult<Self> {
        let dms = DmsSettings::read(p, DEFAULT_ESTIMATOR, -1)?;
        let loc = p.node().loc.clone();
        if dms.estimator.deferred || dms.estimator.adapts {
            return Err(SceneError::at(
                &loc,
                format!(
                    "irrcache cannot use estimator \"{}\": it learns per pixel, and a record serves many pixels",
                    dms.estimator.name
                ),
            )
            .hint("use ocv (the paper's), ocv-carry, mis or another estimator that does not adapt per pixel"));
        }
        let max_error = p.float("max_error", 0.2)?;
        let min_pixel_spacing = p.float("min_pixel_spacing", 2.5)?;
        let max_pixel_spacing = p.float("max_pixel_spacing", 15.0)?;
        if !(max_error > 0.0 && max_error.is_finite()) {
            return Err(SceneError::at(
                &loc,
                format!("max_error must be > 0, got {max_error}"),
            ));
        }
        let spacings_ok = min_pixel_spacing > 0.0
            && min_pixel_spacing <= max_pixel_spacing
            && max_pixel_spacing.is_finite();
        if !spacings_ok {
            return Err(SceneError::at(
                &loc,
                format!(
                    "pixel spacings must satisfy 0 < min_pixel_spacing <= max_pixel_spacing, got {min_pixel_spacing} and {max_pixel_spacing}"
                ),
            ));
        }
        Ok(Self {
            dms,
            max_error,
            min_pixel_spacing,
            max_pixel_spacing,
            indirect_samples: p.int("indirect_samples", 64, 1, 1 << 16)? as u32,
            overture: p.int("overture", 3, 1, 12)? as u32,
            gradients: p.bool("gradients", false)?,
            cache: CacheSlot::default(),
        })
    }

    fn prepare(&mut self, scene: &Scene) -> Result<(), String> {
        self.dms
            .prepare(scene)
            .map_err(|e| e.replace("dms", "irrcache"))?;
        self.cache = CacheSlot::default();
        Ok(())
    }

    fn begin_pass(&self, scene: &Scene, stream: u64, cancel: &AtomicBool) {
        let mut slot = self
            .cache
            .0
            .cache
            .write()
            .unwrap_or_else(|e| e.into_inner());
        if slot.as_ref().is_some_and(|(s, _)| *s == stream) {
            return;
        }
        let t = Instant::now();
        let cache = self.fill(scene, stream, cancel);
        *slot = Some((stream, Arc::new(cache)));
        let inner = &self.cache.0;
        inner.fills.fetch_add(1, Ordering::Relaxed);
        inner
            .fill_nanos
            .fetch_add(t.elapsed().as_nanos() as u64, Ordering::Relaxed);
    }

    fn report(&self) -> Option<String> {
        Some(self.stats().to_string())
    }

    #[inline]
    fn li(&self, scene: &Scene, ray: &Ray, sampler: &mut PixelSampler, aov: &mut [f64]) -> Color {
        self.li_with(scene, ray, sampler, aov, None)
    }

    // The pixel's state (a pooled estimator's fits) as `dms` keeps it: held by the render
    // loop over the pixel's samples, or the loop's own in a last pass, instead of locked
    // (and the plan's states allocated) at every camera sample that misses the cache.
    fn pixel_memory(&self, pixel: u64) -> Option<PixelMemory<'_>> {
        self.dms.pixel_memory(pixel)
    }

    #[inline]
    fn li_pixel(
        &self,
        scene: &Scene,
        ray: &Ray,
        sampler: &mut PixelSampler,
        aov: &mut [f64],
        _controls: &mut [f64],
        memory: Option<&mut PixelState>,
    ) -> Color {
        self.li_with(scene, ray, sampler, aov, memory)
    }

    fn fresh_pixel_state(&self) -> Option<PixelState> {
        self.dms.fresh_pixel_state()
    }
}

/// Stream key of the cache's records (apart from the camera samples' streams).
const FILL_STREAM: u64 = 0x1ca7_0c0d_e5ee_d5ed;

impl IrrcacheSettings {
    /// What the cache did so far.
    pub fn stats(&self) -> CacheStats {
        let inner = &self.cache.0;
        let records = inner
            .cache
            .read()
            .unwrap_or_else(|e| e.into_inner())
            .as_ref()
            .map_or(0, |(_, c)| c.records.len());
        CacheStats {
            records,
            fills: inner.fills.load(Ordering::Relaxed),
            fill_seconds: inner.fill_nanos.load(Ordering::Relaxed) as f64 * 1e-9,
            lookups: inner.lookups.load(Ordering::Relaxed),
            hits: inner.hits.load(Ordering::Relaxed),
        }
    }

    /// The cache of the latest render (none before the first).
    pub fn current_cache(&self) -> Option<Arc<Cache>> {
        let slot = self.cache.0.cache.read().unwrap_or_else(|e| e.into_inner());
        slot.as_ref().map(|(_, c)| Arc::clone(c))
    }

    /// World size of one pixel at `p` (the camera's angle per pixel times the distance).
    fn pixel_footprint(scene: &Scene, p: Vec3) -> f64 {
        let eye = scene.camera.to_world.point(Vec3::ZERO);
        let angle = 2.0 * scene.camera.tan_y / f64::from(scene.film.height.max(1));
        (p - eye).length() * angle
    }

    /// Fills a cache for random stream `stream` in the overture passes (stops early,
    /// keeping what it has, when `cancel` is set).
    fn fill(&self, scene: &Scene, stream: u64, cancel: &AtomicBool) -> Cache {
        let Some(plan) = &self.dms.plan else {
            return Cache::default();
        };
        let (w, h) = (scene.film.width as usize, scene.film.height as usize);
        let spec = SamplerSpec {
            sample_count: 1,
            ..scene.sampler
        };
        let mut cache = Cache::default();
        for pass in 0..self.overture {
            if cancel.load(Ordering::Relaxed) {
                break;
            }
            let stride = 1usize << (self.overture - 1 - pass);
            let pixels: Vec<(usize, usize)> = (0..h)
                .step_by(stride)
                .flat_map(|y| (0..w).step_by(stride).map(move |x| (x, y)))
                .collect();
            let misses: Vec<(u64, Cached)> = pixels
                .par_iter()
                .filter_map(|&(x, y)| {
                    let ray = scene
                        .camera
                        .ray((x as f64 + 0.5) / w as f64, (y as f64 + 0.5) / h as f64);
                    let (si, _) = super::camera_hit(scene, &ray, self.dms.hide_emitters).ok()?;
                    let c = cached(scene, &si, -ray.d)?;
                    if c.albedo.is_black() {
                        return None;
                    }
                    let found =
                        cache.lookup(c.si.sp.p, c.si.frame.n, self.max_error, self.gradients);
                    found.is_none().then_some(((y * w + x) as u64, c))
                })
                .collect();
            let key = stream ^ FILL_STREAM.wrapping_mul(u64::from(pass) + 1);
            let new: Vec<Record> = misses
                .par_iter()
                .map(|(pixel, c)| {
                    let mut sampler = PixelSampler::new(&spec, *pixel, 0, key);
                    self.evaluate(plan, scene, &c.si, 0, &mut sampler)
                })
                .collect();
            if new.is_empty() {
                continue;
            }
            let mut records = std::mem::take(&mut cache.records);
            records.extend(new);
            cache = Cache::new(records, self.max_error);
        }
        cache
    }

    /// A new record at `si` (facing the side that reads it, at path depth `depth`).
    fn evaluate(
        &self,
        plan: &Plan,
        scene: &Scene,
        si: &Interaction,
        depth: u32,
        sampler: &mut PixelSampler,
    ) -> Record {
        let s = &self.dms;
        let mut state = PixelState::default();
        let up = Vec3::new(0.0, 0.0, 1.0);
        let sources = shade(
            s,
            plan,
            scene,
            &white(),
            si,
            up,
            sampler,
            Some(&mut state),
            true,
            &mut [],
            &mut [],
            None,
        );
        let strata = Strata::new(self.indirect_samples as usize);
        let mut rays = Vec::with_capacity(if self.gradients { strata.count() } else { 0 });
        let (mut indirect, mut inverse_distance) = (Color::ZERO, 0.0);
        for j in 0..strata.m {
            for k in 0..strata.n {
                let w = strata.direction(j, k, sampler.next_2d());
                let d = si.frame.to_world(w);
                let reached = trace(scene, &Scene::spawn_ray(si.sp.p, si.sp.ng, d));
                let le = reached.emission.map_or(Color::ZERO, |(_, le)| le);
                let (l, dist) = match reached.hit {
                    Some(y) => {
                        let t = y.t;
                        let l = radiance_from(
                            s,
                            plan,
                            scene,
                            y,
                            -d,
                            depth + 1,
                            sampler,
                            Some(&mut state),
                            &mut [],
                            &mut [],
                        );
                        (l, t)
                    }
                    None => (Color::ZERO, f64::INFINITY),
                };
                indirect += l;
                inverse_distance += 1.0 / dist;
                if self.gradients {
                    rays.push(record::Ray { l: le + l, dist, w });
                }
            }
        }
        let count = strata.count() as f64;
        let harmonic = count / inverse_distance;
        let a = self.max_error;
        let fp = Self::pixel_footprint(scene, si.sp.p);
        let extent = (a * harmonic).clamp(self.min_pixel_spacing * fp, self.max_pixel_spacing * fp);
        let (mut rot, mut trans) = ([Vec3::ZERO; 3], [Vec3::ZERO; 3]);
        if self.gradients {
            let (r, t) = record::gradients(strata, &rays, self.min_pixel_spacing * fp);
            rot = r.map(|g| si.frame.to_world(g));
            trans = t.map(|g| si.frame.to_world(g));
        }
        let e = sources + indirect / count;
        Record {
            p: si.sp.p,
            n: si.frame.n,
            e,
            r: extent / a,
            rot,
            trans,
        }
    }

    /// Radiance along a camera ray, with the pixel's state `memory` where the caller
    /// holds it (`None`: locked here from the plan's, where the ray misses the cache).
    fn li_with(
        &self,
        scene: &Scene,
        ray: &Ray,
        sampler: &mut PixelSampler,
        aov: &mut [f64],
        memory: Option<&mut PixelState>,
    ) -> Color {
        let s = &self.dms;
        let Some(plan) = &s.plan else {
            return Color::ZERO;
        };
        if s.max_depth == Some(0) {
            return Color::ZERO;
        }
        let (si, emitted) = match super::camera_hit(scene, ray, s.hide_emitters) {
            Ok(hit) => hit,
            Err(background) => return background,
        };
        if last_vertex(s.max_depth, 0) {
            return emitted;
        }
        let Some(c) = cached(scene, &si, -ray.d) else {
            let mut locked: Option<PixelMemory<'_>>;
            let state = match memory {
                Some(m) => Some(m),
                None => {
                    locked = pixel_state(plan, sampler.pixel());
                    locked.as_deref_mut()
                }
            };
            return emitted
                + radiance_from(s, plan, scene, si, -ray.d, 0, sampler, state, aov, &mut []);
        };
        if c.albedo.is_black() {
            return emitted;
        }
        let inner = &self.cache.0;
        inner.lookups.fetch_add(1, Ordering::Relaxed);
        let cache = inner
            .cache
            .read()
            .unwrap_or_else(|e| e.into_inner())
            .as_ref()
            .map(|(_, c)| Arc::clone(c));
        let found = cache.and_then(|cache| {
            cache.lookup(c.si.sp.p, c.si.frame.n, self.max_error, self.gradients)
        });
        let e = match found {
            Some(e) => {
                inner.hits.fetch_add(1, Ordering::Relaxed);
                e
            }
            None => self.evaluate(plan, scene, &c.si, 0, sampler).e,
        };
        emitted + c.albedo * e
    }
}
