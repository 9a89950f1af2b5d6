//! `hdrfilm` and reconstruction filters (`box`, `tent`, `gaussian`) with Mitsuba 3's
//! semantics: every sample is splatted to every pixel whose centre lies within the filter
//! radius, weighted by the separable filter, and a pixel is `Σ w L / Σ w`.

use crate::scene::props::Props;
use crate::scene::xml::Node;
use crate::scene::{SceneError, SceneResult};

/// A reconstruction filter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Filter {
    /// Box of radius ½ (one pixel).
    Box,
    /// Tent `max(0, 1 − |x|/r)`, radius `r` (default 1).
    Tent {
        /// Radius in pixels.
        radius: f64,
    },
    /// Gaussian `exp(−x²/2σ²) − exp(−r²/2σ²)` clamped at 0, `r = 4σ` (default σ = 0.5).
    Gaussian {
        /// Standard deviation in pixels.
        stddev: f64,
    },
}

impl Filter {
    /// Radius of the support in pixels.
    pub fn radius(&self) -> f64 {
        match self {
            Self::Box => 0.5,
            Self::Tent { radius } => *radius,
            Self::Gaussian { stddev } => 4.0 * stddev,
        }
    }

    /// 1-D filter value at offset `x`.
    #[inline]
    pub fn eval(&self, x: f64) -> f64 {
        self.evaluator()(x)
    }

    /// [`Self::eval`] with the filter's constants computed once (a Gaussian's cut-off
    /// `exp(−r²/2σ²)`, an `exp` per evaluation otherwise), for the many evaluations of one
    /// splat; the same values to the bit.
    #[inline]
    pub fn evaluator(&self) -> impl Fn(f64) -> f64 + Copy {
        let (alpha, floor) = match *self {
            Self::Gaussian { stddev } => {
                let alpha = -1.0 / (2.0 * stddev * stddev);
                let r = 4.0 * stddev;
                (alpha, (alpha * r * r).exp())
            }
            _ => (0.0, 0.0),
        };
        let f = *self;
        move |x: f64| match f {
            Self::Box => f64::from(x.abs() <= 0.5),
            Self::Tent { radius } => (1.0 - x.abs() / radius).max(0.0),
            Self::Gaussian { .. } => ((alpha * x * x).exp() - floor).max(0.0),
        }
    }

    /// Mitsuba plugin name.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Box => "box",
            Self::Tent { .. } => "tent",
            Self::Gaussian { .. } => "gaussian",
        }
    }
}

/// Film settings (`<film type="hdrfilm">`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FilmSpec {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Reconstruction filter.
    pub filter: Filter,
}

impl FilmSpec {
    /// Bytes one film pixel takes while rendering, at most: the merged film and the
    /// tiles' blocks (a [`Cell`] each), the variance and AOV planes, the image and its
    /// EXR/PNG encodings (measured ≈ 228 bytes for `direct` at 2000×2000).
    pub const BYTES_PER_PIXEL: u64 = 256;

    /// Refuses a film over the `film-pixels` limit or larger than the machine's free
    /// memory, before rendering (a 65536×65536 film was accepted and failed only at the
    /// end).
    pub fn check_size(&self) -> Result<(), String> {
        let pixels = u64::from(self.width) * u64::from(self.height);
        let (w, h) = (self.width, self.height);
        crate::scene::limits::check("film-pixels", pixels)
            .map_err(|e| format!("the film is {w}×{h} pixels: {e}; {}", e.hint()))?;
        let need = pixels.saturating_mul(Self::BYTES_PER_PIXEL);
        match crate::scene::limits::available_memory() {
            Some(free) if need > free => Err(format!(
                "a {w}×{h} film needs about {:.1} GiB to render; {:.1} GiB of memory are free",
                need as f64 / 2f64.powi(30),
                free as f64 / 2f64.powi(30)
            )),
            _ => Ok(()),
        }
    }
}

/// Per pixel: `Σ w L`, `Σ w`, `Σ w L²` and `Σ w²` (the last two give the variance of the
/// pixel estimate).
pub type Cell = [f64; 8];

