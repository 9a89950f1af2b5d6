//! `dms`: the paper's direct-lighting integrator (Fan et al. 2006, `PAPER.md` §2–5).
//!
//! At every camera-ray hit, one estimate of direct lighting from `spe` samples drawn
//! *deterministically* from a mixture of one BSDF component and one component per light
//! (or group of lights), combined by the chosen estimator of `ocv-estimators`.
//!
//! | parameter | type | default |
//! |---|---|---|
//! | `estimator` | any name of the estimator registry (`ocv_estimators::ESTIMATORS`, listed by `ocv render --help`): `single`, `mis`, `power`, `ocv` (the paper's, fitted per estimate), `ocv-unbiased`, `ocv-carry`, `ocv-pool`, `ocv-shrink`, `ocv-pixel`, `mis-adapt`, `ocv-adapt`, `omis`, `cs` | `ocv-carry` |
//! | `spe` | integer: samples per estimate | 64 |
//! | `bsdf_weight` | float: mixture weight α of the BSDF component (lights share the rest equally) | 0.5 |
//! | `light_weights` | string `"w0, w1, ..."`: relative shares of the light components (after grouping; `ocv info` lists them) | equal |
//! | `lambda` | float: OCV ridge penalty | 1 |
//! | `penalise_intercept` | boolean: the paper's literal λI over all coefficients (eq. 11), estimate `b_0 + Σ b_j` (eq. 10) | false |
//! | `penalised_cv` | boolean: with `penalise_intercept`, the other literal reading: eq. 11's β in the control-variate estimate (eq. 7) | false |
//! | `max_components` | integer: BSDF + light components at most | 8 |
//! | `hide_emitters` | boolean: camera rays pass through area emitters (as Mitsuba's) | false |
//! | `max_depth` | integer: longest path in vertices, as `path`'s; 2 = direct lighting (the paper's), −1 = unbounded global illumination | 2 |
//! | `rr_depth` | integer: depth from which Russian roulette may end a path (as `path`'s) | 5 |
//!
//! - The integrand is one function of direction whichever component drew it: the radiance
//!   of the *first* surface hit along `w` if it is an emitter seen from its front (another
//!   light in front counts, an occluder gives 0), times the BSDF value (cosine included).
//! - Every sample carries the exact density of every component: the BSDF's `pdf`, and for
//!   each light component [`Scene::emitter_pdf`] — occlusion-independent, summing every
//!   crossing of the light's shape.
//! - The one-technique estimators (`single`, `cs`) put every sample on the BSDF component
//!   (`single`: BSDF sampling alone; `cs`: with the correlated function of
//!   [`super::control`], exact integral per shading point). Light sampling alone is `mis`
//!   with `bsdf_weight` 0.
//! - SPE below the number of components: the estimators that take random components
//!   (`mis`, `ocv` and the pooled ones) draw every sample's component at random with
//!   the mixture weights (one more random number per sample); the others are refused.
//! - `ocv-pixel` is deferred: each camera sample's estimate waits (in the render loop,
//!   [`IntegratorPlugin::li_pixel`]) until the pixel's samples of the pass are in, and
//!   is then completed with the slopes of the pixel's whole pool
//!   ([`IntegratorPlugin::pixel_slopes`]). Called alone, [`li`] gives its balance-MIS part.
//! - Adaptive estimators (`mis-adapt`, `ocv-adapt`; `EstimatorInfo::adapts`): every pixel
//!   keeps an `ocv_estimators::adaptive::AlphaLearner` started at the weights above
//!   (`bsdf_weight`, `light_weights`); before each estimate it gives the weights its
//!   earlier samples ask for, which become the estimate's sample counts (one at least per
//!   component, so they need SPE ≥ components). Each estimate stays exactly unbiased (its
//!   counts depend on earlier samples only). With `--aov` the weights each estimate used
//!   are written as `alpha_bsdf`, `alpha_light0`, … (the pixel's filter-weighted mean).
//! - Pooled estimators (`ocv-carry`, `ocv-pool`, `ocv-shrink`, `ocv-pixel`, `ocv-adapt`) keep one pool per pixel for the whole
//!   life of the prepared integrator: the slopes a pixel's estimates fit carry from one
//!   camera sample to the next and from one pass to the next.
//! - Global illumination (`max_depth` above 2 or −1): the mixture estimate is made at
//!   *every* vertex of a path with a non-Dirac BSDF, with the same estimator; the
//!   estimate's first BSDF-component draw (its ray traced once) continues the path, with
//!   `path`'s Russian roulette (a draw of its own when no BSDF slot was drawn). Sharing
//!   the sample correlates a vertex's direct estimate with its continuation, which leaves
//!   both expectations, and so the sum, unbiased. What the continuation reaches directly
//!   through a non-Dirac lobe is already in the vertex's estimate and is not added again;
//!   through a Dirac lobe (mirror, glass, plastic coating) it is. At the
//!   last vertex before `max_depth` Dirac lobes are followed once with their full weight,
//!   as at depth 2. Deeper vertices use a second per-pixel pool (`PixelState::indirect`;
//!   their integrands differ from the camera hits'), the plan's fixed weights (adaptive
//!   weights are learned at camera hits only), and a deferred estimator (`ocv-pixel`)
//!   its balance part there; AOVs describe the camera hit.
//! - Special cases outside the mixture: Dirac BSDF lobes (mirrors, plastic coatings) are
//!   followed once with their full weight; point lights are added by one shadow ray each;
//!   a BSDF's draw of a Dirac lobe counts as a null sample of the BSDF component.
//! - Many lights: when there are more lights than `max_components − 1` (or than `spe − 1`,
//!   so that every component gets a sample), lights are grouped by recursive median splits
//!   of their positions along the widest axis; a group samples one of its lights with
//!   probability proportional to power (radiance × area), and its density is the same
//!   mixture of its lights' densities.
//!
//! ```xml
//! <integrator type="dms"><string name="estimator" value="ocv"/><integer name="spe" value="64"/></integrator>
//! ```

