//! Integrators: compute the radiance arriving along a camera ray.
//!
//! One integrator = one file (its settings type implementing [`IntegratorPlugin`]: its
//! parameter table, `from_props`, `li`) plus one line in the `integrators!` registry below,
//! which generates the [`Integrator`] enum (enum dispatch per camera sample), its plugin
//! names ([`INTEGRATOR_TYPES`]) and its construction from XML. The scene does not own an
//! integrator: [`Integrator::from_scene`] builds the one its file names, and
//! [`Integrator::build`] any other, both prepared for that scene (as Mitsuba's
//! `mi.render(scene, integrator=...)`).

pub mod control;
pub mod direct;
pub mod dms;
pub mod emitter_sampling;
pub mod irrcache;
pub mod lights;
pub mod moment;
pub mod path;
pub mod volpath;

use std::sync::atomic::AtomicBool;

use crate::math::{Color, Ray};
use crate::sampler::PixelSampler;
use crate::scene::props::Props;
use crate::scene::xml::{Attr, Node};
use crate::scene::{Interaction, Scene, SceneError, SceneResult};

pub use direct::DirectSettings;
pub use dms::{DmsSettings, PixelMemory, PixelState};
pub use irrcache::IrrcacheSettings;
pub use moment::MomentSettings;
pub use path::PathSettings;
pub use volpath::VolpathSettings;

/// The first hit of a camera ray and the emitted radiance seen there (unless emitters are
/// hidden); `Err` with the environment's radiance (or black) when the ray leaves the scene.
/// With `hide_emitters` the ray passes through area emitters, as Mitsuba's
/// `skip_area_emitters` (Mitsuba ≥ 3.6), and the environment is black.
pub fn camera_hit(
    scene: &Scene,
    ray: &Ray,
    hide_emitters: bool,
) -> Result<(Interaction, Color), Color> {
    let Some(si) = scene.intersect(ray) else {
        return Err(match (scene.environment, hide_emitters) {
            (Some(e), false) => scene.emitters[e].eval(None, ray.d),
            _ => Color::ZERO,
        });
    };
    if hide_emitters {
        return skip_area_emitters(scene, si, ray.d)
            .map(|si| (si, Color::ZERO))
            .ok_or(Color::ZERO);
    }
    let emitted = match scene.shapes[si.shape].emitter {
        Some(e) => scene.emitters[e].eval(Some(&si.sp.ns), ray.d),
        None => Color::ZERO,
    };
    Ok((si, emitted))
}

/// The first surface that is not an area emitter along the ray along `d` that reached
/// `si` (Mitsuba's `skip_area_emitters`); `None` when the ray leaves the scene.
pub fn skip_area_emitters(
    scene: &Scene,
    mut si: Interaction,
    d: crate::math::Vec3,
) -> Option<Interaction> {
    // Bounded: a ray through many stacked emitters gives up as if it had left.
    for _ in 0..MAX_SKIPPED_EMITTERS {
        if scene.shapes[si.shape].emitter.is_none() {
            return Some(si);
        }
        si = scene.intersect(&Scene::spawn_ray(si.sp.p, si.sp.ng, d))?;
    }
    None
}

/// Most area emitters a camera ray passes through with `hide_emitters`.
const MAX_SKIPPED_EMITTERS: usize = 256;

