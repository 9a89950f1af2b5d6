//! Scoring images made elsewhere (Mitsuba 3's, pbrt's, an earlier `ocv render`'s) against a
//! reference image: every metric of [`crate::metrics`], [`crate::flip`]'s FLIP, and, for
//! several independent renders of one method (different seeds), their measured bias
//! ([`crate::bias`]: each render is one pass).

use ocv_render::image::Image;

use crate::accum::Accum;
use crate::bias::Bias;
use crate::flip::flip;
use crate::metrics::{errors, luminance, Errors, Reference};

/// A reference image with, optionally, the per-pixel variance of its values (as
/// `ocv render --variance` writes it: one RGB variance per pixel). The luminance variance
/// needs the channels' covariances, which an RGB variance image does not hold; it is taken
/// as that of perfectly correlated channels, `(Σ w_c σ_c)²` (every channel of a pixel sees
/// the same paths), an upper bound: the noise correction can then only overstate the
/// reference's share, never leave part of it in the errors.
pub fn reference_from(image: Image, variance: Option<Image>) -> Result<Reference, String> {
    let Some(variance) = variance else {
        return Ok(Reference::exact(image));
    };
    if variance.width != image.width || variance.height != image.height {
        return Err(format!(
            "the reference is {}×{} but its variance image is {}×{}",
            image.width, image.height, variance.width, variance.height
        ));
    }
    if variance
        .data
        .iter()
        .any(|p| p.iter().any(|v| !(*v >= 0.0) || !v.is_finite()))
    {
        return Err("the variance image holds negative, NaN or infinite values".into());
    }
    let lum_variance = variance
        .data
        .iter()
        .map(|v| luminance(v.map(f64::sqrt)).powi(2))
        .collect();
    Ok(Reference {
        image,
        variance,
        lum_variance,
    })
}

/// How to score.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScoreSettings {
    /// cd/m² per unit of luminance, for the perceptual error.
    pub scale: f64,
    /// FLIP's display exposure in stops.
    pub exposure: f64,
    /// FLIP's viewing condition.
    pub pixels_per_degree: f64,
}

impl Default for ScoreSettings {
    fn default() -> Self {
        Self {
            scale: crate::metrics::DEFAULT_SCALE,
            exposure: 0.0,
            pixels_per_degree: f64::from(crate::flip::DEFAULT_PIXELS_PER_DEGREE),
        }
    }
}

/// The scores of one method's renders.
#[derive(Debug, Clone)]
pub struct Score {
    /// What the renders are called.
    pub label: String,
    /// How many renders were averaged.
    pub renders: usize,
    /// Every metric of the renders' mean image.
    pub errors: Errors,
    /// Mean FLIP of the renders' mean image.
    pub flip: f64,
    /// Mean relative MSE of the renders one at a time (the error of one render, which is
    /// what a single image of the method shows; equal to `errors.rel_mse` for one render).
    pub rel_mse_each: f64,
    /// Measured bias: image and 4×4-cell errors with z-scores from the spread between the
    /// renders (NaN z with fewer than [`crate::bias::MIN_PASSES_FOR_Z`] renders).
    pub bias: Bias,
}

/// Scores `renders` (independent renders of one method) against `reference`: they are
/// added to an [`Accum`] as one pass each (its image is their mean, its region sums give
/// the measured bias), as `ocv compare --images` does.
pub fn score(
    label: &str,
    renders: &[Image],
    reference: &Reference,
    s: &ScoreSettings,
) -> Result<Score, String> {
    let first = renders.first().ok_or("no images to average")?;
    let (w, h) = (first.width, first.height);
    if let Some(i) = renders
        .iter()
        .position(|r| r.width != w || r.height != h || r.data.len() != w * h)
    {
        return Err(format!(
            "image {} is {}×{} but the first is {w}×{h}",
            i + 1,
            renders[i].width,
            renders[i].height
        ));
    }
    let mut acc = Accum::new(w, h);
    let mut rel_each = 0.0;
    for r in renders {
        // One render's own error first: it names a size mismatch with the reference.
        rel_each += errors(r, reference, s.scale)?.rel_mse;
        acc.add_image(r, 0)?;
    }
    let mean = acc.image();
    Ok(Score {
        label: label.to_string(),
        renders: renders.len(),
        errors: errors(&mean, reference, s.scale)?,
        flip: flip(&mean, &reference.image, s.exposure, s.pixels_per_degree)?.mean,
        rel_mse_each: rel_each / renders.len() as f64,
        bias: acc.bias(reference),
    })
}