/// A rectangle of accumulated, filter-weighted samples.
#[derive(Debug, Clone)]
pub struct Block {
    /// Left edge (may be negative: the margin for the filter).
    pub x0: i64,
    /// Top edge.
    pub y0: i64,
    /// Width.
    pub w: usize,
    /// Height.
    pub h: usize,
    /// `[wr, wg, wb, w, wr², wg², wb², w²]` per pixel, row-major.
    pub data: Vec<Cell>,
    /// Number of auxiliary channels (AOVs).
    pub aov_channels: usize,
    /// Per pixel `aov_channels + 1` numbers: `Σ w a_j` and `Σ w` over the samples that had
    /// AOV values.
    pub aov: Vec<f64>,
}

impl Block {
    /// An empty block with `k` auxiliary channels.
    pub fn with_aov(x0: i64, y0: i64, w: usize, h: usize, k: usize) -> Self {
        // Zeroed allocations (`vec!`), not zeros written: a large film's untouched pages
        // cost nothing.
        Self {
            x0,
            y0,
            w,
            h,
            data: vec![[0.0; 8]; w * h],
            aov_channels: k,
            aov: if k > 0 {
                vec![0.0; w * h * (k + 1)]
            } else {
                Vec::new()
            },
        }
    }

    /// This block's storage made into an empty block covering `[x0, x0+w) × [y0, y0+h)`
    /// with `k` auxiliary channels (no fresh memory where it is as large).
    pub fn reuse(mut self, x0: i64, y0: i64, w: usize, h: usize, k: usize) -> Self {
        (self.x0, self.y0, self.w, self.h, self.aov_channels) = (x0, y0, w, h, k);
        self.data.clear();
        self.data.resize(w * h, [0.0; 8]);
        self.aov.clear();
        if k > 0 {
            self.aov.resize(w * h * (k + 1), 0.0);
        }
        self
    }

    /// An empty block covering pixels `[x0, x0+w) × [y0, y0+h)`.
    pub fn new(x0: i64, y0: i64, w: usize, h: usize) -> Self {
        Self::with_aov(x0, y0, w, h, 0)
    }

    /// Calls `f(index, weight)` for every pixel of this block within the filter's reach
    /// of the film position `(px, py)`.
    #[inline]
    fn footprint(&self, filter: &Filter, px: f64, py: f64, mut f: impl FnMut(usize, f64)) {
        let r = filter.radius();
        let (xa, xb) = ((px - 0.5 - r).ceil() as i64, (px - 0.5 + r).floor() as i64);
        let (ya, yb) = ((py - 0.5 - r).ceil() as i64, (py - 0.5 + r).floor() as i64);
        let (xa, xb) = (xa.max(self.x0), xb.min(self.x0 + self.w as i64 - 1));
        // The filter is separable: its x weights once per sample (not once per row) where
        // the footprint is at most `MAX_SPAN` wide, as every default filter's is.
        const MAX_SPAN: usize = 16;
        let span = (xb - xa + 1).max(0) as usize;
        let eval = filter.evaluator();
        let mut wx = [0.0; MAX_SPAN];
        if span <= MAX_SPAN {
            for (i, w) in wx[..span].iter_mut().enumerate() {
                *w = eval((xa + i as i64) as f64 + 0.5 - px);
            }
        }
        for y in ya.max(self.y0)..=yb.min(self.y0 + self.h as i64 - 1) {
            let wy = eval(y as f64 + 0.5 - py);
            if wy == 0.0 {
                continue;
            }
            let row = (y - self.y0) as usize * self.w;
            for x in xa..=xb {
                let fx = if span <= MAX_SPAN {
                    wx[(x - xa) as usize]
                } else {
                    eval(x as f64 + 0.5 - px)
                };
                let w = wy * fx;
                if w != 0.0 {
                    f(row + (x - self.x0) as usize, w);
                }
            }
        }
    }

    /// Splats radiance `l` at continuous film position `(px, py)` (pixels).
    #[inline]
    pub fn splat(&mut self, filter: &Filter, px: f64, py: f64, l: [f64; 3]) {
        let mut data = std::mem::take(&mut self.data);
        self.footprint(filter, px, py, |i, w| {
            let cell = &mut data[i];
            cell[0] += w * l[0];
            cell[1] += w * l[1];
            cell[2] += w * l[2];
            cell[3] += w;
            cell[4] += w * l[0] * l[0];
            cell[5] += w * l[1] * l[1];
            cell[6] += w * l[2] * l[2];
            cell[7] += w * w;
        });
        self.data = data;
    }

