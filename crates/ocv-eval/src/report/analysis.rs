//! Image analysis for the report: per-pixel error and standard-deviation maps in
//! just-noticeable differences, robust colour-scale maxima, and the crop windows where the
//! methods differ most.

use crate::compare::SceneComparison;
use crate::metrics::{luminance, tvi};

/// Per pixel, |L − L_ref| / TVI(L_ref) in just-noticeable differences.
pub fn error_map(img: &ocv_render::image::Image, c: &SceneComparison) -> Vec<f64> {
    img.data
        .iter()
        .zip(&c.reference.image.data)
        .map(|(x, y)| {
            let lr = luminance(*y);
            (luminance(*x) - lr).abs() / (tvi(lr * c.scale) / c.scale)
        })
        .collect()
}

/// Per pixel, the standard deviation of the pixel estimate in just-noticeable differences.
pub fn stddev_map(acc: &crate::accum::Accum, c: &SceneComparison) -> Vec<f64> {
    acc.lum_variance()
        .iter()
        .zip(&c.reference.image.data)
        .map(|(v, y)| {
            let lr = luminance(*y);
            v.sqrt() / (tvi(lr * c.scale) / c.scale)
        })
        .collect()
}

/// The `q`-quantile of the finite values (1 when there are none).
pub fn percentile(values: &[f64], q: f64) -> f64 {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return 1.0;
    }
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * q) as usize]
}

/// Square windows where the image matters most: the largest error of the baseline, then
/// the largest error difference between the baseline and the best other method.
pub fn crop_windows(maps: &[Vec<f64>], w: usize, h: usize) -> Vec<(usize, usize, usize)> {
    let size = (w.min(h) / 6).clamp(8, 64).min(w).min(h);
    let score = |f: &dyn Fn(usize) -> f64| {
        let mut best = (f64::NEG_INFINITY, 0, 0);
        let step = (size / 2).max(1);
        let mut y = 0;
        while y + size <= h {
            let mut x = 0;
            while x + size <= w {
                let mut s = 0.0;
                for yy in y..y + size {
                    for xx in x..x + size {
                        let v = f(yy * w + xx);
                        if v.is_finite() {
                            s += v;
                        }
                    }
                }
                if s > best.0 {
                    best = (s, x, y);
                }
                x += step;
            }
            y += step;
        }
        (best.1, best.2)
    };
    let first = score(&|i| maps[0][i] * maps[0][i]);
    let mut out = vec![(first.0, first.1, size)];
    if maps.len() > 1 {
        let (fx, fy) = first;
        let second = score(&|i| {
            let (x, y) = (i % w, i / w);
            if x + size > fx && x < fx + size && y + size > fy && y < fy + size {
                return 0.0;
            }
            let others = maps[1..]
                .iter()
                .map(|m| m[i] * m[i])
                .fold(f64::INFINITY, f64::min);
            maps[0][i] * maps[0][i] - others
        });
        if second != first {
            out.push((second.0, second.1, size));
        }
    }
    out
}
