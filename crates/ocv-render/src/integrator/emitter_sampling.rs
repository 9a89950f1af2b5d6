//! Mitsuba 3's light sampling for `direct` and `path`: one emitter chosen per emitter
//! sample (`Scene::sample_emitter_direction`), its density including the choice
//! (`Scene::pdf_emitter_direction`), the emitter a BSDF-sampled ray reaches, and the power
//! heuristic that combines the two. (`dms` samples lights as mixture components instead,
//! see [`super::lights`].)
//!
//! The choice ([`EmitterChoice`]) is Mitsuba's uniform one, except that with the
//! stratified sampler it is **stratified by emitter**: the first number's n strata are
//! dealt out to the L emitters in contiguous runs of ⌊n/L⌋ or ⌈n/L⌉, and emitter i is
//! chosen with the probability of its run, c_i/n. Every sample's choice is still a random
//! draw with a fixed density (so each sample is unbiased on its own and the power
//! heuristic sees the density it was drawn with), but a pixel's n samples give emitter i
//! exactly c_i of them, where a uniform choice from stratified numbers gives it c_i or
//! c_i ± 1 whenever L does not divide n: room's five lamps at 64 spp (12 or 13 each)
//! made `direct` worse than at 50 spp.

use arrayvec::ArrayVec;

use crate::accel::{Hit, Intersector};
use crate::bsdf::{Bsdf, ShadingPoint};
use crate::emitter::area::sphere_cull;
use crate::emitter::{DirectionSample, Emitter};
use crate::math::{Color, Ray, Vec3};
use crate::scene::{Interaction, Scene};
use crate::shape::{Geometry, SurfaceNormals};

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

/// How an emitter sample chooses its emitter: of `emitters`, by runs of `n` strata of the
/// first number (see the module's notes); `n` = L (a uniform choice, Mitsuba's) when the
/// sampler is not stratified, has fewer samples than there are emitters, or there is one
/// emitter.
#[derive(Debug, Clone, Copy)]
pub struct EmitterChoice {
    emitters: u64,
    strata: u64,
}

impl EmitterChoice {
    /// The choice among a scene's `emitters` for a pixel whose stream has `strata` strata
    /// per number ([`PixelSampler::strata`](crate::sampler::PixelSampler::strata)).
    pub fn new(emitters: usize, strata: u32) -> Self {
        let emitters = emitters as u64;
        let strata = u64::from(strata);
        Self {
            emitters,
            strata: if emitters > 1 && strata >= emitters {
                strata
            } else {
                emitters
            },
        }
    }

    /// The first stratum of emitter `i`'s run.
    #[inline]
    fn first(&self, i: u64) -> u64 {
        (i * self.strata).div_ceil(self.emitters)
    }

    /// The emitter `u` chooses, the probability of that choice and `u` rescaled to
    /// `[0, 1)` within the emitter's run.
    #[inline]
    pub fn choose(&self, u: f64) -> (usize, f64, f64) {
        let n = self.strata as f64;
        let stratum = ((u * n) as u64).min(self.strata - 1);
        let i = stratum * self.emitters / self.strata;
        let first = self.first(i);
        let c = (self.first(i + 1) - first) as f64;
        let rescaled = ((u * n - first as f64) / c).clamp(0.0, 1.0 - f64::EPSILON);
        (i as usize, c / n, rescaled)
    }

    /// `x` times the probability with which emitter `e` is chosen.
    #[inline]
    pub fn times_probability(&self, x: f64, e: usize) -> f64 {
        let e = e as u64;
        x * (self.first(e + 1) - self.first(e)) as f64 / self.strata as f64
    }
}

