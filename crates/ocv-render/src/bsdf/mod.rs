//! BSDFs in Mitsuba 3's conventions, in the local shading frame (z = shading normal).
//!
//! Directions follow the literature: `wo` points towards the viewer, `wi` towards the light
//! (the sampled direction). As in Mitsuba, `eval` **includes the cosine** `|cos θ_wi|`, and
//! `sample` returns the weight `eval / pdf`.

pub mod fresnel;
pub mod microfacet;
pub mod perturb;
pub mod presets;

use crate::math::{Color, Vec3};
use crate::scene::load::Loader;
use crate::scene::props::Props;
use crate::scene::SceneResult;

/// Where a BSDF is evaluated: the texture coordinates and the surface's differential
/// geometry, in the local shading frame (z = shading normal, x along `dp/du` projected,
/// as Mitsuba's `sh_frame`). Textures read `uv`; bump and normal maps (`bumpmap`,
/// `normalmap`) also read the derivatives and the geometric normal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShadingPoint {
    /// Texture coordinates.
    pub uv: [f64; 2],
    /// `dp/du` in the local frame (not normalised: bump maps need its length).
    pub dpdu: Vec3,
    /// `dp/dv` in the local frame.
    pub dpdv: Vec3,
    /// The geometric normal in the local frame (unit).
    pub ng: Vec3,
}

impl ShadingPoint {
    /// A flat point at `uv` whose frame is the (u, v) parameterisation itself (`dp/du` = x,
    /// `dp/dv` = y, no shading-normal tilt): what a test of a BSDF alone uses.
    pub fn flat(uv: [f64; 2]) -> Self {
        Self {
            uv,
            dpdu: Vec3::new(1.0, 0.0, 0.0),
            dpdv: Vec3::new(0.0, 1.0, 0.0),
            ng: Vec3::new(0.0, 0.0, 1.0),
        }
    }
}

/// A sampled direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BsdfSample {
    /// Direction towards the light (local frame).
    pub wi: Vec3,
    /// `f · |cos θ_wi| / pdf`.
    pub weight: Color,
    /// Solid-angle density (meaningless for delta lobes).
    pub pdf: f64,
    /// Drawn from a Dirac lobe.
    pub delta: bool,
    /// Drawn from a *null* lobe, which lets the ray through unchanged (`wi = −wo`, also
    /// `delta`): a mask's hole, a thin sheet's transmission (Mitsuba's `BSDFFlags::Null`).
    /// `volpath` does not count such a crossing as a bounce.
    pub null: bool,
}

/// A non-Dirac sample of direction `wi` drawn with density `pdf`, weighted `value / pdf`;
/// `None` (a failed draw) when the density vanishes or the weight is not finite.
pub(crate) fn smooth_sample(wi: Vec3, pdf: f64, value: Color) -> Option<BsdfSample> {
    if !(pdf > 0.0) {
        return None;
    }
    let weight = value / pdf;
    weight.is_finite().then_some(BsdfSample {
        wi,
        weight,
        pdf,
        delta: false,
        null: false,
    })
}

/// `x`, or 0 when it is not finite (a density or value at a degenerate configuration).
#[inline]
pub(crate) fn finite_or_zero(x: f64) -> f64 {
    if x.is_finite() {
        x
    } else {
        0.0
    }
}