/// What every integrator plugin provides.
pub trait IntegratorPlugin: Sized {
    /// The Mitsuba plugin name (`type="..."`).
    const NAME: &'static str;
    /// Reads the plugin's parameters (every one it does not read is an error).
    fn from_props(p: &mut Props<'_>) -> SceneResult<Self>;
    /// Derives what it needs from the scene it will render (e.g. light groups).
    fn prepare(&mut self, _scene: &Scene) -> Result<(), String> {
        Ok(())
    }
    /// Radiance along `ray`, writing one value per AOV into `aov` when it is not empty
    /// (entries stay NaN for samples without one, e.g. a ray that leaves the scene).
    fn li(&self, scene: &Scene, ray: &Ray, sampler: &mut PixelSampler, aov: &mut [f64]) -> Color;
    /// Names of its auxiliary per-pixel outputs (AOVs).
    fn aov_names(&self) -> Vec<String> {
        Vec::new()
    }
    /// Shading samples per camera sample at the first hit (SPE of `dms`, emitter plus
    /// BSDF samples of `direct` and `path`): what equal-sample comparisons count.
    fn shading_samples(&self) -> u32;
    /// Deferred per-pixel corrections (pixel-pooled estimators, `ocv-pixel`): how many
    /// control values [`li_pixel`](Self::li_pixel) writes per sample (0: none).
    fn deferred_controls(&self) -> usize {
        0
    }
    /// What pixel `pixel` carries from one camera sample to the next (the pooled
    /// estimators' fits, the adaptive ones' weights), locked for the caller. The render
    /// loop holds it over the pixel's samples of a pass and hands it to every
    /// [`li_pixel`](Self::li_pixel): one lock per pixel and pass instead of one per
    /// camera sample. `None` (the default) where the integrator keeps nothing per pixel.
    fn pixel_memory(&self, _pixel: u64) -> Option<PixelMemory<'_>> {
        None
    }
    /// What the render loop calls per camera sample: [`li`](Self::li), also writing the
    /// sample's deferred control values into `controls` (`deferred_controls()` of them,
    /// left 0 where it has none), with the pixel's [`pixel_memory`](Self::pixel_memory)
    /// when the caller holds it (`None`: the integrator locks the pixel itself if it
    /// keeps state). The render loop adds `Σ_k slope_k · control_k` with the pixel's
    /// [`pixel_slopes`](Self::pixel_slopes) once every sample of the pixel in the pass
    /// is in.
    #[allow(
        clippy::too_many_arguments,
        reason = "li's arguments, the deferred controls and the pixel's memory"
    )]
    fn li_pixel(
        &self,
        scene: &Scene,
        ray: &Ray,
        sampler: &mut PixelSampler,
        aov: &mut [f64],
        _controls: &mut [f64],
        _memory: Option<&mut PixelState>,
    ) -> Color {
        self.li(scene, ray, sampler, aov)
    }
    /// A pixel's state before its first sample (what [`pixel_memory`](Self::pixel_memory)
    /// holds then), for a caller that keeps it itself: a pass marked last
    /// ([`crate::render::Pass::last`]) renders each pixel with one of its own instead of
    /// the plan's. `None` where the integrator keeps nothing per pixel.
    fn fresh_pixel_state(&self) -> Option<PixelState> {
        None
    }
    /// The slopes of a pixel's deferred controls (RGB, `deferred_controls()` of them),
    /// from its state after its samples of a pass.
    fn pixel_slopes(&self, _state: &mut PixelState, _out: &mut [[f64; 3]]) {}
    /// Called by the render loop before the samples of a pass of random stream `stream`,
    /// on the pass's worker threads (e.g. `irrcache` fills its cache there, once per
    /// stream); it should stop early when `cancel` is set.
    fn begin_pass(&self, _scene: &Scene, _stream: u64, _cancel: &AtomicBool) {}
    /// A line on what it did, printed after a render (e.g. `irrcache`'s statistics).
    fn report(&self) -> Option<String> {
        None
    }
}

macro_rules! integrators {
    ($($(#[$doc:meta])* $variant:ident($settings:ty)),* $(,)?) => {
        /// A configured integrator, prepared for one scene.
        #[derive(Debug, Clone, PartialEq)]
        #[allow(
            clippy::large_enum_variant,
            reason = "one per render, matched once per camera sample: boxing would add a pointer chase"
        )]
        pub enum Integrator {
            $($(#[$doc])* $variant($settings)),*
        }

        /// Every integrator's plugin name.
        pub const INTEGRATOR_TYPES: &[&str] = &[$(<$settings as IntegratorPlugin>::NAME),*];

        impl Integrator {
            /// Radiance along `ray`, also writing one value per AOV into `aov` when it is
            /// not empty.
            #[inline]
            pub fn li_aov(
                &self,
                scene: &Scene,
                ray: &Ray,
                sampler: &mut PixelSampler,
                aov: &mut [f64],
            ) -> Color {
                match self {
                    $(Self::$variant(s) => s.li(scene, ray, sampler, aov),)*
                }
            }

            /// How many deferred control values a sample carries (see
            /// [`IntegratorPlugin::deferred_controls`]; 0 for most integrators).
            pub fn deferred_controls(&self) -> usize {
                match self {
                    $(Self::$variant(s) => s.deferred_controls(),)*
                }
            }

            /// See [`IntegratorPlugin::pixel_memory`].
            #[inline]
            pub fn pixel_memory(&self, pixel: u64) -> Option<PixelMemory<'_>> {
                match self {
                    $(Self::$variant(s) => s.pixel_memory(pixel),)*
                }
            }

            /// See [`IntegratorPlugin::li_pixel`].
            #[inline]
            #[allow(
                clippy::too_many_arguments,
                reason = "li's arguments, the deferred controls and the pixel's memory"
            )]
            pub fn li_pixel(
                &self,
                scene: &Scene,
                ray: &Ray,
                sampler: &mut PixelSampler,
                aov: &mut [f64],
                controls: &mut [f64],
                memory: Option<&mut PixelState>,
            ) -> Color {
                match self {
                    $(Self::$variant(s) => s.li_pixel(scene, ray, sampler, aov, controls, memory),)*
                }
            }

            /// See [`IntegratorPlugin::fresh_pixel_state`].
            pub fn fresh_pixel_state(&self) -> Option<PixelState> {
                match self {
                    $(Self::$variant(s) => s.fresh_pixel_state(),)*
                }
            }

            /// See [`IntegratorPlugin::pixel_slopes`].
            pub fn pixel_slopes(&self, state: &mut PixelState, out: &mut [[f64; 3]]) {
                match self {
                    $(Self::$variant(s) => s.pixel_slopes(state, out),)*
                }
            }

            /// See [`IntegratorPlugin::begin_pass`].
            pub fn begin_pass(&self, scene: &Scene, stream: u64, cancel: &AtomicBool) {
                match self {
                    $(Self::$variant(s) => s.begin_pass(scene, stream, cancel),)*
                }
            }

            /// See [`IntegratorPlugin::report`].
            pub fn report(&self) -> Option<String> {
                match self {
                    $(Self::$variant(s) => s.report(),)*
                }
            }

            /// Names of the auxiliary per-pixel outputs of [`li_aov`](Self::li_aov).
            pub fn aov_names(&self) -> Vec<String> {
                match self {
                    $(Self::$variant(s) => s.aov_names(),)*
                }
            }

            /// Shading samples per camera sample at the first hit (at least 1).
            pub fn shading_samples(&self) -> u32 {
                match self {
                    $(Self::$variant(s) => s.shading_samples().max(1),)*
                }
            }

            /// Plugin name.
            pub fn name(&self) -> &'static str {
                match self {
                    $(Self::$variant(_) => <$settings as IntegratorPlugin>::NAME,)*
                }
            }

            fn prepare(&mut self, scene: &Scene) -> Result<(), String> {
                match self {
                    $(Self::$variant(s) => s.prepare(scene),)*
                }
            }

            fn parse(kind: &str, p: &mut Props<'_>) -> SceneResult<Option<Self>> {
                $(if kind == <$settings as IntegratorPlugin>::NAME {
                    return Ok(Some(Self::$variant(<$settings>::from_props(p)?)));
                })*
                Ok(None)
            }
        }
    };
}