use std::cell::RefCell;

use arrayvec::ArrayVec;

use ocv_estimators::adaptive::AlphaLearner;
use ocv_estimators::{
    Draws, Estimator, EstimatorInfo, EstimatorKind, EstimatorOptions, MixtureLayout, OcvOptions,
    Pool, Sample,
};

use super::emitter_sampling::{emitting_spheres, trace, trace_emission_at, EmittersAt};
use super::lights::{Group, GroupsAt, LightComponents};
use super::path::{advance, last_vertex};
use super::IntegratorPlugin;
use crate::emitter::Emitter;
use crate::math::{Color, Ray, Vec3};
use crate::sampler::PixelSampler;
use crate::scene::props::Props;
use crate::scene::{Interaction, Scene};
use crate::scene::{SceneError, SceneResult};

/// The estimator of a `dms` element that names none: OCV with slopes carried from the
/// pixel's earlier estimates, unbiased at any SPE (the paper's per-estimate OCV is
/// `estimator="ocv"`).
pub const DEFAULT_ESTIMATOR: &str = "ocv-carry";

/// Settings of `dms`.
#[derive(Debug, Clone, PartialEq)]
pub struct DmsSettings {
    /// The estimator (any entry of the estimator registry).
    pub estimator: &'static EstimatorInfo,
    /// Samples per estimate.
    pub spe: u32,
    /// Mixture weight of the BSDF component.
    pub bsdf_weight: f64,
    /// Relative shares of the light components (equal when `None`).
    pub light_weights: Option<Vec<f64>>,
    /// OCV options.
    pub ocv: OcvOptions,
    /// Most components (BSDF + light groups).
    pub max_components: usize,
    /// Hide directly seen emitters.
    pub hide_emitters: bool,
    /// Longest path in vertices (`None`: unbounded); 2, the default, is the paper's
    /// direct lighting.
    pub max_depth: Option<u32>,
    /// Depth from which Russian roulette applies (paths longer than 2).
    pub rr_depth: u32,
    /// What `prepare` derived from the scene.
    pub plan: Option<Plan>,
}

/// Light components of one scene and the mixture layout.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Light groups (each a component after the BSDF's).
    pub groups: Vec<Group>,
    /// Point lights, handled outside the mixture.
    pub point_lights: Vec<usize>,
    /// Sample counts per component.
    pub layout: MixtureLayout,
    /// Estimator of `ocv-estimators`.
    pub kind: EstimatorKind,
    /// Unique per prepared plan: the per-thread estimator is rebuilt when it changes (a
    /// plan re-prepared in place, e.g. with another estimator, may keep its address).
    pub id: u64,
    /// Per pixel, the pool of the pooled estimators (`ocv-carry`, `ocv-pool`,
    /// `ocv-shrink`, `ocv-pixel`) and the weight learner of the adaptive ones
    /// (`mis-adapt`, `ocv-adapt`).
    pub pools: Option<PixelPools>,
    /// The shapes with an emitter when all are spheres: their emission rays are culled at
    /// each shading point ([`EmittersAt`]).
    pub emitting_spheres: Option<Vec<usize>>,
}

/// The per-pixel pools of a pooled estimator: the fit each pixel's estimates carry from
/// one camera sample to the next, across the passes rendered with this prepared
/// integrator (prepare it again to start afresh). A pixel's pool is only touched by the
/// thread rendering that pixel, in sample order, so images do not depend on the thread
/// count. The pixels' states are allocated when a pixel is first asked for: a pass
/// marked last ([`crate::render::Pass::last`]) renders every pixel with a fresh state of
/// its own ([`PixelPools::fresh`]) and never allocates them.
#[derive(Clone)]
pub struct PixelPools(std::sync::Arc<PoolsInner>);

/// What [`PixelPools`] shares.
struct PoolsInner {
    /// The number of pixels.
    pixels: usize,
    /// The adaptive estimators' starting weights (`None`: no weight learner).
    base: Option<Vec<f64>>,
    /// One state per pixel, from the first pixel asked for.
    states: std::sync::OnceLock<Vec<std::sync::Mutex<PixelState>>>,
}

/// A pixel's [`PixelState`], locked ([`IntegratorPlugin::pixel_memory`]).
pub type PixelMemory<'a> = std::sync::MutexGuard<'a, PixelState>;

/// What one pixel carries from one camera sample to the next.
#[derive(Debug, Clone, Default)]
pub struct PixelState {
    /// The pooled estimators' regression.
    pub pool: Pool,
    /// The adaptive estimators' weights (boxed: every pixel holds a state, and most
    /// estimators learn no weights).
    pub alpha: Option<Box<AlphaLearner>>,
    /// The pooled estimators' regression at the deeper vertices of paths (`max_depth`
    /// above 2): their integrands differ from the camera hits', so they do not share a fit.
    pub indirect: Pool,
}