    /// Splats the auxiliary values `aov` (`aov.len() == aov_channels`).
    #[inline]
    pub fn splat_aov(&mut self, filter: &Filter, px: f64, py: f64, aov: &[f64]) {
        let k = self.aov_channels;
        let mut out = std::mem::take(&mut self.aov);
        self.footprint(filter, px, py, |i, w| {
            let cell = &mut out[i * (k + 1)..(i + 1) * (k + 1)];
            for (c, a) in cell.iter_mut().zip(aov) {
                *c += w * a;
            }
            cell[k] += w;
        });
        self.aov = out;
    }

    /// Per AOV channel, the filter-weighted mean per pixel (NaN where no sample had one).
    pub fn resolve_aov(&self) -> Vec<Vec<f64>> {
        let k = self.aov_channels;
        (0..k)
            .map(|j| {
                self.aov
                    .chunks(k + 1)
                    .map(|c| if c[k] > 0.0 { c[j] / c[k] } else { f64::NAN })
                    .collect()
            })
            .collect()
    }

    /// Adds `other` (which must lie within this block's rows/columns where they overlap).
    pub fn add(&mut self, other: &Block) {
        for oy in 0..other.h {
            let y = other.y0 + oy as i64;
            if y < self.y0 || y >= self.y0 + self.h as i64 {
                continue;
            }
            for ox in 0..other.w {
                let x = other.x0 + ox as i64;
                if x < self.x0 || x >= self.x0 + self.w as i64 {
                    continue;
                }
                let (si, di) = (
                    oy * other.w + ox,
                    (y - self.y0) as usize * self.w + (x - self.x0) as usize,
                );
                let src = other.data[si];
                let dst = &mut self.data[di];
                for c in 0..8 {
                    dst[c] += src[c];
                }
                let k = self.aov_channels;
                if k > 0 && other.aov_channels == k {
                    for c in 0..=k {
                        self.aov[di * (k + 1) + c] += other.aov[si * (k + 1) + c];
                    }
                }
            }
        }
    }

    /// The normalised image `Σ w L / Σ w` (zero where no weight arrived).
    pub fn resolve(&self) -> Vec<[f64; 3]> {
        self.data
            .iter()
            .map(|c| {
                if c[3] > 0.0 {
                    [c[0] / c[3], c[1] / c[3], c[2] / c[3]]
                } else {
                    [0.0; 3]
                }
            })
            .collect()
    }

    /// Estimated variance of each pixel's value: the weighted sample variance of the
    /// samples that reached it divided by their effective count `(Σw)² / Σw²` (exact for
    /// the box filter: `s² / n`).
    pub fn resolve_variance(&self) -> Vec<[f64; 3]> {
        self.data
            .iter()
            .map(|c| {
                let n_eff = if c[7] > 0.0 { c[3] * c[3] / c[7] } else { 0.0 };
                if n_eff <= 1.0 {
                    return [0.0; 3];
                }
                [0, 1, 2].map(|k| {
                    let mean = c[k] / c[3];
                    let var = (c[4 + k] / c[3] - mean * mean).max(0.0) * n_eff / (n_eff - 1.0);
                    var / n_eff
                })
            })
            .collect()
    }
}

