//! Emitters: `area` (on any shape, one-sided), `point`, `spot`, `directional`, and the
//! environments `constant` and `envmap`.
//!
//! Every emitter samples a direction from a reference point and gives the exact
//! solid-angle density of that sampling for a direction that reaches it, so that the
//! mixture estimators can weigh every sample by every component.

pub mod area;
pub mod constant;
pub mod directional;
pub mod envmap;
pub mod point;
pub mod spot;

use crate::math::{Color, Vec3};
use crate::scene::load::Loader;
use crate::scene::props::Props;
use crate::scene::SceneResult;
use crate::shape::{Geometry, SurfaceNormals};

pub use area::AreaLight;
pub use constant::ConstantLight;
pub use directional::DirectionalLight;
pub use envmap::EnvmapLight;
pub use point::PointLight;
pub use spot::SpotLight;

/// Builds an emitter that stands on its own (not on a shape) from its parameters (nested
/// textures come from the loader).
pub type EmitterFn = for<'a> fn(&mut Loader<'a>, &mut Props<'a>) -> SceneResult<Emitter>;

/// The registry of emitters declared at the top level: one line per plugin (name, the
/// `from_props` in its file). `area` emitters are built by their shape
/// ([`AreaLight::from_props`]).
pub const TOP_EMITTERS: &[(&str, EmitterFn)] = &[
    ("point", |_, p| point::from_props(p)),
    ("spot", spot::from_props),
    ("directional", |_, p| directional::from_props(p)),
    ("constant", |_, p| constant::from_props(p)),
    ("envmap", |_, p| envmap::from_props(p)),
];

/// Every emitter's plugin name.
pub fn emitter_types() -> Vec<&'static str> {
    std::iter::once("area")
        .chain(TOP_EMITTERS.iter().map(|(n, _)| *n))
        .collect()
}

/// A direction sampled towards an emitter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DirectionSample {
    /// Unit direction from the reference point towards the emitter.
    pub d: Vec3,
    /// Distance to the sampled point (infinite for environments).
    pub dist: f64,
    /// The sampled point (unused for environments).
    pub p: Vec3,
    /// The surface normal there (zero for point lights and environments).
    pub n: Vec3,
    /// Solid-angle density (1 for delta emitters).
    pub pdf: f64,
    /// Emitted radiance (intensity / dist² for point lights) divided by `pdf`, ignoring
    /// occlusion; zero when the point is seen from the back.
    pub weight: Color,
    /// A Dirac emitter (point, spot, directional): no density, cannot be hit.
    pub delta: bool,
}

/// Every emitter (enum dispatch).
#[derive(Debug, Clone, PartialEq)]
pub enum Emitter {
    /// Area light on a shape.
    Area(AreaLight),
    /// Point light.
    Point(PointLight),
    /// Spot light.
    Spot(SpotLight),
    /// Directional light.
    Directional(DirectionalLight),
    /// Uniform environment.
    Constant(ConstantLight),
    /// Image-based environment.
    Envmap(EnvmapLight),
}

impl Emitter {
    /// An environment (seen by rays that leave the scene; one per scene).
    pub fn is_environment(&self) -> bool {
        matches!(self, Self::Constant(_) | Self::Envmap(_))
    }

    /// Samples a direction from `p`.
    pub fn sample_direction(
        &self,
        shapes: &[Geometry],
        p: Vec3,
        u: [f64; 2],
    ) -> Option<DirectionSample> {
        match self {
            Self::Area(e) => e.sample_direction(&shapes[e.shape], p, u),
            Self::Point(e) => e.sample_direction(p),
            Self::Spot(e) => e.sample_direction(p),
            Self::Directional(e) => Some(e.sample_direction()),
            Self::Constant(e) => e.sample_direction(u),
            Self::Envmap(e) => e.sample_direction(u),
        }
    }

    /// Density of `sample_direction` from `p` producing the direction that reaches this
    /// emitter at `q` (an environment: `q` is ignored, `d` is used).
    pub fn pdf_direction(
        &self,
        shapes: &[Geometry],
        p: Vec3,
        d: Vec3,
        q: Option<&SurfaceNormals>,
    ) -> f64 {
        match self {
            Self::Area(e) => q.map_or(0.0, |q| e.pdf_direction(&shapes[e.shape], p, q)),
            Self::Point(_) | Self::Spot(_) | Self::Directional(_) => 0.0,
            Self::Constant(_) => constant::pdf(d),
            Self::Envmap(e) => e.pdf(d),
        }
    }

    /// Radiance arriving along `d` (pointing away from the emitter towards the viewer is
    /// `-d`) from the point of shading normal `n` on an area light (its radiance is
    /// uniform: the normal is all it needs of the point), or from the environment.
    pub fn eval(&self, n: Option<&Vec3>, d: Vec3) -> Color {
        match self {
            Self::Area(e) => n.map_or(Color::ZERO, |n| e.eval(*n, d)),
            Self::Point(_) | Self::Spot(_) | Self::Directional(_) => Color::ZERO,
            Self::Constant(e) => e.radiance,
            Self::Envmap(e) => e.radiance(d),
        }
    }

    /// True for emitters that cannot be hit by a ray (point, spot and directional
    /// lights).
    pub fn is_delta(&self) -> bool {
        matches!(self, Self::Point(_) | Self::Spot(_) | Self::Directional(_))
    }

    /// Short name (Mitsuba plugin name).
    pub fn name(&self) -> &'static str {
        match self {
            Self::Area(_) => "area",
            Self::Point(_) => "point",
            Self::Spot(_) => "spot",
            Self::Directional(_) => "directional",
            Self::Constant(_) => "constant",
            Self::Envmap(_) => "envmap",
        }
    }
}
