//! Textures: a constant colour, Mitsuba's `rawconstant` (`value`: a float or a vector, used
//! as it is), or Mitsuba's `checkerboard` (`color0`, `color1`, `to_uv`); images are
//! [`crate::bitmap`].
//!
//! `checkerboard`, as in Mitsuba 3: each unit square of (u, v) is split into 2×2 cells;
//! `color0` where `frac(u) > ½` equals `frac(v) > ½`, `color1` elsewhere (defaults 0.4 and
//! 0.2). `to_uv` transforms (u, v) first.

use crate::bitmap::Bitmap;
use crate::math::{Color, Transform, Vec3};
use crate::scene::props::Props;
use crate::scene::SceneResult;

/// A texture evaluated at surface coordinates `uv`.
#[derive(Debug, Clone, PartialEq)]
pub enum Texture {
    /// The same value everywhere.
    Constant(Color),
    /// A 2×2 checkerboard per unit of uv.
    Checkerboard {
        /// First colour.
        color0: Color,
        /// Second colour.
        color1: Color,
        /// Transform applied to (u, v) (boxed: it is large and rarely not the identity).
        to_uv: Box<Transform>,
    },
    /// An image ([`crate::bitmap`]).
    Bitmap(Box<Bitmap>),
}

/// Builds a texture from its parameters (each plugin's `from_props`).
pub type TextureFn = fn(&mut Props<'_>) -> SceneResult<Texture>;

/// The texture registry: one line per plugin (name, the `from_props` in its file).
pub const TEXTURES: &[(&str, TextureFn)] = &[
    ("checkerboard", checkerboard_from_props),
    ("bitmap", crate::bitmap::from_props),
    ("rawconstant", rawconstant_from_props),
];

/// Every texture's plugin name.
pub fn texture_types() -> Vec<&'static str> {
    TEXTURES.iter().map(|(n, _)| *n).collect()
}

/// `checkerboard`: `color0` (0.4), `color1` (0.2), `to_uv`.
fn checkerboard_from_props(p: &mut Props<'_>) -> SceneResult<Texture> {
    Ok(Texture::Checkerboard {
        color0: p.color("color0", Color::splat(0.4))?,
        color1: p.color("color1", Color::splat(0.2))?,
        to_uv: Box::new(p.transform("to_uv")?),
    })
}

/// `rawconstant` (Mitsuba 3): `value`, a float or a 3-vector used as it is (no colour
/// conversion; e.g. a normal map's constant `(0.5, 0.5, 1)`).
fn rawconstant_from_props(p: &mut Props<'_>) -> SceneResult<Texture> {
    let is_vector = p.node().children.iter().any(|c| {
        matches!(c.tag.as_str(), "vector" | "point")
            && c.attr("name").is_some_and(|a| a.value == "value")
    });
    if is_vector {
        let v = p.vec3("value", crate::math::Vec3::ZERO)?;
        return Ok(Texture::Constant(Color::new(v.x, v.y, v.z)));
    }
    if p.has("value") {
        return Ok(Texture::Constant(Color::splat(p.float_required("value")?)));
    }
    Err(crate::scene::SceneError::at(
        &p.node().loc,
        "rawconstant needs a \"value\" (a float or a 3-vector)",
    ))
}

/// True in the cells of a checkerboard that show `color0`.
#[inline]
fn in_color0_cell(to_uv: &Transform, uv: [f64; 2]) -> bool {
    let p = to_uv.point(Vec3::new(uv[0], uv[1], 0.0));
    let (u, v) = (p.x - p.x.floor(), p.y - p.y.floor());
    (u > 0.5) == (v > 0.5)
}

impl Texture {
    /// The value at `uv`.
    #[inline]
    pub fn eval(&self, uv: [f64; 2]) -> Color {
        match self {
            Self::Constant(c) => *c,
            Self::Checkerboard {
                color0,
                color1,
                to_uv,
            } => {
                if in_color0_cell(to_uv, uv) {
                    *color0
                } else {
                    *color1
                }
            }
            Self::Bitmap(b) => b.eval(uv),
        }
    }

    /// The value at `uv` where a scalar is expected (a blend weight): the luminance. As
    /// Mitsuba 3 does (its `checkerboard` `eval_1`), a checkerboard read as a scalar has
    /// `color0` and `color1` swapped relative to its colour evaluation; we match it so that
    /// the same file renders the same.
    #[inline]
    pub fn eval_scalar(&self, uv: [f64; 2]) -> f64 {
        match self {
            Self::Constant(c) => c.luminance(),
            Self::Checkerboard {
                color0,
                color1,
                to_uv,
            } => {
                if in_color0_cell(to_uv, uv) {
                    color1.luminance()
                } else {
                    color0.luminance()
                }
            }
            Self::Bitmap(b) => b.eval(uv).luminance(),
        }
    }

    /// The gradient `(∂/∂u, ∂/∂v)` of the scalar value (the luminance) at `uv`, what
    /// `bumpmap` reads (Mitsuba's `eval_1_grad`): zero for constants and for the piecewise
    /// constant checkerboard and nearest-filtered images, the derivative of the bilinear
    /// interpolation for filtered images.
    pub fn eval_grad(&self, uv: [f64; 2]) -> [f64; 2] {
        match self {
            Self::Constant(_) | Self::Checkerboard { .. } => [0.0; 2],
            Self::Bitmap(b) => b.eval_grad(uv),
        }
    }

    /// Largest value over the texture (for bounds and sampling weights).
    pub fn max_value(&self) -> Color {
        match self {
            Self::Constant(c) => *c,
            Self::Checkerboard { color0, color1, .. } => color0.zip(*color1, f64::max),
            Self::Bitmap(b) => b.max(),
        }
    }

    /// Mean value over the texture's domain (Mitsuba's `mean()`: plastic's lobe weights).
    pub fn mean_value(&self) -> Color {
        match self {
            Self::Constant(c) => *c,
            Self::Checkerboard { color0, color1, .. } => (*color0 + *color1) * 0.5,
            Self::Bitmap(b) => b.mean(),
        }
    }
}
