//! Warping uniform numbers to common distributions, with their densities.

use std::f64::consts::{FRAC_PI_4, PI};

use crate::math::Vec3;

/// Uniform point on the unit disk (concentric map), and its density `1/π`.
pub fn square_to_disk(u: [f64; 2]) -> [f64; 2] {
    let (a, b) = (2.0 * u[0] - 1.0, 2.0 * u[1] - 1.0);
    if a == 0.0 && b == 0.0 {
        return [0.0, 0.0];
    }
    let (r, phi) = if a * a > b * b {
        (a, FRAC_PI_4 * (b / a))
    } else {
        (b, 0.5 * PI - FRAC_PI_4 * (a / b))
    };
    [r * phi.cos(), r * phi.sin()]
}

/// Cosine-weighted direction on the upper hemisphere (local frame, z up).
pub fn square_to_cosine_hemisphere(u: [f64; 2]) -> Vec3 {
    let d = square_to_disk(u);
    let z = (1.0 - d[0] * d[0] - d[1] * d[1]).max(0.0).sqrt();
    Vec3::new(d[0], d[1], z)
}

/// Density of [`square_to_cosine_hemisphere`] (solid angle).
pub fn cosine_hemisphere_pdf(v: Vec3) -> f64 {
    if v.z > 0.0 {
        v.z / PI
    } else {
        0.0
    }
}

/// Uniform direction inside the cone `cos θ ≥ cos_max` around +z.
pub fn square_to_uniform_cone(u: [f64; 2], cos_max: f64) -> Vec3 {
    let cos = 1.0 - u[0] * (1.0 - cos_max);
    let sin = (1.0 - cos * cos).max(0.0).sqrt();
    let phi = 2.0 * PI * u[1];
    Vec3::new(sin * phi.cos(), sin * phi.sin(), cos)
}

/// Density of [`square_to_uniform_cone`].
pub fn uniform_cone_pdf(cos_max: f64) -> f64 {
    1.0 / (2.0 * PI * (1.0 - cos_max))
}

/// Uniform direction on the sphere.
pub fn square_to_uniform_sphere(u: [f64; 2]) -> Vec3 {
    let z = 1.0 - 2.0 * u[0];
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = 2.0 * PI * u[1];
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

/// Uniform barycentrics on a triangle (`b1`, `b2`).
pub fn square_to_triangle(u: [f64; 2]) -> [f64; 2] {
    let t = u[0].sqrt();
    [1.0 - t, u[1] * t]
}

/// Index `i` with probability `cdf[i] − cdf[i−1]` (`cdf` increasing to its last value),
/// and `u` rescaled to `[0,1)` within the chosen bin.
pub fn sample_discrete(cdf: &[f64], u: f64) -> (usize, f64) {
    let total = cdf.last().copied().unwrap_or(0.0);
    let target = u * total;
    let i = cdf
        .partition_point(|c| *c <= target)
        .min(cdf.len().saturating_sub(1));
    let lo = if i == 0 { 0.0 } else { cdf[i - 1] };
    let width = cdf[i] - lo;
    let rescaled = if width > 0.0 {
        ((target - lo) / width).clamp(0.0, 1.0 - f64::EPSILON)
    } else {
        0.0
    };
    (i, rescaled)
}