impl PixelState {
    /// Back to the state of a pixel before its first sample, keeping the storage (the
    /// render loop hands one pixel's state on to the next in a last pass).
    pub fn clear(&mut self) {
        self.pool.clear();
        self.indirect.clear();
        if let Some(a) = &mut self.alpha {
            a.reset();
        }
    }

    /// The pool of the camera hits (`first`) or of the deeper vertices.
    fn pool_at(&mut self, first: bool) -> &mut Pool {
        if first {
            &mut self.pool
        } else {
            &mut self.indirect
        }
    }
}

impl PixelPools {
    /// Empty pools for `pixels` pixels; with `base` weights, a weight learner each.
    pub fn new(pixels: usize, base: Option<&[f64]>) -> Self {
        Self(std::sync::Arc::new(PoolsInner {
            pixels,
            base: base.map(<[f64]>::to_vec),
            states: std::sync::OnceLock::new(),
        }))
    }

    /// A pixel's state before its first sample: an empty pool and, for the adaptive
    /// estimators, a learner at the plan's weights.
    pub fn fresh(&self) -> PixelState {
        PixelState {
            pool: Pool::default(),
            alpha: self
                .0
                .base
                .as_deref()
                .map(|b| Box::new(AlphaLearner::new(b))),
            indirect: Pool::default(),
        }
    }

    /// Pixel `pixel`'s state (`None` past the last pixel), the states allocated at the
    /// first call.
    fn get(&self, pixel: usize) -> Option<&std::sync::Mutex<PixelState>> {
        if pixel >= self.0.pixels {
            return None;
        }
        self.0
            .states
            .get_or_init(|| {
                (0..self.0.pixels)
                    .map(|_| std::sync::Mutex::new(self.fresh()))
                    .collect()
            })
            .get(pixel)
    }

    /// Whether the pixels' states were allocated (some pixel was asked for).
    pub fn allocated(&self) -> bool {
        self.0.states.get().is_some()
    }

    /// The number of pixels.
    pub fn len(&self) -> usize {
        self.0.pixels
    }

    /// The number of pixels that learn their mixture weights (adaptive estimators):
    /// every pixel's state starts with a learner or none does.
    pub fn learners(&self) -> usize {
        match self.0.states.get() {
            Some(states) => states
                .iter()
                .filter(|m| m.lock().is_ok_and(|s| s.alpha.is_some()))
                .count(),
            None if self.0.base.is_some() => self.0.pixels,
            None => 0,
        }
    }

    /// The number of pixels that hold anything beyond a fresh state: a pool with an
    /// estimate in it (camera hits' or deeper vertices') or a learner that saw one.
    pub fn holding(&self) -> usize {
        self.0.states.get().map_or(0, |states| {
            states
                .iter()
                .filter(|m| {
                    m.lock().is_ok_and(|s| {
                        s.pool.estimates() > 0
                            || s.indirect.estimates() > 0
                            || s.alpha.as_ref().is_some_and(|a| a.estimates() > 0)
                    })
                })
                .count()
        })
    }

    /// No pixels.
    pub fn is_empty(&self) -> bool {
        self.0.pixels == 0
    }
}

impl std::fmt::Debug for PixelPools {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "PixelPools({} pixels)", self.0.pixels)
    }
}

/// Pools are the same when they are one allocation.
impl PartialEq for PixelPools {
    fn eq(&self, other: &Self) -> bool {
        std::sync::Arc::ptr_eq(&self.0, &other.0)
    }
}

impl IntegratorPlugin for DmsSettings {
    const NAME: &'static str = "dms";

    fn shading_samples(&self) -> u32 {
        self.spe
    }

    fn from_props(p: &mut Props<'_>) -> SceneResult<Self> {
        Self::read(p, DEFAULT_ESTIMATOR, 2)
    }

    fn prepare(&mut self, scene: &Scene) -> Result<(), String> {
        self.prepare_for(&scene.geometry, &scene.emitters)?;
        if let Some(plan) = &mut self.plan {
            // Adaptive weights need room to move: with one sample per component the
            // counts are fixed whatever the weights, so learning them would only cost
            // time (measured: 4–7% per shading sample on the room at SPE 4).
            let active = plan.layout.alphas().iter().filter(|a| **a > 0.0).count();
            let adapts = self.estimator.adapts && plan.layout.samples() > active;
            if self.estimator.pooled || adapts {
                let pixels = scene.film.width as usize * scene.film.height as usize;
                let base = adapts.then(|| plan.layout.alphas());
                plan.pools = Some(PixelPools::new(pixels, base));
            }
        }
        Ok(())
    }

    #[inline]
    fn li(&self, scene: &Scene, ray: &Ray, sampler: &mut PixelSampler, aov: &mut [f64]) -> Color {
        li(self, scene, ray, sampler, aov)
    }

    fn aov_names(&self) -> Vec<String> {
        self.aov_names()
    }

    fn deferred_controls(&self) -> usize {
        match &self.plan {
            Some(plan) if self.estimator.deferred => plan.layout.active().count() - 1,
            _ => 0,
        }
    }