integrators! {
    /// Mitsuba's `direct`.
    Direct(DirectSettings),
    /// The paper's deterministic-mixture integrator with any estimator.
    Dms(DmsSettings),
    /// Mitsuba's `path` (global illumination).
    Path(PathSettings),
    /// Mitsuba's `volpath` on surfaces: shadow rays through masks and thin sheets.
    Volpath(VolpathSettings),
    /// Irradiance caching with the paper's estimators.
    Irrcache(IrrcacheSettings),
    /// Mitsuba's `moment`: a nested integrator and its second moment.
    Moment(MomentSettings),
}

impl Integrator {
    /// Radiance along `ray`.
    #[inline]
    pub fn li(&self, scene: &Scene, ray: &Ray, sampler: &mut PixelSampler) -> Color {
        self.li_aov(scene, ray, sampler, &mut [])
    }

    /// The integrator `<integrator>` element `n` describes, prepared for `scene`; errors
    /// point into the file.
    pub fn from_node(n: &Node, scene: &Scene) -> SceneResult<Self> {
        let mut integrator = Self::from_node_unprepared(n)?;
        integrator
            .prepare(scene)
            .map_err(|e| SceneError::at(&n.loc, e))?;
        Ok(integrator)
    }

    /// Prepares an integrator read by [`from_node_unprepared`](Self::from_node_unprepared)
    /// (a nested one) for `scene`.
    pub fn prepare_for(&mut self, scene: &Scene) -> Result<(), String> {
        self.prepare(scene)
    }

    /// The integrator `<integrator>` element `n` describes, not yet prepared for a scene.
    pub fn from_node_unprepared(n: &Node) -> SceneResult<Self> {
        let t = n.required("type")?;
        let mut p = Props::new(n)?;
        let integrator = Self::parse(&t.value, &mut p)?.ok_or_else(|| {
            SceneError::at(&t.loc, format!("unknown integrator type \"{}\"", t.value)).hint(
                format!(
                    "supported integrators: {}; override the scene's with --integrator TYPE",
                    INTEGRATOR_TYPES.join(", ")
                ),
            )
        })?;
        p.finish()?;
        Ok(integrator)
    }

    /// The integrator the scene's file names (or the command line's `--integrator`, which
    /// replaced it at load time), prepared for `scene`; Mitsuba's default, `direct`, when
    /// there is none.
    pub fn from_scene(scene: &Scene) -> SceneResult<Self> {
        match &scene.integrator_node {
            Some(n) => Self::from_node(n, scene),
            None => Ok(Self::Direct(DirectSettings::default())),
        }
    }

    /// An integrator of plugin `kind` with `params` (name, value; the value is parsed as
    /// the parameter's type), prepared for `scene`: what `--integrator kind --param k=v`
    /// builds, without reloading anything.
    pub fn build(scene: &Scene, kind: &str, params: &[(String, String)]) -> SceneResult<Self> {
        Self::from_node(&synthetic_node(&scene.root_loc, kind, params), scene)
    }
}

/// An `<integrator>` element made from a type name and `name=value` parameters (the values
/// are typed by the plugin that reads them), located at `loc`.
pub fn synthetic_node(
    loc: &crate::scene::source::Loc,
    kind: &str,
    params: &[(String, String)],
) -> Node {
    let attr = |name: &str, value: &str| Attr {
        name: name.into(),
        value: value.into(),
        loc: loc.clone(),
    };
    Node {
        tag: "integrator".into(),
        attrs: vec![attr("type", kind)],
        children: params
            .iter()
            .map(|(k, v)| Node {
                tag: "cli".into(),
                attrs: vec![attr("name", k), attr("value", v)],
                children: Vec::new(),
                loc: loc.clone(),
            })
            .collect(),
        loc: loc.clone(),
    }
}