/// What every BSDF plugin provides. Directions are in the local shading frame.
pub trait BsdfPlugin: Sized {
    /// The Mitsuba plugin name (`type="..."`).
    const NAME: &'static str;
    /// Reads the plugin's parameters; nested textures and BSDFs come from `l`.
    fn from_props<'a>(l: &mut Loader<'a>, p: &mut Props<'a>) -> SceneResult<Self>;
    /// `f(wo, wi) · |cos θ_wi|` (zero for Dirac lobes).
    fn eval(&self, at: &ShadingPoint, wo: Vec3, wi: Vec3) -> Color;
    /// Density of `sample` producing `wi` (zero for Dirac lobes).
    fn pdf(&self, at: &ShadingPoint, wo: Vec3, wi: Vec3) -> f64;
    /// `(eval, pdf)` at once, bit for bit what the two calls return: a plugin whose two
    /// share work (the half vector, `D(m)`, textures, a perturbed frame) computes it once.
    fn eval_pdf(&self, at: &ShadingPoint, wo: Vec3, wi: Vec3) -> (Color, f64) {
        (self.eval(at, wo, wi), self.pdf(at, wo, wi))
    }
    /// Draws `wi` given `wo`; `None` when the draw fails.
    fn sample(&self, at: &ShadingPoint, wo: Vec3, u1: f64, u2: [f64; 2]) -> Option<BsdfSample>;
    /// True when every non-Dirac sample is `smooth_sample(wi, pdf, value)` of its own
    /// `eval_pdf(wi)`, bit for bit (the statistical tests check it): a blend that would
    /// evaluate the BSDF again at the drawn direction keeps its sample instead, and so
    /// does `dms`'s BSDF technique. A wrapper answers for its nested BSDFs.
    fn sample_is_eval_pdf(&self) -> bool {
        false
    }
    /// Calls `f(wi, weight)` for every Dirac lobe at `wo` (see [`Bsdf::delta_lobes`]).
    fn delta_lobes(&self, _at: &ShadingPoint, _wo: Vec3, _f: &mut dyn FnMut(Vec3, Color)) {}
    /// Every lobe is a Dirac delta.
    fn is_delta(&self) -> bool {
        false
    }
    /// The weight of its null lobe for light passing straight through towards `wo`
    /// (Mitsuba's `eval_null_transmission`; zero when it has none): what a shadow ray of
    /// `volpath` is multiplied by where it crosses this surface.
    fn null_transmission(&self, _at: &ShadingPoint, _wo: Vec3) -> Color {
        Color::ZERO
    }
    /// True when it has a null lobe somewhere ([`null_transmission`](Self::null_transmission)
    /// may be non-zero): `volpath` walks its shadow rays through such surfaces.
    fn has_null_lobe(&self) -> bool {
        false
    }
    /// The albedo of its diffuse part (Mitsuba's `eval_diffuse_reflectance`; zero when it
    /// has none): what correlated sampling's control function uses.
    fn diffuse_reflectance(&self, _at: &ShadingPoint, _wo: Vec3) -> Color {
        Color::ZERO
    }
}

/// The `eval`, `pdf` and `eval_pdf` methods of a plugin whose
/// `evaluate::<EVAL, PDF>(at, wo, wi) -> (Color, f64)` computes the value when `EVAL` and
/// the density when `PDF`: one body, so the fused call and the two single ones do the
/// same operations in the same order (bit-identical), and each single one skips the other's
/// work.
macro_rules! fused_eval_methods {
    () => {
        fn eval(&self, at: &ShadingPoint, wo: Vec3, wi: Vec3) -> Color {
            self.evaluate::<true, false>(at, wo, wi).0
        }

        fn pdf(&self, at: &ShadingPoint, wo: Vec3, wi: Vec3) -> f64 {
            self.evaluate::<false, true>(at, wo, wi).1
        }

        fn eval_pdf(&self, at: &ShadingPoint, wo: Vec3, wi: Vec3) -> (Color, f64) {
            self.evaluate::<true, true>(at, wo, wi)
        }
    };
}
pub(crate) use fused_eval_methods;