    fn pixel_memory(&self, pixel: u64) -> Option<PixelMemory<'_>> {
        pixel_state(self.plan.as_ref()?, pixel)
    }

    #[inline]
    fn li_pixel(
        &self,
        scene: &Scene,
        ray: &Ray,
        sampler: &mut PixelSampler,
        aov: &mut [f64],
        controls: &mut [f64],
        memory: Option<&mut PixelState>,
    ) -> Color {
        match memory {
            Some(state) => li_with(self, scene, ray, sampler, aov, controls, Some(state)),
            None => li_locked(self, scene, ray, sampler, aov, controls),
        }
    }

    fn fresh_pixel_state(&self) -> Option<PixelState> {
        Some(self.plan.as_ref()?.pools.as_ref()?.fresh())
    }

    fn pixel_slopes(&self, state: &mut PixelState, out: &mut [[f64; 3]]) {
        out.fill([0.0; 3]);
        let Some(plan) = &self.plan else {
            return;
        };
        with_estimator(plan, None, |est| {
            est.swap_pool(&mut state.pool);
            for (o, b) in out.iter_mut().zip(est.pool_slopes()) {
                *o = *b;
            }
            est.swap_pool(&mut state.pool);
        });
    }
}

/// Source of [`Plan::id`]s.
static PLAN_IDS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);

impl DmsSettings {
    /// Reads `dms`'s parameters, the estimator defaulting to `default_estimator` and
    /// `max_depth` to `default_max_depth` (`dms`: [`DEFAULT_ESTIMATOR`] and 2;
    /// integrators built on it, e.g. `irrcache`, choose their own).
    pub(crate) fn read(
        p: &mut Props<'_>,
        default_estimator: &str,
        default_max_depth: i64,
    ) -> SceneResult<Self> {
        let estimator = match p.string("estimator")? {
            None => ocv_estimators::registry::find(default_estimator).ok_or_else(|| {
                SceneError::at(
                    &p.node().loc,
                    format!("the estimator registry has no \"{default_estimator}\""),
                )
            })?,
            Some((name, node)) => ocv_estimators::registry::find(&name).ok_or_else(|| {
                SceneError::at(
                    node.attr("value").map_or(&node.loc, |a| &a.loc),
                    format!("unknown estimator \"{name}\""),
                )
                .hint(format!(
                    "choose one of: {} (light sampling alone: mis with bsdf_weight 0)",
                    ocv_estimators::registry::names()
                ))
            })?,
        };
        let bsdf_weight = p.float("bsdf_weight", 0.5)?;
        if !(0.0..=1.0).contains(&bsdf_weight) {
            return Err(SceneError::at(
                &p.node().loc,
                format!("bsdf_weight must be in [0, 1], got {bsdf_weight}"),
            ));
        }
        let lambda = p.float("lambda", 1.0)?;
        if lambda < 0.0 {
            return Err(SceneError::at(
                &p.node().loc,
                format!("lambda must be >= 0, got {lambda}"),
            ));
        }
        let light_weights = match p.string("light_weights")? {
            None => None,
            Some((text, node)) => {
                let loc = node.attr("value").map_or(&node.loc, |a| &a.loc);
                let ws = text
                    .split(|c: char| c == ',' || c.is_whitespace())
                    .filter(|t| !t.is_empty())
                    .map(|t| t.parse::<f64>().ok().filter(|w| w.is_finite() && *w >= 0.0))
                    .collect::<Option<Vec<f64>>>()
                    .ok_or_else(|| {
                        SceneError::at(
                            loc,
                            format!(
                                "light_weights \"{text}\" must be numbers >= 0, e.g. \"1, 2, 1\""
                            ),
                        )
                    })?;
                Some(ws)
            }
        };
        let (max_depth, rr_depth) = super::path::depth_props(p, default_max_depth)?;
        Ok(Self {
            estimator,
            spe: p.int("spe", 64, 1, 1 << 16)? as u32,
            bsdf_weight,
            light_weights,
            ocv: OcvOptions {
                lambda,
                penalise_intercept: p.bool("penalise_intercept", false)?,
                penalised_cv: p.bool("penalised_cv", false)?,
            },
            max_components: p.int("max_components", 8, 2, MAX_COMPONENTS as i64)? as usize,
            hide_emitters: p.bool("hide_emitters", false)?,
            max_depth,
            rr_depth,
            plan: None,
        })
    }

