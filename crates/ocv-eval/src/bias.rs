//! Measured bias: the mean signed error of a render against its reference over the whole
//! image and over a 4×4 grid of cells, each with a z-score.
//!
//! A render of independent passes gives, per region, the mean luminance of every pass
//! ([`RegionSums`], kept by [`crate::accum::Accum`]). The region's error is the mean over
//! passes minus the reference's region mean; its standard error comes from the spread
//! between passes (valid whatever the filter shares between pixels) plus the reference's
//! own per-pixel variance (summed as if its pixels were independent: a small term, since
//! the reference has many more samples). `z = error / standard error`.
//!
//! The passes of one stream are strata of one stratified set, which varies less than
//! independent passes would: the between-pass spread then overstates the standard error
//! and the z-scores understate a bias (conservative: a large |z| is a real bias). With
//! few passes the spread itself is noisy (a t distribution with passes − 1 degrees of
//! freedom), so [`Bias::passes`] is reported with every z, and renders of fewer than
//! [`MIN_PASSES_FOR_Z`] passes get none (NaN).

use crate::metrics::{luminance, Reference};

/// The fewest passes a z-score is given for: below it the between-pass spread is too
/// noisy (with 2 passes one degree of freedom; |z| > 4 by chance 16% of the time).
pub const MIN_PASSES_FOR_Z: u32 = 8;

/// Cells per side of the grid.
pub const GRID: usize = 4;

/// Regions: the whole image, then the cells row by row.
pub const REGIONS: usize = 1 + GRID * GRID;

/// Per region, the sum over passes of the pass's mean luminance and of its square.
#[derive(Debug, Clone, PartialEq)]
pub struct RegionSums {
    /// `[sum, sum of squares]` per region.
    pub sums: [[f64; 2]; REGIONS],
    /// Passes added.
    pub passes: u32,
}

impl Default for RegionSums {
    fn default() -> Self {
        Self {
            sums: [[0.0; 2]; REGIONS],
            passes: 0,
        }
    }
}

/// The 4×4 cell (1-based region index) of pixel `i` of a `w`×`h` image.
#[inline]
fn cell_of(i: usize, w: usize, h: usize) -> usize {
    let (px, py) = (i % w.max(1), i / w.max(1));
    1 + (py * GRID / h.max(1)) * GRID + px * GRID / w.max(1)
}

/// The region means of the luminances `lum` of a `w`×`h` image: whole image first.
pub fn region_means(lum: impl Iterator<Item = f64>, w: usize, h: usize) -> [f64; REGIONS] {
    let mut sum = [0.0; REGIONS];
    let mut count = [0usize; REGIONS];
    for (i, y) in lum.enumerate() {
        let cell = cell_of(i, w, h);
        sum[0] += y;
        count[0] += 1;
        sum[cell] += y;
        count[cell] += 1;
    }
    let mut out = [f64::NAN; REGIONS];
    for r in 0..REGIONS {
        if count[r] > 0 {
            out[r] = sum[r] / count[r] as f64;
        }
    }
    out
}

impl RegionSums {
    /// Adds one pass's region means.
    pub fn add(&mut self, means: &[f64; REGIONS]) {
        for (s, m) in self.sums.iter_mut().zip(means) {
            s[0] += m;
            s[1] += m * m;
        }
        self.passes += 1;
    }

    /// Per region, the mean over passes and the variance of that mean (NaN with fewer
    /// than [`MIN_PASSES_FOR_Z`] passes).
    pub fn mean_and_variance(&self) -> [(f64, f64); REGIONS] {
        let p = f64::from(self.passes);
        let mut out = [(f64::NAN, f64::NAN); REGIONS];
        if self.passes == 0 {
            return out;
        }
        for (o, s) in out.iter_mut().zip(&self.sums) {
            let m = s[0] / p;
            let v = if self.passes >= MIN_PASSES_FOR_Z {
                (s[1] / p - m * m).max(0.0) / (p - 1.0)
            } else {
                f64::NAN
            };
            *o = (m, v);
        }
        out
    }
}