macro_rules! bsdfs {
    ($($(#[$doc:meta])* $variant:ident($module:ident::$ty:ident)),* $(,)?) => {
        $(pub mod $module;)*
        $(pub use $module::$ty;)*

        /// Every BSDF (enum dispatch).
        #[derive(Debug, Clone, PartialEq)]
        pub enum Bsdf {
            $($(#[$doc])* $variant($ty)),*
        }

        /// Every BSDF's plugin name.
        pub const BSDF_TYPES: &[&str] = &[$(<$ty as BsdfPlugin>::NAME),*];

        impl Bsdf {
            /// `f(wo, wi) · |cos θ_wi|` (zero for Dirac lobes).
            pub fn eval(&self, at: &ShadingPoint, wo: Vec3, wi: Vec3) -> Color {
                match self {
                    $(Self::$variant(b) => b.eval(at, wo, wi),)*
                }
            }

            /// Density of `sample` producing `wi` (zero for Dirac lobes).
            pub fn pdf(&self, at: &ShadingPoint, wo: Vec3, wi: Vec3) -> f64 {
                match self {
                    $(Self::$variant(b) => b.pdf(at, wo, wi),)*
                }
            }

            /// `(eval, pdf)` at once, bit for bit the two calls' values (cheaper for the
            /// rough BSDFs and the wrappers: see [`BsdfPlugin::eval_pdf`]).
            pub fn eval_pdf(&self, at: &ShadingPoint, wo: Vec3, wi: Vec3) -> (Color, f64) {
                match self {
                    $(Self::$variant(b) => b.eval_pdf(at, wo, wi),)*
                }
            }

            /// Draws `wi` given `wo`; `None` when the draw fails (e.g. below the horizon).
            pub fn sample(&self, at: &ShadingPoint,
                wo: Vec3,
                u1: f64,
                u2: [f64; 2],
            ) -> Option<BsdfSample> {
                match self {
                    $(Self::$variant(b) => b.sample(at, wo, u1, u2),)*
                }
            }

            /// Calls `f(wi, weight)` for every Dirac lobe at `wo`, with the lobe's full
            /// weight (`∫` of the lobe, e.g. Fresnel × tint for a mirror) — the part of the
            /// BSDF that a mixture of densities cannot represent and an integrator handles
            /// by tracing `wi`.
            pub fn delta_lobes(&self, at: &ShadingPoint, wo: Vec3, f: &mut dyn FnMut(Vec3, Color)) {
                match self {
                    $(Self::$variant(b) => b.delta_lobes(at, wo, f),)*
                }
            }

            /// [`BsdfPlugin::sample_is_eval_pdf`] of this BSDF.
            pub fn sample_is_eval_pdf(&self) -> bool {
                match self {
                    $(Self::$variant(b) => b.sample_is_eval_pdf(),)*
                }
            }

            /// True when every lobe is a Dirac delta (no density to combine in a mixture).
            pub fn is_delta(&self) -> bool {
                match self {
                    $(Self::$variant(b) => b.is_delta(),)*
                }
            }

            /// The weight of the null lobe for light passing straight through towards
            /// `wo` (zero if none; see [`BsdfPlugin::null_transmission`]).
            pub fn null_transmission(&self, at: &ShadingPoint, wo: Vec3) -> Color {
                match self {
                    $(Self::$variant(b) => b.null_transmission(at, wo),)*
                }
            }

            /// True when it has a null lobe ([`BsdfPlugin::has_null_lobe`]).
            pub fn has_null_lobe(&self) -> bool {
                match self {
                    $(Self::$variant(b) => b.has_null_lobe(),)*
                }
            }

            /// The albedo of the diffuse part at `at` seen from `wo` (zero if none).
            pub fn diffuse_reflectance(&self, at: &ShadingPoint, wo: Vec3) -> Color {
                match self {
                    $(Self::$variant(b) => b.diffuse_reflectance(at, wo),)*
                }
            }

            /// Short name (the Mitsuba plugin name).
            pub fn name(&self) -> &'static str {
                match self {
                    $(Self::$variant(_) => <$ty as BsdfPlugin>::NAME,)*
                }
            }

            /// The BSDF of plugin `kind` from its properties (`None`: no such plugin).
            pub fn from_props<'a>(
                kind: &str,
                l: &mut Loader<'a>,
                p: &mut Props<'a>,
            ) -> SceneResult<Option<Self>> {
                $(if kind == <$ty as BsdfPlugin>::NAME {
                    return Ok(Some(Self::$variant($ty::from_props(l, p)?)));
                })*
                Ok(None)
            }
        }
    };
}

impl Bsdf {
    /// What this BSDF evaluates as at `at`: a blend whose weight there is 0 or 1 is the
    /// nested BSDF it weighs (and so on down); any other BSDF is itself. Its `eval`, `pdf`
    /// and `eval_pdf` give this BSDF's numbers (the blend's add `+0` to its nested BSDF's,
    /// which turns only a `−0` into `+0`), so an integrator evaluating many directions at
    /// one point (`dms`) resolves it once and skips the blend's weight texture at each.
    /// Not for `sample`: a blend reports its sample's value and density through its own
    /// `eval_pdf`, which a nested BSDF's sample need not match bit for bit.
    pub fn at_point(&self, at: &ShadingPoint) -> &Bsdf {
        match self {
            Self::Blend(b) => match b.alone(b.weight_at(at.uv)) {
                Some(nested) => nested.at_point(at),
                None => self,
            },
            _ => self,
        }
    }
}

// The registry: one line per BSDF plugin (its file, its type).
bsdfs! {
    /// Lambertian.
    Diffuse(diffuse::Diffuse),
    /// Smooth conductor (Dirac reflection).
    Conductor(conductor::Conductor),
    /// Rough conductor (microfacet).
    RoughConductor(roughconductor::RoughConductor),
    /// Two-sided adapter.
    TwoSided(twosided::TwoSided),
    /// Smooth plastic.
    Plastic(plastic::Plastic),
    /// Blend of two BSDFs.
    Blend(blend::Blend),
    /// Rough plastic.
    RoughPlastic(roughplastic::RoughPlastic),
    /// Thin dielectric sheet (Dirac reflection and straight transmission).
    ThinDielectric(thindielectric::ThinDielectric),
    /// Smooth dielectric interface (Dirac reflection and refraction).
    Dielectric(dielectric::Dielectric),
    /// Rough dielectric interface (microfacet reflection and refraction).
    RoughDielectric(roughdielectric::RoughDielectric),
    /// A nested BSDF under a normal map.
    NormalMap(normalmap::NormalMap),
    /// A nested BSDF under a bump map.
    BumpMap(bumpmap::BumpMap),
    /// An opacity mask over a nested BSDF.
    Mask(mask::Mask),
}