    /// Derives the light components and the layout from the scene's emitters.
    pub fn prepare_for(
        &mut self,
        geometry: &[crate::shape::Geometry],
        emitters: &[Emitter],
    ) -> Result<(), String> {
        let max_light_components = self
            .max_components
            .saturating_sub(1)
            .min(self.spe.saturating_sub(1) as usize)
            .max(1);
        let LightComponents {
            groups,
            point_lights,
        } = LightComponents::new(geometry, emitters, max_light_components);
        let m = 1 + groups.len();
        let mut weights = vec![0.0; m];
        let light_share = if groups.is_empty() {
            0.0
        } else {
            1.0 - self.bsdf_weight
        };
        weights[0] = if groups.is_empty() {
            1.0
        } else {
            self.bsdf_weight
        };
        match &self.light_weights {
            Some(lw) if lw.len() != groups.len() => {
                return Err(format!(
                    "dms: light_weights has {} entries, the scene has {} light components (after grouping)",
                    lw.len(),
                    groups.len()
                ))
            }
            Some(lw) => {
                let total: f64 = lw.iter().sum();
                if !(total > 0.0) {
                    return Err("dms: light_weights must have a positive sum".into());
                }
                for (w, l) in weights.iter_mut().skip(1).zip(lw) {
                    *w = light_share * l / total;
                }
            }
            None => {
                for w in weights.iter_mut().skip(1) {
                    *w = light_share / groups.len() as f64;
                }
            }
        }
        // One-technique estimators (`single`, `cs`) get every sample on the BSDF.
        if self.estimator.draws == Draws::One {
            weights.iter_mut().for_each(|w| *w = 0.0);
            weights[0] = 1.0;
        }
        let needed = weights.iter().filter(|w| **w > 0.0).count();
        // Fewer samples than components: each sample's component drawn at random, for the
        // estimators that allow it.
        let layout = if (self.spe as usize) < needed && self.estimator.random_draws {
            MixtureLayout::random(&weights, self.spe as usize)
        } else {
            MixtureLayout::new(&weights, self.spe as usize)
        }
        .map_err(|e| format!("dms: {e}"))?;
        let kind = self.estimator.make(&EstimatorOptions {
            ocv: self.ocv,
            technique: 0,
        });
        Estimator::new(kind, &layout)
            .map_err(|e| format!("dms with estimator {}: {e}", self.estimator.name))?;
        self.plan = Some(Plan {
            groups,
            point_lights,
            layout,
            kind,
            id: PLAN_IDS.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
            pools: None,
            emitting_spheres: emitting_spheres(geometry, emitters),
        });
        Ok(())
    }
}

/// Most components a plan can have (the densities of one sample live on the stack).
pub const MAX_COMPONENTS: usize = 64;

/// Most layouts a thread keeps an estimator for (adaptive weights change the layout from
/// one estimate to the next).
const LAYOUT_CACHE: usize = 64;

thread_local! {
    /// This thread's estimators for one plan: the plan's layout first, then the layouts
    /// adaptive weights asked for.
    static ESTIMATOR: RefCell<Option<(u64, Vec<Estimator>)>> = const { RefCell::new(None) };
}

/// Radiance arriving at `p` along the direction `d` (first hit: an emitter seen from its
/// front, or the environment), zero if something else is hit first.
fn incident(scene: &Scene, si: &Interaction, d: Vec3) -> Color {
    incident_at(scene, si, d, None)
}

/// [`incident`], the emitters seen from the point (`at`) when they were.
#[inline]
fn incident_at(scene: &Scene, si: &Interaction, d: Vec3, at: Option<&EmittersAt>) -> Color {
    trace_emission_at(scene, &Scene::spawn_ray(si.sp.p, si.sp.ng, d), at)
        .map_or(Color::ZERO, |(_, le, _)| le)
}

impl DmsSettings {
    /// The AOVs of `dms`: the mean fitted coefficients of the estimators that fit (OCV:
    /// intercept `b0` and β of every component but the last; cross-fitted OCV: β; optimal
    /// MIS: α of every component), as luminance. Components are `bsdf`, `light0`, ...
    pub fn aov_names(&self) -> Vec<String> {
        let Some(plan) = &self.plan else {
            return Vec::new();
        };
        let name = |j: usize| {
            if j == 0 {
                "bsdf".to_string()
            } else {
                format!("light{}", j - 1)
            }
        };
        let alphas = (0..plan.layout.components())
            .filter(|_| self.estimator.adapts)
            .map(|j| format!("alpha_{}", name(j)));
        let Some(fit) = self.estimator.fit else {
            return alphas.collect();
        };
        let active: Vec<usize> = plan.layout.active().collect();
        let coefficients = if fit.last {
            &active[..]
        } else {
            &active[..active.len().saturating_sub(1)]
        };
        let intercept = fit
            .intercept
            .then(|| format!("{}_b0", fit.prefix))
            .into_iter();
        intercept
            .chain(
                coefficients
                    .iter()
                    .map(|&j| format!("{}_{}_{}", fit.prefix, fit.symbol, name(j))),
            )
            .chain(alphas)
            .collect()
    }
}

/// Writes the last estimate's fitted coefficients (as luminance) into `aov`, in the order
/// of [`DmsSettings::aov_names`].
fn write_fit(est: &Estimator, aov: &mut [f64]) {
    if let Some(fit) = est.fit() {
        let lum = |c: &[f64; 3]| Color::from_array(*c).luminance();
        let mut out = aov.iter_mut();
        if let Some(b0) = fit.intercept {
            if let Some(o) = out.next() {
                *o = lum(&b0);
            }
        }
        for (o, c) in out.zip(fit.coefficients) {
            *o = lum(c);
        }
    }
}

/// Runs `f` with this thread's estimator for `plan` and the sample counts `counts` (the
/// plan's layout when `None`; built on first use, rebuilt when the plan changes; looked
/// up by counts, so choosing weights per estimate allocates only for counts not seen
/// lately); `None` when it cannot be built.
fn with_estimator<R>(
    plan: &Plan,
    counts: Option<&[usize]>,
    f: impl FnOnce(&mut Estimator) -> R,
) -> Option<R> {
    ESTIMATOR.with(|cell| {
        let mut cell = cell.borrow_mut();
        if cell.as_ref().is_none_or(|(k, _)| *k != plan.id) {
            *cell = Estimator::new(plan.kind, &plan.layout)
                .ok()
                .map(|e| (plan.id, vec![e]));
        }
        let (_, cache) = cell.as_mut()?;
        let counts = counts.unwrap_or_else(|| plan.layout.counts());
        let i = match cache.iter().position(|e| e.layout().counts() == counts) {
            Some(i) => i,
            None => {
                if cache.len() >= LAYOUT_CACHE {
                    cache.truncate(1);
                }
                let layout = MixtureLayout::from_counts(counts).ok()?;
                cache.push(Estimator::new(plan.kind, &layout).ok()?);
                cache.len() - 1
            }
        };
        Some(f(&mut cache[i]))
    })
}

