//! Image error metrics: luminance, the threshold-versus-intensity (TVI) function and the
//! perceptual RMS error of Fan et al. 2006 (eq. 12), MSE and relative MSE — each also in a
//! noise-corrected form that subtracts the reference's own per-pixel variance.
//!
//! Perceptual error: `E = sqrt( mean_pixels ((L − L_ref) / TVI(L_ref))² )` with `L` the
//! luminance in cd/m². Renders are in relative units; `scale` (cd/m² per unit of `Y`,
//! default [`DEFAULT_SCALE`] = 80, sRGB's reference white) maps them to absolute
//! luminance. The paper does not give its scale, so absolute errors are not comparable
//! with its Table 1; ratios between estimators are.
//!
//! Noise correction: a reference `R` with per-pixel variance `V` gives
//! `E[(X − R)²] = E[(X − μ)²] + V` for an independent test image `X`, so subtracting `V`
//! pixel by pixel leaves an unbiased estimate of the test image's own mean squared error:
//! a cheaper reference does not inflate the errors it measures.

use ocv_render::image::Image;

/// Default absolute luminance scale: `Y = 1` is 80 cd/m² (sRGB reference white).
pub const DEFAULT_SCALE: f64 = 80.0;

/// The `ε` of relative MSE, `(x − r)² / (r² + ε)`, which keeps black pixels finite
/// (0.01, as in Rousselle et al. 2011 and later denoising work).
pub const REL_MSE_EPSILON: f64 = 0.01;

/// Rec. 709 / sRGB luminance of linear RGB.
#[inline]
pub fn luminance(rgb: [f64; 3]) -> f64 {
    0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2]
}

/// Luminance of every pixel.
pub fn luminance_image(img: &Image) -> Vec<f64> {
    img.data.iter().map(|&p| luminance(p)).collect()
}

/// The threshold versus intensity function (Ferwerda et al. 1996, the combined rod/cone
/// form of Larson, Rushmeier and Piatko 1997): the just-noticeable luminance difference in
/// cd/m² at adaptation luminance `la` cd/m². Non-positive `la` gets the scotopic floor.
pub fn tvi(la: f64) -> f64 {
    let x = if la > 0.0 {
        la.log10()
    } else {
        f64::NEG_INFINITY
    };
    let log_dl = if x < -3.94 {
        -2.86
    } else if x < -1.44 {
        (0.405 * x + 1.6).powf(2.18) - 2.86
    } else if x < -0.0184 {
        x - 0.395
    } else if x < 1.9 {
        (0.249 * x + 0.65).powf(2.7) - 0.72
    } else {
        x - 1.255
    };
    10f64.powf(log_dl)
}

/// A reference image: its mean, per-pixel RGB variance and per-pixel luminance variance
/// (the variances of the pixel *estimates*, zero for an exact reference).
#[derive(Debug, Clone)]
pub struct Reference {
    /// The image.
    pub image: Image,
    /// Variance of each pixel's RGB value.
    pub variance: Image,
    /// Variance of each pixel's luminance.
    pub lum_variance: Vec<f64>,
}

impl Reference {
    /// An exact reference (no variance).
    pub fn exact(image: Image) -> Self {
        let n = image.data.len();
        Self {
            variance: Image {
                width: image.width,
                height: image.height,
                data: vec![[0.0; 3]; n],
            },
            lum_variance: vec![0.0; n],
            image,
        }
    }
}

/// Every metric of one test image against a reference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Errors {
    /// Noise-corrected perceptual RMS error (eq. 12).
    pub perceptual: f64,
    /// Perceptual error without the correction (what the reference's noise inflates).
    pub perceptual_raw: f64,
    /// The reference's own noise in perceptual units, `sqrt(mean V / TVI²)`.
    pub reference_noise: f64,
    /// Noise-corrected mean squared error over pixels and channels.
    pub mse: f64,
    /// Noise-corrected relative MSE, `(x − r)² / (r² + ε)`.
    pub rel_mse: f64,
}

impl Errors {
    /// How much the reference's noise raises the uncorrected perceptual error, as a
    /// fraction: `perceptual_raw / perceptual − 1`, i.e. `sqrt(1 + (noise/E)²) − 1`.
    pub fn reference_inflation(&self) -> f64 {
        if self.perceptual > 0.0 {
            (1.0 + (self.reference_noise / self.perceptual).powi(2)).sqrt() - 1.0
        } else {
            f64::INFINITY
        }
    }
}

