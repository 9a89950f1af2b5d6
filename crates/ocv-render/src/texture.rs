//! Textures: a constant colour or Mitsuba's `checkerboard` (`color0`, `color1`, `to_uv`).
//!
//! `checkerboard`, as in Mitsuba 3: each unit square of (u, v) is split into 2×2 cells;
//! `color0` where `frac(u) > ½` equals `frac(v) > ½`, `color1` elsewhere (defaults 0.4 and
//! 0.2). `to_uv` transforms (u, v) first.

use crate::math::{Color, Transform, Vec3};

/// A texture evaluated at surface coordinates `uv`.
// Textures are few and read by reference; boxing the transform would only add a hop.
#[allow(clippy::large_enum_variant)]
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
        /// Transform applied to (u, v).
        to_uv: Transform,
    },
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
                let p = to_uv.point(Vec3::new(uv[0], uv[1], 0.0));
                let (u, v) = (p.x - p.x.floor(), p.y - p.y.floor());
                if (u > 0.5) == (v > 0.5) {
                    *color0
                } else {
                    *color1
                }
            }
        }
    }

    /// Largest value over the texture (for bounds and sampling weights).
    pub fn max_value(&self) -> Color {
        match self {
            Self::Constant(c) => *c,
            Self::Checkerboard { color0, color1, .. } => color0.zip(*color1, f64::max),
        }
    }
}
