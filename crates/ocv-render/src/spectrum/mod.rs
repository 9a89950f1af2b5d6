//! Spectra in an RGB renderer, as Mitsuba 3's RGB variants read them.
//!
//! A `<spectrum value="400:0.1, 500:0.5, ...">` (wavelength in nm : value pairs, piecewise
//! linear) is pre-integrated against the CIE 1931 matching functions and converted to
//! linear sRGB when the scene is loaded (Mitsuba's `spectrum_list_to_srgb`, the same
//! 1000-point rule over 360–830 nm, zero outside the given range). How depends on what the
//! value is for ([`Use`]): a reflectance is weighted by the D65 illuminant (so a flat
//! spectrum stays grey) and clipped to [0, 1]; an unbounded value (a conductor's `eta`,
//! `k`) is weighted by D65 and clipped below 0; an emitter's spectrum is not weighted (its
//! own power distribution is the light) and clipped below 0. A single value `v` is a
//! uniform spectrum: `v` everywhere, except for emitters, where Mitsuba gives
//! `v · xyz_to_srgb(1, 1, 1)` (a uniform spectrum is slightly purple in sRGB, whose white
//! is D65), so that RGB renders match spectral ones.

mod cie;

use crate::math::Color;

/// What a spectrum describes, which decides its conversion to RGB.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Use {
    /// A reflectance or transmittance: D65-weighted, clipped to [0, 1].
    Reflectance,
    /// An unbounded material value (index of refraction, absorption): D65-weighted,
    /// clipped below 0.
    Unbounded,
    /// Emitted radiance, intensity or irradiance: unweighted, clipped below 0.
    Emission,
}

const CIE_MIN: f64 = 360.0;
const CIE_MAX: f64 = 830.0;
/// Mitsuba's `MI_CIE_Y_NORMALIZATION`: 1 / ∫ ȳ.
const CIE_Y_NORMALIZATION: f64 = 1.0 / 106.750_259_399_414_06;

/// `[x̄, ȳ, z̄, D65]` at wavelength `w` (nm), linearly interpolated; zero outside the table.
fn cie(w: f64) -> [f64; 4] {
    if !(CIE_MIN..=CIE_MAX).contains(&w) {
        return [0.0; 4];
    }
    let n = cie::TABLE.len();
    let t = (w - CIE_MIN) * ((n - 1) as f64 / (CIE_MAX - CIE_MIN));
    let i0 = (t as usize).min(n - 2);
    let w1 = t - i0 as f64;
    let (a, b) = (cie::TABLE[i0], cie::TABLE[i0 + 1]);
    std::array::from_fn(|k| (1.0 - w1) * a[k] + w1 * b[k])
}

/// CIE XYZ to linear sRGB (Rec. 709 primaries, D65 white), Mitsuba's matrix.
pub fn xyz_to_srgb(x: f64, y: f64, z: f64) -> Color {
    Color::new(
        3.240479 * x - 1.537150 * y - 0.498535 * z,
        -0.969256 * x + 1.875991 * y + 0.041556 * z,
        0.055648 * x - 0.204043 * y + 1.057311 * z,
    )
}

/// The linear sRGB colour of the piecewise-linear spectrum through `(wavelength, value)`
/// pairs (wavelengths increasing; at least two), for use `u`.
pub fn list_to_srgb(pairs: &[(f64, f64)], u: Use) -> Color {
    let d65 = u != Use::Emission;
    let (first, last) = (pairs[0].0, pairs[pairs.len() - 1].0);
    let steps = 1000;
    let (mut x, mut y, mut z) = (0.0, 0.0, 0.0);
    for i in 0..steps {
        let w = CIE_MIN + (i as f64 / (steps - 1) as f64) * (CIE_MAX - CIE_MIN);
        if w < first || w > last {
            continue;
        }
        // The interval [w0, w1] holding w: the last pair at or below it, not the last pair.
        let idx = pairs
            .partition_point(|p| p.0 <= w)
            .saturating_sub(1)
            .min(pairs.len() - 2);
        let ((w0, v0), (w1, v1)) = (pairs[idx], pairs[idx + 1]);
        let v = ((w - w1) * v0 + (w0 - w) * v1) / (w0 - w1);
        let c = cie(w);
        let weight = v * if d65 { c[3] } else { 1.0 };
        x += c[0] * weight;
        y += c[1] * weight;
        z += c[2] * weight;
    }
    let scale = (CIE_MAX - CIE_MIN) * CIE_Y_NORMALIZATION / steps as f64;
    let rgb = xyz_to_srgb(x * scale, y * scale, z * scale);
    match u {
        Use::Reflectance => rgb.map(|c| c.clamp(0.0, 1.0)),
        Use::Unbounded | Use::Emission => rgb.map(|c| c.max(0.0)),
    }
}

/// The colour of a uniform spectrum of value `v`, for use `u`.
pub fn uniform(v: f64, u: Use) -> Color {
    match u {
        Use::Emission => xyz_to_srgb(1.0, 1.0, 1.0) * v,
        Use::Reflectance | Use::Unbounded => Color::splat(v),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_flat_reflectance_spectrum_is_grey() {
        // D65 weighting makes a constant reflectance the sRGB grey of that value, up to
        // the tables' 5 nm sampling.
        let c = list_to_srgb(&[(360.0, 0.4), (830.0, 0.4)], Use::Reflectance);
        for v in c.to_array() {
            assert!((v - 0.4).abs() < 0.01, "{c:?}");
        }
    }

    #[test]
    fn the_luminance_of_an_emission_spectrum_is_its_y_integral() {
        // Y = ∫ ȳ(λ) S(λ) dλ / ∫ ȳ: a flat spectrum of 2 has luminance 2.
        let c = list_to_srgb(&[(360.0, 2.0), (830.0, 2.0)], Use::Emission);
        let lum = 0.212671 * c.r + 0.715160 * c.g + 0.072169 * c.b;
        assert!((lum - 2.0).abs() < 0.01, "{lum}");
        // A uniform spectrum, the same (Mitsuba's purple-ish sRGB of a flat spectrum).
        let u = uniform(2.0, Use::Emission);
        for k in 0..3 {
            assert!(
                (u.to_array()[k] - c.to_array()[k]).abs() < 0.02,
                "{u:?} vs {c:?}"
            );
        }
    }

    #[test]
    fn reflectances_clip_and_light_outside_the_range_is_zero() {
        let red = list_to_srgb(&[(600.0, 1.0), (700.0, 1.0)], Use::Reflectance);
        assert!(
            red.r > 0.5 && red.g <= 0.05 && red.b <= 0.05 && red.r <= 1.0,
            "{red:?}"
        );
        assert_eq!(
            list_to_srgb(&[(900.0, 5.0), (950.0, 5.0)], Use::Emission),
            Color::ZERO
        );
    }
}