fn check_sizes(test: &Image, r: &Reference) -> Result<(), String> {
    let n = r.image.width * r.image.height;
    if test.width != r.image.width || test.height != r.image.height {
        return Err(format!(
            "the image is {}×{} but its reference is {}×{}",
            test.width, test.height, r.image.width, r.image.height
        ));
    }
    if test.data.len() != n
        || r.image.data.len() != n
        || r.variance.data.len() != n
        || r.lum_variance.len() != n
    {
        return Err("an image's pixel count does not match its size".into());
    }
    if n == 0 {
        return Err("the images have no pixels".into());
    }
    Ok(())
}

/// Per pixel, the noise-corrected squared perceptual error
/// `((L − L_ref)² − V_L) / TVI(L_ref)²` in absolute units (`scale` cd/m² per unit of Y).
/// Entries can be negative where the reference's noise exceeds the observed difference;
/// their mean is unbiased.
pub fn perceptual_map(test: &Image, r: &Reference, scale: f64) -> Result<Vec<f64>, String> {
    check_sizes(test, r)?;
    Ok(test
        .data
        .iter()
        .zip(&r.image.data)
        .zip(&r.lum_variance)
        .map(|((&x, &y), &v)| {
            let lr = luminance(y);
            let t = tvi(lr * scale) / scale;
            let d = luminance(x) - lr;
            (d * d - v) / (t * t)
        })
        .collect())
}