/// Radiance along `ray`; the fitted coefficients go to `aov` (see
/// [`DmsSettings::aov_names`]) when it is not empty. A deferred estimator (`ocv-pixel`)
/// gives its estimate with slopes 0 here; see [`IntegratorPlugin::li_pixel`].
pub fn li(
    s: &DmsSettings,
    scene: &Scene,
    ray: &Ray,
    sampler: &mut PixelSampler,
    aov: &mut [f64],
) -> Color {
    li_locked(s, scene, ray, sampler, aov, &mut [])
}

/// [`li`] that locks the pixel's state for this sample alone, also writing a deferred
/// estimator's control deviations into `controls`.
fn li_locked(
    s: &DmsSettings,
    scene: &Scene,
    ray: &Ray,
    sampler: &mut PixelSampler,
    aov: &mut [f64],
    controls: &mut [f64],
) -> Color {
    let mut state = s
        .plan
        .as_ref()
        .and_then(|p| pixel_state(p, sampler.pixel()));
    li_with(s, scene, ray, sampler, aov, controls, state.as_deref_mut())
}

/// The radiance of a camera sample with the pixel's state (`None`: the plan keeps none),
/// also writing a deferred estimator's control deviations into `controls`.
fn li_with(
    s: &DmsSettings,
    scene: &Scene,
    ray: &Ray,
    sampler: &mut PixelSampler,
    aov: &mut [f64],
    controls: &mut [f64],
    state: Option<&mut PixelState>,
) -> Color {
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
    emitted + radiance_from(s, plan, scene, si, -ray.d, 0, sampler, state, aov, controls)
}

/// This pixel's state: the pooled estimators' pool, the adaptive ones' learner (`None`
/// when none is prepared: an empty pool every time and the plan's weights, so the result
/// never depends on which thread ran before).
pub(crate) fn pixel_state(plan: &Plan, pixel: u64) -> Option<PixelMemory<'_>> {
    plan.pools
        .as_ref()
        .and_then(|p| p.get(pixel as usize))
        .map(|m| m.lock().unwrap_or_else(|e| e.into_inner()))
}