impl FilmSpec {
    /// `hdrfilm`: `width` (768), `height` (576), `file_format`, `pixel_format`,
    /// `component_format`, `sample_border` (accepted; ocv writes float EXR), and an `rfilter`:
    /// `box`, `tent` (`radius` 1), `gaussian` (`stddev` 0.5, the default).
    pub fn from_node(n: &Node) -> SceneResult<Self> {
        let t = n.required("type")?;
        if t.value != "hdrfilm" {
            return Err(
                SceneError::at(&t.loc, format!("unknown film type \"{}\"", t.value))
                    .hint("supported film types: hdrfilm"),
            );
        }
        let mut p = Props::new(n)?;
        let width = p.int("width", 768, 1, 1 << 16)? as u32;
        let height = p.int("height", 576, 1, 1 << 16)? as u32;
        p.choice("file_format", "openexr", &["openexr", "exr"])?;
        p.choice("pixel_format", "rgb", &["rgb", "rgba"])?;
        p.choice("component_format", "float16", &["float16", "float32"])?;
        p.bool("sample_border", false)?;
        let mut filter = Filter::Gaussian { stddev: 0.5 };
        for f in p.objects(&["rfilter"]) {
            let kind = f.required("type")?;
            let mut fp = Props::new(f)?;
            filter = match kind.value.as_str() {
                "box" => Filter::Box,
                "tent" => Filter::Tent {
                    radius: fp.float("radius", 1.0)?,
                },
                "gaussian" => Filter::Gaussian {
                    stddev: fp.float("stddev", 0.5)?,
                },
                other => {
                    return Err(SceneError::at(
                        &kind.loc,
                        format!("unknown rfilter type \"{other}\""),
                    )
                    .hint("supported: box, tent, gaussian"))
                }
            };
            fp.finish()?;
            if !(filter.radius() > 0.0 && filter.radius() <= 16.0) {
                return Err(SceneError::at(
                    &f.loc,
                    "the filter radius must be in (0, 16] pixels",
                ));
            }
        }
        p.finish()?;
        Ok(Self {
            width,
            height,
            filter,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_filter_keeps_samples_in_their_pixel() {
        let mut b = Block::new(0, 0, 3, 3);
        b.splat(&Filter::Box, 1.3, 1.7, [2.0, 0.0, 0.0]);
        b.splat(&Filter::Box, 1.6, 1.1, [4.0, 0.0, 0.0]);
        let img = b.resolve();
        assert_eq!(img[4], [3.0, 0.0, 0.0]);
        // Sample variance 2 over 2 samples: variance of the mean 1.
        assert!((b.resolve_variance()[4][0] - 1.0).abs() < 1e-12);
        assert_eq!(b.data.iter().filter(|c| c[3] > 0.0).count(), 1);
    }

    #[test]
    fn filters_are_normalisable_and_vanish_at_their_radius() {
        for f in [
            Filter::Tent { radius: 1.0 },
            Filter::Gaussian { stddev: 0.5 },
        ] {
            assert_eq!(f.eval(f.radius()), 0.0);
            assert!(f.eval(0.0) > 0.0 && f.eval(0.3) < f.eval(0.0));
        }
        // Mitsuba's Gaussian, exp(−x²/2σ²) − exp(−r²/2σ²) at r = 4σ, clamped at 0.
        for stddev in [0.5, 1.3] {
            let f = Filter::Gaussian { stddev };
            let alpha = -1.0 / (2.0 * stddev * stddev);
            let floor = (alpha * 16.0 * stddev * stddev).exp();
            for x in [0.0, 0.2, -0.7, 1.1, 4.0 * stddev - 1e-9, 7.0] {
                let want = ((alpha * x * x).exp() - floor).max(0.0);
                assert_eq!(f.eval(x).to_bits(), want.to_bits(), "σ {stddev}, x {x}");
            }
        }
        // A splat weighs each pixel by the product of the filter at its centre's offsets.
        for f in [
            Filter::Box,
            Filter::Tent { radius: 1.5 },
            Filter::Gaussian { stddev: 0.6 },
        ] {
            let mut b = Block::new(0, 0, 7, 7);
            let (px, py) = (3.3, 2.6);
            b.splat(&f, px, py, [1.0; 3]);
            for y in 0..7 {
                for x in 0..7 {
                    let w = f.eval(y as f64 + 0.5 - py) * f.eval(x as f64 + 0.5 - px);
                    assert_eq!(b.data[y * 7 + x][3].to_bits(), w.to_bits(), "{f:?} {x} {y}");
                }
            }
        }
        // A constant image stays constant under any filter.
        for f in [
            Filter::Box,
            Filter::Tent { radius: 1.0 },
            Filter::Gaussian { stddev: 0.5 },
        ] {
            let mut b = Block::new(-2, -2, 9, 9);
            for i in 0..400 {
                let (x, y) = (0.013 * i as f64 % 5.0, 0.029 * i as f64 % 5.0);
                b.splat(&f, x, y, [1.0; 3]);
            }
            for (i, v) in b.resolve().iter().enumerate() {
                if b.data[i][3] > 0.0 {
                    assert!((v[0] - 1.0).abs() < 1e-12);
                }
            }
        }
    }
}