/// Every metric of `test` against `r` (`scale` cd/m² per unit of luminance).
pub fn errors(test: &Image, r: &Reference, scale: f64) -> Result<Errors, String> {
    check_sizes(test, r)?;
    if !(scale > 0.0) || !scale.is_finite() {
        return Err(format!(
            "the luminance scale must be > 0 cd/m², got {scale}"
        ));
    }
    let n = test.data.len() as f64;
    let (mut p_raw, mut p_noise, mut se_raw, mut se_noise, mut rel_raw, mut rel_noise) =
        (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for (((x, y), v), vl) in test
        .data
        .iter()
        .zip(&r.image.data)
        .zip(&r.variance.data)
        .zip(&r.lum_variance)
    {
        let lr = luminance(*y);
        let t = tvi(lr * scale) / scale;
        let d = luminance(*x) - lr;
        p_raw += d * d / (t * t);
        p_noise += vl / (t * t);
        for c in 0..3 {
            let d = x[c] - y[c];
            let den = y[c] * y[c] + REL_MSE_EPSILON;
            se_raw += d * d;
            se_noise += v[c];
            rel_raw += d * d / den;
            rel_noise += v[c] / den;
        }
    }
    let perceptual = ((p_raw - p_noise) / n).max(0.0).sqrt();
    let errs = Errors {
        perceptual,
        perceptual_raw: (p_raw / n).sqrt(),
        reference_noise: (p_noise / n).max(0.0).sqrt(),
        mse: ((se_raw - se_noise) / (3.0 * n)).max(0.0),
        rel_mse: ((rel_raw - rel_noise) / (3.0 * n)).max(0.0),
    };
    if [errs.perceptual_raw, errs.mse, errs.rel_mse]
        .iter()
        .any(|v| !v.is_finite())
    {
        return Err("the image or its reference holds NaN or infinite pixels".into());
    }
    Ok(errs)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn img(w: usize, h: usize, f: impl FnMut(usize) -> [f64; 3]) -> Image {
        Image {
            width: w,
            height: h,
            data: (0..w * h).map(f).collect(),
        }
    }

    #[test]
    fn tvi_is_continuous_and_increasing() {
        // The published breakpoints join up to the rounding of the coefficients.
        for x in [-3.94f64, -1.44, -0.0184, 1.9] {
            let (a, b) = (tvi(10f64.powf(x - 1e-9)), tvi(10f64.powf(x + 1e-9)));
            assert!((a / b - 1.0).abs() < 0.03, "jump at 10^{x}: {a} vs {b}");
        }
        let mut prev = 0.0;
        for i in 0..=120 {
            let la = 10f64.powf(-5.0 + 0.075 * f64::from(i));
            let t = tvi(la);
            assert!(t >= prev, "TVI decreases at {la}");
            prev = t;
        }
        // Photopic range: Weber's law, ΔL/L = 10^−1.255.
        assert!((tvi(1000.0) / 1000.0 - 10f64.powf(-1.255)).abs() < 1e-12);
        assert_eq!(tvi(0.0), 10f64.powf(-2.86));
        assert_eq!(tvi(-1.0), 10f64.powf(-2.86));
    }

    #[test]
    fn perceptual_error_of_a_known_offset() {
        // Every pixel off by exactly k TVIs: the error is k.
        let r = Reference::exact(img(4, 3, |i| [0.1 + 0.05 * i as f64; 3]));
        let k = 0.7;
        let test = img(4, 3, |i| {
            let y = 0.1 + 0.05 * i as f64;
            [y + k * tvi(y * 80.0) / 80.0; 3]
        });
        let e = errors(&test, &r, 80.0).unwrap();
        assert!((e.perceptual - k).abs() < 1e-9, "{e:?}");
        assert!((e.perceptual_raw - k).abs() < 1e-9);
        assert_eq!(e.reference_noise, 0.0);
        // Grey pixels: luminance = value, so MSE is the mean squared offset.
        let want: f64 = r
            .image
            .data
            .iter()
            .map(|p| (k * tvi(p[0] * 80.0) / 80.0).powi(2))
            .sum::<f64>()
            / 12.0;
        assert!((e.mse - want).abs() < 1e-15);
    }

    #[test]
    fn mse_and_rel_mse_of_known_differences() {
        let r = Reference::exact(img(2, 1, |i| [[1.0, 2.0, 0.0][i % 3], 1.0, 0.5]));
        let test = img(2, 1, |i| [[1.5, 2.0, 0.0][i % 3], 1.0, 0.5]);
        let e = errors(&test, &r, 80.0).unwrap();
        // One channel of six differs by 0.5.
        assert!((e.mse - 0.25 / 6.0).abs() < 1e-15);
        assert!((e.rel_mse - 0.25 / (1.0 + REL_MSE_EPSILON) / 6.0).abs() < 1e-15);
        assert_eq!(errors(&r.image, &r, 80.0).unwrap().perceptual, 0.0);
    }

    /// A deterministic normal variate (Box–Muller over a splitmix64 stream).
    fn normal(state: &mut u64) -> f64 {
        let mut u = || {
            *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = *state;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        };
        let (a, b) = (u().max(1e-300), u());
        (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
    }

    #[test]
    fn noise_correction_removes_the_reference_noise() {
        // Truth: a gradient. Test image: truth + N(0, s_t²) per pixel (grey). Reference:
        // truth + N(0, s_r²) with its variance known. The corrected errors must match the
        // test image's own error against the truth, the raw ones must be inflated.
        let (w, h) = (200, 200);
        let truth = img(w, h, |i| [0.2 + 0.6 * (i % w) as f64 / w as f64; 3]);
        let (st, sr) = (0.02, 0.03);
        let mut rng = 7u64;
        let test = img(w, h, |i| [truth.data[i][0] + st * normal(&mut rng); 3]);
        let noisy = img(w, h, |i| [truth.data[i][0] + sr * normal(&mut rng); 3]);
        let n = w * h;
        let r = Reference {
            image: noisy,
            variance: img(w, h, |_| [sr * sr; 3]),
            lum_variance: vec![sr * sr; n],
        };
        let against_truth = errors(&test, &Reference::exact(truth), 80.0).unwrap();
        let e = errors(&test, &r, 80.0).unwrap();
        assert!((e.mse / (st * st) - 1.0).abs() < 0.05, "{e:?}");
        assert!((against_truth.mse / (st * st) - 1.0).abs() < 0.03);
        let raw_mse = e.mse + sr * sr;
        assert!(raw_mse > 3.0 * e.mse);
        // The perceptual error moves the same way (the TVI uses the noisy reference, so
        // agreement is looser).
        assert!(
            (e.perceptual / against_truth.perceptual - 1.0).abs() < 0.08,
            "{} vs {}",
            e.perceptual,
            against_truth.perceptual
        );
        assert!(e.perceptual_raw > 1.5 * e.perceptual);
        assert!(e.reference_inflation() > 0.5);
    }

    #[test]
    fn mismatched_or_broken_images_are_errors() {
        let r = Reference::exact(img(2, 2, |_| [1.0; 3]));
        assert!(errors(&img(2, 1, |_| [1.0; 3]), &r, 80.0).is_err());
        assert!(errors(&img(2, 2, |_| [f64::NAN; 3]), &r, 80.0).is_err());
        assert!(errors(&img(2, 2, |_| [1.0; 3]), &r, 0.0).is_err());
        assert!(errors(&img(2, 2, |_| [1.0; 3]), &r, f64::NAN).is_err());
    }
}