/// The radiance a path leaving the vertex `si` towards `wo_world` (world, unit) carries,
/// without what `si` emits: the mixture estimate at every vertex from `si` (at `depth`; 0
/// is the camera ray's hit, which uses the pixel's first pool and writes `aov` and
/// `controls`) on, up to `max_depth`.
#[allow(
    clippy::too_many_arguments,
    reason = "a path's context: the settings, the vertex and the pixel's state"
)]
pub(crate) fn radiance_from(
    s: &DmsSettings,
    plan: &Plan,
    scene: &Scene,
    mut si: Interaction,
    mut wo_world: Vec3,
    mut depth: u32,
    sampler: &mut PixelSampler,
    mut state: Option<&mut PixelState>,
    aov: &mut [f64],
    controls: &mut [f64],
) -> Color {
    let mut result = Color::ZERO;
    let mut throughput = Color::splat(1.0);
    while !last_vertex(s.max_depth, depth) {
        let bsdf = &scene.bsdfs[scene.shapes[si.shape].bsdf];
        let at = si.shading_point();
        let wo = si.frame.to_local(wo_world);
        // The next vertex only adds what it emits: Dirac lobes are followed once with
        // their full weight (the mixture cannot hold them).
        let ends = last_vertex(s.max_depth, depth + 1);
        if ends {
            bsdf.delta_lobes(&at, wo, &mut |wi, w| {
                result += throughput * w * incident(scene, &si, si.frame.to_world(wi));
            });
        }
        let mut continuation = None;
        if !bsdf.is_delta() {
            let first = depth == 0;
            let direct = shade(
                s,
                plan,
                scene,
                bsdf,
                &si,
                wo,
                sampler,
                state.as_deref_mut(),
                first,
                if first { &mut *aov } else { &mut [] },
                if first { &mut *controls } else { &mut [] },
                (!ends).then_some(&mut continuation),
            );
            result += throughput * direct;
        }
        if ends {
            break;
        }
        // Global illumination: one BSDF sample continues the path — the estimate's first
        // BSDF draw, whose ray is already traced, else (no BSDF slot drawn, Dirac BSDF) a
        // draw of its own. Light it reaches directly through a non-Dirac lobe is already
        // in the mixture estimate above; through a Dirac lobe it is not, and is added.
        // `Some(None)`: the estimate's first BSDF draw failed, and the path ends.
        let continuation = match continuation {
            Some(c) => c,
            None => {
                let u1 = sampler.next_1d();
                let u2 = sampler.next_2d();
                bsdf.sample(&at, wo, u1, u2).map(|bs| Continuation {
                    bs,
                    d: si.frame.to_world(bs.wi),
                    reached: None,
                })
            }
        };
        let Some(Continuation { bs, d, reached }) = continuation else {
            break;
        };
        throughput *= bs.weight;
        let reached =
            reached.unwrap_or_else(|| trace(scene, &Scene::spawn_ray(si.sp.p, si.sp.ng, d)));
        if bs.delta {
            if let Some((_, le)) = reached.emission {
                result += throughput * le;
            }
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

/// The BSDF sample that continues a path from a vertex, and what its ray reached when the
/// estimate already traced it.
pub(crate) struct Continuation {
    bs: crate::bsdf::BsdfSample,
    d: Vec3,
    reached: Option<super::emitter_sampling::RayHit>,
}

/// Direct lighting at the non-Dirac shading point `si` with `bsdf` (the surface's, or
/// another one standing in for it, e.g. `irrcache`'s white Lambertian) seen from `wo`
/// (local): point
/// lights by one shadow ray each, plus one estimate of `spe` mixture samples. The camera
/// ray's hit (`first`) uses the pixel's state (pool, learned weights) and writes the AOVs
/// and deferred controls; deeper vertices of a path use the pixel's second pool
/// ([`PixelState::indirect`]) and the plan's weights. With `continuation`, the first
/// BSDF-component draw is kept there (with its traced ray when non-Dirac) to continue the
/// path (`Some(None)` when that draw failed; left `None` when no BSDF slot was drawn).
#[allow(
    clippy::too_many_arguments,
    reason = "one call site; the shading point's context, not a concept to bundle"
)]
pub(crate) fn shade(
    s: &DmsSettings,
    plan: &Plan,
    scene: &Scene,
    bsdf: &crate::bsdf::Bsdf,
    si: &Interaction,
    wo: Vec3,
    sampler: &mut PixelSampler,
    mut state: Option<&mut PixelState>,
    first: bool,
    aov: &mut [f64],
    controls: &mut [f64],
    mut continuation: Option<&mut Option<Option<Continuation>>>,
) -> Color {
    let at = si.shading_point();
    let mut result = Color::ZERO;
    // Point lights: one shadow ray each.
    for &l in &plan.point_lights {
        if let Some(ds) = scene.emitters[l].sample_direction(&scene.geometry, si.sp.p, [0.5, 0.5]) {
            if scene.unoccluded(si.sp.p, si.sp.ng, &ds) {
                result += bsdf.eval(&at, wo, si.frame.to_local(ds.d)) * ds.weight;
            }
        }
    }

    let m = plan.layout.components();
    // Adaptive weights: the sample counts the pixel's earlier samples ask for.
    // Scratch of the plan's m components (ArrayVec: nothing beyond m is zeroed per call;
    // zeroing MAX_COMPONENTS-entry arrays was 4.7% of a `dms` render's instructions).
    let mut counts = ArrayVec::<usize, MAX_COMPONENTS>::new();
    counts.extend(std::iter::repeat_n(0, m));
    let adapted = state
        .as_deref()
        .filter(|_| first)
        .and_then(|st| st.alpha.as_ref())
        .is_some_and(|learner| {
            let mut w = ArrayVec::<f64, MAX_COMPONENTS>::new();
            w.extend(std::iter::repeat_n(0.0, m));
            learner.weights(&mut w);
            MixtureLayout::counts_into(&w, plan.layout.samples(), &mut counts).is_ok()
        });
    let estimate = with_estimator(plan, adapted.then_some(&counts[..]), |est| {
        // The pixel's pool goes in at `finish_with_pool` (the samples do not read it);
        // without a pixel state a pooled estimator fits on an empty one.
        if state.is_none() && s.estimator.pooled {
            est.reset_pool();
        }
        let mut learner = state
            .as_deref_mut()
            .filter(|_| first)
            .and_then(|st| st.alpha.take());
        // Correlated sampling: the correlated function's integral at this shading point.
        let control = s.estimator.needs_control;
        let rho = if control {
            bsdf.diffuse_reflectance(&at, wo) * std::f64::consts::FRAC_1_PI
        } else {
            Color::ZERO
        };
        if control {
            est.set_control_integral(
                (rho * super::control::light_integral(scene, si.sp.p, si.frame.n)).to_array(),
            );
        }
        let mut pdfs = ArrayVec::<f64, MAX_COMPONENTS>::new();
        pdfs.extend(std::iter::repeat_n(0.0, m));
        // The shading samples' numbers: a random layout picks the component with one more
        // number; always three more per sample (common random numbers across estimators).
        // Every technique's samples of all the pixel's camera samples are one stratified
        // set, when its count is the same for all of them; not for a random layout, nor
        // for weights the pixel learns: then each sample has its own dimensions, stratified
        // across the camera samples (one set of all the samples, techniques mixed, was
        // 1.5× worse for `mis-adapt` on checkers: no technique's samples stratified).
        let spe = est.layout().samples();
        // The light groups seen from this point: their sphere lights' cones once for all
        // its samples (one sample gains nothing by it).
        // (Filled in place: an `if` returning the array moved all of it.)
        let mut groups_at = GroupsAt::new(&plan.groups, si.sp.p);
        let mut emitters_at = EmittersAt::new();
        let mut seen = false;
        if spe > 1 {
            let p = si.sp.p;
            groups_at.see(scene);
            if let Some(s) = &plan.emitting_spheres {
                seen = emitters_at.see(scene, s, p);
            }
        }
        let emitters_at = seen.then_some(&emitters_at);
        // What the BSDF evaluates as here (a blend of weight 0 or 1: its nested BSDF).
        let evaluated = bsdf.at_point(&at);
        let random = est.layout().is_random();
        let per_sample = if random { 4 } else { 3 };
        let by_technique = !(random || (s.estimator.adapts && first));
        let techniques = est.layout().components().min(MAX_COMPONENTS);
        // The technique of sample i and its first sample (the layout is component by
        // component).
        let (mut tech, mut tech_first) = (0, 0);
        // Each sample its own dimensions (stratified across the camera samples) unless
        // `by_technique`: then the group of the technique's samples.
        let mut group = None;
        for i in 0..spe {
            // The technique's sample count, read from the layout (not copied: `est` is
            // borrowed mutably below).
            let count = |tech: usize| est.layout().counts()[tech];
            while by_technique && tech < techniques && i >= tech_first + count(tech) {
                tech_first += count(tech);
                tech += 1;
                group = None;
            }
            if by_technique && i == tech_first && tech < techniques {
                group = sampler.draw_group(count(tech) as u32, (per_sample * tech_first) as u32);
            }
            let member = (i - tech_first) as u32;
            let mut slot = sampler.group_member(group.as_ref(), member, (per_sample * i) as u32);
            let t = est.layout().technique(i, || slot.next_1d());
            let u1 = slot.next_1d();
            let u2 = slot.next_2d();
            // The first BSDF draw continues the path (when asked): traced here once.
            let mut keep = false;
            // The BSDF's value and density at its own sample, where the sample says it is
            // its `eval_pdf` there (`Bsdf::sample_is_eval_pdf`): `weight · pdf` is the value
            // to rounding, so the direction is not evaluated again.
            let mut sampled = None;
            let dir = if t == 0 {
                let b = bsdf.sample(&at, wo, u1, u2);
                // Only the first BSDF slot, failed or not: taking the first draw that
                // succeeds would continue paths more often than one draw does (bias).
                if let Some(c) = continuation.as_deref_mut() {
                    if c.is_none() {
                        *c = Some(b.map(|b| Continuation {
                            bs: b,
                            d: si.frame.to_world(b.wi),
                            reached: None,
                        }));
                        keep = b.is_some_and(|b| !b.delta);
                    }
                }
                let b = b.filter(|b| !b.delta);
                if bsdf.sample_is_eval_pdf() {
                    sampled = b.map(|b| (b.weight * b.pdf, b.pdf));
                }
                b.map(|b| si.frame.to_world(b.wi))
            } else {
                groups_at
                    .sample_direction(scene, t - 1, u1, u2)
                    .map(|ds| ds.d)
            };
            let Some(d) = dir else {
                // A failed draw: a null sample of its technique.
                pdfs[..m].fill(0.0);
                est.add(&Sample::new([0.0; 3], t, &pdfs[..m]));
                if let Some(l) = learner.as_mut() {
                    l.add([0.0; 3], &pdfs[..m], est.layout().alphas());
                }
                continue;
            };
            let (fb, pdf_bsdf) = match sampled {
                Some(kept) => kept,
                None => evaluated.eval_pdf(&at, wo, si.frame.to_local(d)),
            };
            let f = if fb.is_black() {
                Color::ZERO
            } else if let (true, Some(Some(Some(c)))) = (keep, continuation.as_deref_mut()) {
                let reached = trace(scene, &Scene::spawn_ray(si.sp.p, si.sp.ng, d));
                let le = reached.emission.map_or(Color::ZERO, |(_, le)| le);
                c.reached = Some(reached);
                fb * le
            } else {
                fb * incident_at(scene, si, d, emitters_at)
            };
            pdfs[0] = pdf_bsdf;
            for c in 0..plan.groups.len() {
                pdfs[1 + c] = groups_at.pdf(scene, c, d);
            }
            let g = if control && !rho.is_black() {
                rho * super::control::light_value(scene, si.sp.p, si.frame.n, d)
            } else {
                Color::ZERO
            };
            est.add(&Sample::new(f.to_array(), t, &pdfs[..m]).with_control(g.to_array()));
            if let Some(l) = learner.as_mut() {
                l.add(f.to_array(), &pdfs[..m], est.layout().alphas());
            }
        }
        sampler.skip((per_sample * spe) as u32);
        let finished = match state.as_deref_mut() {
            Some(st) => est.finish_with_pool(st.pool_at(first)),
            None => est.finish(),
        };
        let value = finished.ok().map(|e| Color::from_array(e.value));
        if value.is_some() {
            for (o, c) in controls.iter_mut().zip(est.controls()) {
                *o = *c;
            }
        }
        if let (Some(st), Some(mut l)) = (state, learner) {
            l.end_estimate();
            st.alpha = Some(l);
        }
        if !aov.is_empty() {
            write_fit(est, aov);
            if s.estimator.adapts {
                // The weights this estimate used, after the fitted coefficients.
                let skip = aov.len().saturating_sub(m);
                for (o, a) in aov[skip..].iter_mut().zip(est.layout().alphas()) {
                    *o = *a;
                }
            }
        }
        value
    });
    result + estimate.flatten().unwrap_or(Color::ZERO)
}