/// The measured bias of one region.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RegionBias {
    /// Mean signed error relative to the reference's mean (0.01: 1% too bright).
    pub relative: f64,
    /// The error over its standard error.
    pub z: f64,
}

/// The measured bias of one render.
#[derive(Debug, Clone, PartialEq)]
pub struct Bias {
    /// The whole image.
    pub image: RegionBias,
    /// The 4×4 cells, row by row.
    pub cells: Vec<RegionBias>,
    /// Passes the z-scores come from.
    pub passes: u32,
}

impl Bias {
    /// The cell with the largest |z| (NaN-free when any cell has a z).
    pub fn worst_cell(&self) -> RegionBias {
        self.cells
            .iter()
            .copied()
            .filter(|c| c.z.is_finite())
            .max_by(|a, b| a.z.abs().total_cmp(&b.z.abs()))
            .unwrap_or(RegionBias {
                relative: f64::NAN,
                z: f64::NAN,
            })
    }

    /// Measured against `reference` from the passes' region sums.
    pub fn measure(sums: &RegionSums, reference: &Reference) -> Self {
        let (w, h) = (reference.image.width, reference.image.height);
        let ref_means = region_means(reference.image.data.iter().map(|p| luminance(*p)), w, h);
        // The variance of the reference's region means, its pixels taken as independent.
        let mut ref_var = [0.0; REGIONS];
        let mut count = [0usize; REGIONS];
        for (i, v) in reference.lum_variance.iter().enumerate() {
            for r in [0, cell_of(i, w, h)] {
                ref_var[r] += v;
                count[r] += 1;
            }
        }
        let test = sums.mean_and_variance();
        let region = |r: usize| {
            let n = count[r].max(1) as f64;
            let (m, v) = test[r];
            let d = m - ref_means[r];
            RegionBias {
                relative: if ref_means[r] > 0.0 {
                    d / ref_means[r]
                } else {
                    f64::NAN
                },
                z: d / (v + ref_var[r] / (n * n)).sqrt(),
            }
        };
        Self {
            image: region(0),
            cells: (1..REGIONS).map(region).collect(),
            passes: sums.passes,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ocv_render::image::Image;

    fn reference(v: f64) -> Reference {
        Reference::exact(Image {
            width: 8,
            height: 8,
            data: vec![[v; 3]; 64],
        })
    }

    #[test]
    fn cells_split_the_image_four_by_four() {
        // Pixel value = its cell index: every cell's mean is its own index.
        let (w, h) = (10, 7);
        let lum = (0..w * h).map(|i| ((i / w) * GRID / h * GRID + (i % w) * GRID / w) as f64);
        let m = region_means(lum, w, h);
        for (c, v) in m[1..].iter().enumerate() {
            assert_eq!(*v, c as f64);
        }
    }

    #[test]
    fn unbiased_passes_have_small_z_and_a_biased_one_a_large_z() {
        let r = reference(1.0);
        // Pass means alternate around 1 (no bias) or around 1.02 (2% too bright).
        for (offset, biased) in [(0.0, false), (0.02, true)] {
            let mut s = RegionSums::default();
            for k in 0..40 {
                let m = 1.0 + offset + if k % 2 == 0 { 0.01 } else { -0.01 };
                s.add(&[m; REGIONS]);
            }
            let b = Bias::measure(&s, &r);
            assert_eq!(b.passes, 40);
            assert!((b.image.relative - offset).abs() < 1e-12);
            assert_eq!(b.image.z.abs() > 4.0, biased, "z = {}", b.image.z);
            assert_eq!(b.worst_cell().z.abs() > 4.0, biased);
        }
    }

    #[test]
    fn too_few_passes_have_no_z() {
        let mut s = RegionSums::default();
        for k in 1..MIN_PASSES_FOR_Z {
            s.add(&[1.5 + f64::from(k % 2) * 1e-3; REGIONS]);
        }
        let b = Bias::measure(&s, &reference(1.0));
        assert!((b.image.relative - 0.5).abs() < 1e-3);
        assert!(b.image.z.is_nan());
        assert!(b.worst_cell().z.is_nan());
    }
}
