//! FLIP (Andersson et al. 2020), NVIDIA's perceptual difference of two images as a viewer
//! flipping between them sees it, through the `nv-flip` crate (bindings to NVIDIA's own
//! C++ implementation; nothing of FLIP is reimplemented here).
//!
//! `nv-flip` implements LDR-FLIP on 8-bit sRGB images. Our images are linear HDR, so both
//! are shown as a display would: scaled by `2^exposure`, clamped to [0, 1], sRGB-encoded
//! and rounded to 8 bits, exactly as `ocv render` writes its PNG at exposure 0. The score is
//! therefore the LDR-FLIP of the displayed images, not HDR-FLIP (which takes the maximum
//! over a range of tone-mapped exposures); errors in pixels brighter than `2^-exposure`
//! are invisible to it. `pixels_per_degree` is FLIP's viewing condition (its default,
//! 67.0, is a 0.7 m wide 4K monitor seen from 0.7 m).

use ocv_render::image::{srgb, Image};

pub use nv_flip::DEFAULT_PIXELS_PER_DEGREE;

/// The FLIP error of a test image against a reference.
#[derive(Debug, Clone)]
pub struct Flip {
    /// Mean of the per-pixel error, in [0, 1].
    pub mean: f64,
    /// Per-pixel error in [0, 1], row by row.
    pub map: Vec<f32>,
}

/// The 8-bit sRGB display of `img` at `exposure` stops.
pub fn display_rgb8(img: &Image, exposure: f64) -> Vec<u8> {
    let gain = exposure.exp2();
    img.data
        .iter()
        .flat_map(|p| p.map(|v| (srgb(v * gain) * 255.0).round() as u8))
        .collect()
}

/// LDR-FLIP of `test` against `reference`, both displayed at `exposure` stops.
pub fn flip(
    test: &Image,
    reference: &Image,
    exposure: f64,
    pixels_per_degree: f64,
) -> Result<Flip, String> {
    if test.width != reference.width || test.height != reference.height {
        return Err(format!(
            "the image is {}×{} but its reference is {}×{}",
            test.width, test.height, reference.width, reference.height
        ));
    }
    let n = test.width * test.height;
    if n == 0 || test.data.len() != n || reference.data.len() != n {
        return Err("the images have no pixels, or fewer than their size says".into());
    }
    if !exposure.is_finite() {
        return Err(format!(
            "the exposure must be a finite number of stops, got {exposure}"
        ));
    }
    if !(pixels_per_degree > 0.0) || !pixels_per_degree.is_finite() {
        return Err(format!(
            "pixels per degree must be a positive number, got {pixels_per_degree}"
        ));
    }
    let (w, h) = (
        u32::try_from(test.width).map_err(|_| "the image is too wide for FLIP")?,
        u32::try_from(test.height).map_err(|_| "the image is too tall for FLIP")?,
    );
    let r = nv_flip::FlipImageRgb8::with_data(w, h, &display_rgb8(reference, exposure));
    let t = nv_flip::FlipImageRgb8::with_data(w, h, &display_rgb8(test, exposure));
    let map = nv_flip::flip(r, t, pixels_per_degree as f32).to_vec();
    let mean = map.iter().map(|&v| f64::from(v)).sum::<f64>() / n as f64;
    Ok(Flip { mean, map })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image(w: usize, h: usize, f: impl Fn(usize, usize) -> [f64; 3]) -> Image {
        Image {
            width: w,
            height: h,
            data: (0..w * h).map(|i| f(i % w, i / w)).collect(),
        }
    }

    #[test]
    fn identical_images_have_no_error_and_differences_grow_it() {
        let r = image(32, 24, |x, y| [x as f64 / 32.0, y as f64 / 24.0, 0.3]);
        let same = flip(&r, &r, 0.0, DEFAULT_PIXELS_PER_DEGREE as f64).unwrap();
        assert_eq!(same.map.len(), 32 * 24);
        assert!(same.mean.abs() < 1e-6, "{}", same.mean);
        let shift = |d: f64| image(32, 24, |x, y| [x as f64 / 32.0 + d, y as f64 / 24.0, 0.3]);
        let small = flip(&shift(0.02), &r, 0.0, 67.0).unwrap().mean;
        let large = flip(&shift(0.2), &r, 0.0, 67.0).unwrap().mean;
        assert!(small > 0.0 && large > 2.0 * small, "{small} {large}");
        assert!(same.map.iter().all(|v| (0.0..=1.0).contains(v)));
        // A black-and-white swap is close to FLIP's maximum.
        let black = image(16, 16, |_, _| [0.0; 3]);
        let white = image(16, 16, |_, _| [1.0; 3]);
        assert!(flip(&white, &black, 0.0, 67.0).unwrap().mean > 0.9);
    }

    #[test]
    fn differences_above_white_are_seen_only_at_a_lower_exposure() {
        let r = image(16, 16, |_, _| [4.0; 3]);
        let t = image(16, 16, |_, _| [8.0; 3]);
        assert!(flip(&t, &r, 0.0, 67.0).unwrap().mean < 1e-6);
        assert!(flip(&t, &r, -3.0, 67.0).unwrap().mean > 0.05);
    }

    #[test]
    fn bad_arguments_are_errors_not_panics() {
        let r = image(4, 4, |_, _| [0.5; 3]);
        assert!(flip(&image(4, 3, |_, _| [0.5; 3]), &r, 0.0, 67.0).is_err());
        assert!(flip(&r, &r, f64::NAN, 67.0).is_err());
        assert!(flip(&r, &r, 0.0, 0.0).is_err());
        let empty = image(0, 0, |_, _| [0.0; 3]);
        assert!(flip(&empty, &empty, 0.0, 67.0).is_err());
    }
}