/// One emitter sample from the shading point `si` with BSDF `bsdf` (at `at`, seen from
/// `wo` in the local frame): an emitter chosen by `u[0]` (see [`EmitterChoice`]; the
/// rescaled `u[0]` and `u[1]` then place the point on it, as Mitsuba reuses the one 2-D
/// sample), the BSDF's value and density towards it, and visibility tested **only where
/// that value is not black**: a light behind an opaque surface, or outside a glossy lobe,
/// costs no shadow ray (Mitsuba traces it first). `None` when the scene has no emitter,
/// the draw fails, the BSDF sends nothing towards it or the emitter is occluded.
pub fn sample_emitter(
    scene: &Scene,
    choice: &EmitterChoice,
    si: &Interaction,
    u: [f64; 2],
    shading: (&Bsdf, &ShadingPoint, Vec3),
) -> Option<LitSample> {
    sample_emitter_through(scene, choice, si, u, shading, |ds| {
        if scene.unoccluded(si.sp.p, si.sp.ng, ds) {
            Color::ONE
        } else {
            Color::ZERO
        }
    })
}

/// An emitter sample at a vertex and what the vertex's BSDF does with it.
#[derive(Debug, Clone, Copy)]
pub struct LitSample {
    /// The sample (visible).
    pub es: EmitterSample,
    /// The BSDF's value towards it (not black).
    pub f: Color,
    /// The BSDF's solid-angle density of its direction (0 for a point light: unused).
    pub bsdf_pdf: f64,
}

impl LitSample {
    /// `f · value`, weighted by the power heuristic against the BSDF's density (weight 1
    /// for a point light): what `path` and `volpath` add per vertex.
    #[inline]
    pub fn contribution(&self) -> Color {
        let mis = if self.es.delta {
            1.0
        } else {
            power_heuristic(self.es.pdf, self.bsdf_pdf)
        };
        self.f * self.es.value * mis
    }
}