impl Score {
    /// The scores as JSON (NaN as null).
    pub fn to_json(&self) -> serde_json::Value {
        let num =
            |v: f64| serde_json::Number::from_f64(v).map_or(serde_json::Value::Null, Into::into);
        let worst = self.bias.worst_cell();
        serde_json::json!({
            "label": self.label,
            "renders": self.renders,
            "perceptual": num(self.errors.perceptual),
            "perceptual_raw": num(self.errors.perceptual_raw),
            "reference_noise": num(self.errors.reference_noise),
            "mse": num(self.errors.mse),
            "rel_mse": num(self.errors.rel_mse),
            "rel_mse_each": num(self.rel_mse_each),
            "flip": num(self.flip),
            "bias": {
                "relative": num(self.bias.image.relative),
                "z": num(self.bias.image.z),
                "worst_cell_relative": num(worst.relative),
                "worst_cell_z": num(worst.z),
                "renders": self.bias.passes,
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image(w: usize, h: usize, f: impl FnMut(usize) -> [f64; 3]) -> Image {
        Image {
            width: w,
            height: h,
            data: (0..w * h).map(f).collect(),
        }
    }

    /// A deterministic uniform variate in [-1, 1) (splitmix64).
    fn noise(state: &mut u64) -> f64 {
        *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = *state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        2.0 * ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64 - 1.0
    }

    fn renders(k: usize, offset: f64, seed: u64) -> Vec<Image> {
        let mut s = seed;
        (0..k)
            .map(|_| {
                image(32, 32, |i| {
                    [0.3 + 0.2 * (i % 32) as f64 / 32.0 + offset + 0.05 * noise(&mut s); 3]
                })
            })
            .collect()
    }

    #[test]
    fn unbiased_renders_have_small_z_and_biased_ones_large() {
        let truth = Reference::exact(image(32, 32, |i| [0.3 + 0.2 * (i % 32) as f64 / 32.0; 3]));
        let s = ScoreSettings::default();
        let fair = score("fair", &renders(16, 0.0, 1), &truth, &s).unwrap();
        assert_eq!(fair.renders, 16);
        assert!(fair.bias.image.z.abs() < 4.0, "{:?}", fair.bias.image);
        // A 1% offset: tiny against the per-pixel noise, obvious to the z-test.
        let biased = score("biased", &renders(16, 0.004, 1), &truth, &s).unwrap();
        assert!(biased.bias.image.z > 6.0, "{:?}", biased.bias.image);
        assert!((biased.bias.image.relative - 0.01).abs() < 0.002);
        // Averaging 16 renders divides their noise's MSE by 16.
        let ratio = fair.rel_mse_each / fair.errors.rel_mse;
        assert!((ratio / 16.0 - 1.0).abs() < 0.15, "{ratio}");
        // Too few renders for a z-score.
        let few = score("few", &renders(3, 0.0, 2), &truth, &s).unwrap();
        assert!(few.bias.image.z.is_nan());
        assert!(few.to_json()["bias"]["z"].is_null());
        assert!(fair.flip > 0.0 && fair.flip < 0.1);
    }

    #[test]
    fn the_variance_image_removes_the_references_noise() {
        let mut st = 5u64;
        let truth = image(64, 64, |_| [0.5; 3]);
        let sr: f64 = 0.04;
        let noisy = image(64, 64, |_| [0.5 + sr * 3f64.sqrt() * noise(&mut st); 3]);
        let variance = image(64, 64, |_| [sr * sr; 3]);
        let mut st2 = 9u64;
        let test = image(64, 64, |_| [0.5 + 0.05 * noise(&mut st2); 3]);
        let s = ScoreSettings::default();
        let exact = score(
            "t",
            std::slice::from_ref(&test),
            &Reference::exact(truth),
            &s,
        )
        .unwrap();
        let raw = score(
            "t",
            std::slice::from_ref(&test),
            &Reference::exact(noisy.clone()),
            &s,
        )
        .unwrap();
        let corrected = reference_from(noisy, Some(variance)).unwrap();
        let c = score("t", std::slice::from_ref(&test), &corrected, &s).unwrap();
        assert!(raw.errors.mse > 1.5 * exact.errors.mse);
        assert!(
            (c.errors.mse / exact.errors.mse - 1.0).abs() < 0.1,
            "{} vs {}",
            c.errors.mse,
            exact.errors.mse
        );
    }

    #[test]
    fn mismatched_inputs_are_errors() {
        let r = image(4, 4, |_| [1.0; 3]);
        assert!(reference_from(r.clone(), Some(image(4, 3, |_| [0.0; 3]))).is_err());
        assert!(reference_from(r.clone(), Some(image(4, 4, |_| [-1.0; 3]))).is_err());
        let reference = Reference::exact(r.clone());
        let s = ScoreSettings::default();
        assert!(score("x", &[], &reference, &s).is_err());
        assert!(score("x", &[r.clone(), image(2, 2, |_| [1.0; 3])], &reference, &s).is_err());
        assert!(score("x", &[image(2, 2, |_| [1.0; 3])], &reference, &s).is_err());
    }
}