/// [`sample_emitter`] with the visibility test replaced by `transmittance`, the fraction
/// of the sampled light that reaches `si` (e.g. [`Scene::transmittance`] through null
/// surfaces, for `volpath`), asked only where the BSDF is not black; `None` also when
/// that is black.
pub fn sample_emitter_through(
    scene: &Scene,
    choice: &EmitterChoice,
    si: &Interaction,
    mut u: [f64; 2],
    (bsdf, at, wo): (&Bsdf, &ShadingPoint, Vec3),
    transmittance: impl FnOnce(&DirectionSample) -> Color,
) -> Option<LitSample> {
    if scene.emitters.is_empty() {
        return None;
    }
    let (idx, select, rescaled) = choice.choose(u[0]);
    u[0] = rescaled;
    let ds = scene.emitters[idx].sample_direction(&scene.geometry, si.sp.p, u)?;
    if ds.weight.is_black() {
        return None;
    }
    let wi = si.frame.to_local(ds.d);
    let (f, bsdf_pdf) = if ds.delta {
        (bsdf.eval(at, wo, wi), 0.0)
    } else {
        bsdf.eval_pdf(at, wo, wi)
    };
    if f.is_black() {
        return None;
    }
    let tr = transmittance(&ds);
    if tr.is_black() {
        return None;
    }
    let es = EmitterSample {
        d: ds.d,
        value: ds.weight * tr / select,
        pdf: ds.pdf * select,
        delta: ds.delta,
    };
    Some(LitSample { es, f, bsdf_pdf })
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
        .and_then(|e| radiance(scene, e, hit.as_ref().map(|h| &h.sp.ns), ray.d));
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

/// The radiance emitter `e` sends along `d` from a point of shading normal `n` on it (`None`:
/// the environment), with `e`; `None` where it is black.
#[inline]
fn radiance(scene: &Scene, e: usize, n: Option<&Vec3>, d: Vec3) -> Option<(usize, Color)> {
    let le = scene.emitters[e].eval(n, d);
    (!le.is_black()).then_some((e, le))
}

/// What `ray` reaches when only its emission matters: the emitter, its radiance along the
/// ray and the position and normals of the point hit on it (what the emitter's density
/// needs; `None` for the environment); `None` when no emitter is reached
/// or its radiance is black. The same as [`trace`], found another way where the emitters
/// are small ([`crate::scene::EMITTERS_FIRST`]): the nearest emitting surface along the
/// ray comes from the BVH over the emitters alone ([`Scene::emitter_accel`]), and one
/// occlusion test up to it (to infinity for the environment) decides whether it is the
/// ray's first hit. A ray that meets no emitter (most of them, when the lights are small)
/// is then not traced through the scene at all. Either way the point of a hit is
/// computed only when it emits, and only its position and normals
/// ([`crate::shape::Geometry::surface_normals`]: a sphere light's texture coordinates
/// and derivatives, and the shading frame, were 13% of `dms`'s time on checkers).
///
/// Both ways test the same primitives with the same f64 arithmetic, so they agree but for
/// a tie: another surface at exactly the emitter's distance, which this way never counts
/// as in front.
pub fn trace_emission(scene: &Scene, ray: &Ray) -> Option<(usize, Color, Option<SurfaceNormals>)> {
    trace_emission_at(scene, ray, None)
}

/// [`trace_emission`] of a ray leaving the point `at` was made for: the nearest emitter
/// is found among the spheres whose cone may hold the ray's direction, not in the
/// emitters' BVH (the same hit).
pub fn trace_emission_at(
    scene: &Scene,
    ray: &Ray,
    at: Option<&EmittersAt>,
) -> Option<(usize, Color, Option<SurfaceNormals>)> {
    let hit = match &scene.emitter_accel {
        // Large emitters: one nearest hit among everything.
        None => scene.accel.intersect(&scene.geometry, ray),
        Some(emitters) => match at.map_or_else(
            || emitters.intersect(&scene.geometry, ray),
            |a| a.nearest(scene, ray),
        ) {
            Some(h) => {
                let before = Ray { t_max: h.t, ..*ray };
                if scene.accel.occluded(&scene.geometry, &before) {
                    return None;
                }
                Some(h)
            }
            None => {
                scene.environment?;
                if scene.accel.occluded(&scene.geometry, ray) {
                    return None;
                }
                None
            }
        },
    };
    let e = emitter_reached(scene, hit.map(|h| h.shape as usize))?;
    let q =
        hit.map(|h| scene.geometry[h.shape as usize].surface_normals(h.prim as usize, ray, h.t));
    radiance(scene, e, q.as_ref().map(|q| &q.ns), ray.d).map(|(e, le)| (e, le, q))
}

/// Most emitting spheres [`EmittersAt`] holds.
const EMITTERS_AT: usize = 16;

/// The emitters of a scene whose emitting shapes are all spheres (at most
/// [`EMITTERS_AT`]), seen from one shading point: for each sphere, the cone of directions
/// from the point that may reach it ([`crate::emitter::area::sphere_cull`]). An emission
/// ray from the point ([`Scene::spawn_ray`]) then tests only the spheres whose cone holds
/// its direction, exactly as the emitters' BVH tests them: the same nearest hit, where
/// traversing that BVH cost about 500 instructions a ray on a room lit by five small
/// spheres. Made once per shading point, for integrators that trace many rays from it
/// (`dms`).
#[derive(Debug, Clone, Default)]
pub struct EmittersAt {
    /// Shape, unit direction to its centre, cosine below which a direction misses it
    /// (−∞: never ruled out).
    spheres: ArrayVec<(u32, Vec3, f64), EMITTERS_AT>,
}

impl EmittersAt {
    /// No spheres: fill it with [`EmittersAt::see`].
    pub fn new() -> Self {
        Self {
            spheres: ArrayVec::new(),
        }
    }

    /// Makes this the view from `p` of the scene's emitting shapes `spheres` (every shape
    /// with an emitter, by index; see [`emitting_spheres`]); false, and no view, when the
    /// scene finds its emitters by a nearest hit among everything (no emitters' BVH), for
    /// more than [`EMITTERS_AT`] of them, or for a shape that is not a sphere. (Filled in
    /// place: returned by value, the view was copied at every shading point.)
    pub fn see(&mut self, scene: &Scene, spheres: &[usize], p: Vec3) -> bool {
        self.spheres.clear();
        if scene.emitter_accel.is_none() || spheres.len() > EMITTERS_AT {
            return false;
        }
        let offset = Scene::spawn_offset(p);
        for &s in spheres {
            let Some(Geometry::Sphere(sphere)) = scene.geometry.get(s) else {
                self.spheres.clear();
                return false;
            };
            let (w, cos) =
                sphere_cull(sphere, p, offset).unwrap_or((Vec3::ZERO, f64::NEG_INFINITY));
            self.spheres.push((s as u32, w, cos));
        }
        true
    }

    /// The nearest emitter `ray` (leaving the point, unit direction) hits: the emitters'
    /// BVH's answer.
    #[inline]
    fn nearest(&self, scene: &Scene, ray: &Ray) -> Option<Hit> {
        if !crate::accel::traceable(ray) {
            return None;
        }
        let mut r = *ray;
        let mut best = None;
        for &(shape, w, cos) in &self.spheres {
            // (Not `<`: a NaN product must not rule the sphere out.)
            if !(ray.d.dot(w) >= cos) {
                continue;
            }
            if let Some(t) = scene.geometry[shape as usize].intersect(0, &r, 0.0) {
                r.t_max = t;
                best = Some(Hit { t, shape, prim: 0 });
            }
        }
        best
    }
}

/// The shapes with an emitter, when all are spheres (`None` otherwise): what
/// [`EmittersAt`] is made from.
pub fn emitting_spheres(scene_geometry: &[Geometry], emitters: &[Emitter]) -> Option<Vec<usize>> {
    emitters
        .iter()
        .filter_map(|e| match e {
            Emitter::Area(a) => Some(a.shape),
            _ => None,
        })
        .map(|s| matches!(scene_geometry.get(s), Some(Geometry::Sphere(_))).then_some(s))
        .collect()
}

/// Mitsuba's `pdf_emitter_direction`: the density with which [`sample_emitter`] from `p`
/// produces direction `d` reaching emitter `e` (at `q` on an area light; `None` for the
/// environment), the choice of the emitter included.
pub fn emitter_pdf(
    scene: &Scene,
    choice: &EmitterChoice,
    p: Vec3,
    d: Vec3,
    e: usize,
    q: Option<&SurfaceNormals>,
) -> f64 {
    choice.times_probability(scene.emitters[e].pdf_direction(&scene.geometry, p, d, q), e)
}

#[cfg(test)]
mod tests {
    use super::EmitterChoice;

    #[test]
    fn the_choice_deals_the_strata_out_by_emitter() {
        // Over the n strata of u (one point each), emitter i is chosen exactly c_i times,
        // c_i = ⌊n/L⌋ or ⌈n/L⌉, with probability c_i/n, and its rescaled numbers are one
        // per each of its c_i strata; so Σ g(i, u') / p_i over the strata is exactly
        // n · Σ_i ∫ g(i, u) du for g linear in u (here g = (i + 1)(1 + u)).
        for (emitters, n) in [
            (5usize, 64u32),
            (5, 36),
            (5, 45),
            (2, 7),
            (3, 3),
            (64, 100),
            (7, 1000),
        ] {
            let c = EmitterChoice::new(emitters, n);
            let mut hits = vec![Vec::new(); emitters];
            let mut sum = 0.0;
            for k in 0..n {
                let u = (f64::from(k) + 0.5) / f64::from(n);
                let (i, p, r) = c.choose(u);
                assert!((0.0..1.0).contains(&r), "{r}");
                assert_eq!(p.to_bits(), c.times_probability(1.0, i).to_bits());
                hits[i].push(r);
                sum += (i + 1) as f64 * (1.0 + r) / p;
            }
            let (lo, hi) = (n as usize / emitters, (n as usize).div_ceil(emitters));
            let mut total = 0.0;
            for (i, h) in hits.iter().enumerate() {
                let what = format!("L {emitters} n {n} emitter {i}");
                assert!((lo..=hi).contains(&h.len()), "{what}: {} samples", h.len());
                let p = c.times_probability(1.0, i);
                assert!(
                    (p - h.len() as f64 / f64::from(n)).abs() < 1e-15,
                    "{what}: {p}"
                );
                total += p;
                let mut strata: Vec<usize> =
                    h.iter().map(|r| (r * h.len() as f64) as usize).collect();
                strata.sort_unstable();
                assert!(strata.iter().copied().eq(0..h.len()), "{what}: {strata:?}");
            }
            assert!((total - 1.0).abs() < 1e-12, "L {emitters} n {n}: {total}");
            let exact: f64 = (1..=emitters).map(|i| i as f64 * 1.5).sum();
            assert!(
                (sum / f64::from(n) - exact).abs() < 1e-9 * exact,
                "L {emitters} n {n}: {} against {exact}",
                sum / f64::from(n)
            );
        }
    }

    #[test]
    fn without_strata_the_choice_is_uniform() {
        // Independent sampler (1 stratum), fewer samples than emitters, or one emitter:
        // Mitsuba's uniform choice, u[0] · L split into the emitter and the rest.
        for (emitters, strata) in [(5usize, 1u32), (5, 4), (1, 64)] {
            let c = EmitterChoice::new(emitters, strata);
            for k in 0..97 {
                let u = (f64::from(k) + 0.37) / 97.0;
                let (i, p, r) = c.choose(u);
                let l = emitters as f64;
                let idx = ((u * l) as usize).min(emitters - 1);
                assert_eq!(i, idx);
                assert_eq!(p.to_bits(), (1.0 / l).to_bits());
                assert_eq!(
                    r.to_bits(),
                    (u * l - idx as f64)
                        .clamp(0.0, 1.0 - f64::EPSILON)
                        .to_bits()
                );
                assert_eq!(c.times_probability(3.0, i).to_bits(), (3.0 / l).to_bits());
            }
        }
    }

    /// The BSDF is evaluated before the visibility test, and a light it sends nothing
    /// towards (behind an opaque surface) gets no shadow ray: the visibility closure is
    /// never called. A light in front gets one, and the same value as without the check.
    #[test]
    fn no_visibility_test_towards_a_light_the_bsdf_does_not_see() {
        #![allow(clippy::unwrap_used, clippy::panic, reason = "test code")]
        use super::{sample_emitter_through, Color, Ray, Vec3};
        use crate::scene::{load_str, LoadOptions};
        for (z, faces) in [(-1.0, false), (1.0, true)] {
            let xml = format!(
                r#"<scene version="3.0.0"><shape type="rectangle"/>
                <emitter type="point"><point name="position" x="0.2" y="0" z="{z}"/><rgb name="intensity" value="1"/></emitter></scene>"#
            );
            let scene =
                load_str(std::path::Path::new("t.xml"), &xml, &LoadOptions::default()).unwrap();
            let ray = Ray::new(Vec3::new(0.0, 0.0, 2.0), Vec3::new(0.0, 0.0, -1.0));
            let si = scene.intersect(&ray).unwrap();
            let bsdf = &scene.bsdfs[scene.shapes[si.shape].bsdf];
            let at = si.shading_point();
            let wo = si.frame.to_local(-ray.d);
            let choice = EmitterChoice::new(1, 1);
            let mut asked = false;
            let lit =
                sample_emitter_through(&scene, &choice, &si, [0.5, 0.5], (bsdf, &at, wo), |_| {
                    asked = true;
                    Color::ONE
                });
            assert_eq!(asked, faces, "light at z = {z}: visibility asked");
            assert_eq!(lit.is_some(), faces, "light at z = {z}");
            if let Some(lit) = lit {
                // Lambertian albedo 0.5 (Mitsuba's default), cosine 1/sqrt(1.04) at distance² 1.04.
                let want = 0.5 / std::f64::consts::PI * (1.0 / 1.04f64.sqrt()) / 1.04;
                let got = lit.contribution();
                assert!(
                    (got.to_array()[0] - want).abs() < 1e-12,
                    "{got:?} against {want}"
                );
            }
        }
    }
}
