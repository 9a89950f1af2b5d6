//! An 8-bit sRGB raster with lines, rectangles and 8×8 bitmap text (public-domain
//! `font8x8` glyphs), written as PNG atomically. Plots, false-colour maps and crops are
//! drawn on it.

use std::path::Path;

use font8x8::UnicodeFonts;

/// An RGB colour.
pub type Rgb = [u8; 3];

/// A raster image.
#[derive(Debug, Clone, PartialEq)]
pub struct Canvas {
    /// Width.
    pub width: usize,
    /// Height.
    pub height: usize,
    /// Row-major pixels.
    pub pixels: Vec<Rgb>,
}

impl Canvas {
    /// A canvas filled with `bg`.
    pub fn new(width: usize, height: usize, bg: Rgb) -> Self {
        Self {
            width,
            height,
            pixels: vec![bg; width * height],
        }
    }

    /// Sets a pixel (ignored outside the canvas).
    #[inline]
    pub fn set(&mut self, x: i64, y: i64, c: Rgb) {
        if x >= 0 && y >= 0 && (x as usize) < self.width && (y as usize) < self.height {
            self.pixels[y as usize * self.width + x as usize] = c;
        }
    }

    /// A filled rectangle.
    pub fn fill(&mut self, x0: i64, y0: i64, w: i64, h: i64, c: Rgb) {
        for y in y0..y0 + h {
            for x in x0..x0 + w {
                self.set(x, y, c);
            }
        }
    }

    /// A rectangle outline `t` pixels thick.
    pub fn outline(&mut self, x0: i64, y0: i64, w: i64, h: i64, t: i64, c: Rgb) {
        self.fill(x0, y0, w, t, c);
        self.fill(x0, y0 + h - t, w, t, c);
        self.fill(x0, y0, t, h, c);
        self.fill(x0 + w - t, y0, t, h, c);
    }

    /// A line `t` pixels thick (Bresenham with a square brush).
    pub fn line(&mut self, a: (f64, f64), b: (f64, f64), t: i64, c: Rgb) {
        let steps = ((b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil() as i64).max(1);
        for i in 0..=steps {
            let f = i as f64 / steps as f64;
            let (x, y) = (a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1));
            let (x, y) = (x.round() as i64 - t / 2, y.round() as i64 - t / 2);
            self.fill(x, y, t, t, c);
        }
    }

    /// Text with its top-left corner at `(x, y)`, glyphs scaled by `s` (8·s pixels tall).
    /// Characters without a glyph are drawn as `?`.
    pub fn text(&mut self, x: i64, y: i64, s: i64, text: &str, c: Rgb) {
        for (i, ch) in text.chars().enumerate() {
            let g = font8x8::BASIC_FONTS
                .get(ch)
                .or_else(|| font8x8::BASIC_FONTS.get('?'))
                .unwrap_or([0; 8]);
            let gx = x + i as i64 * 8 * s;
            for (row, bits) in g.iter().enumerate() {
                for col in 0..8 {
                    if bits & (1 << col) != 0 {
                        self.fill(gx + col * s, y + row as i64 * s, s, s, c);
                    }
                }
            }
        }
    }

    /// Width in pixels of `text` at scale `s`.
    pub fn text_width(text: &str, s: i64) -> i64 {
        text.chars().count() as i64 * 8 * s
    }

    /// This canvas magnified `k` times (nearest neighbour).
    pub fn magnified(&self, k: usize) -> Self {
        let mut out = Self::new(self.width * k, self.height * k, [0; 3]);
        for y in 0..out.height {
            for x in 0..out.width {
                out.pixels[y * out.width + x] = self.pixels[(y / k) * self.width + x / k];
            }
        }
        out
    }

    /// The sub-rectangle `[x0, x0+w) × [y0, y0+h)` (clipped to the canvas).
    pub fn crop(&self, x0: usize, y0: usize, w: usize, h: usize) -> Self {
        let (x1, y1) = ((x0 + w).min(self.width), (y0 + h).min(self.height));
        let (x0, y0) = (x0.min(x1), y0.min(y1));
        let mut out = Self::new(x1 - x0, y1 - y0, [0; 3]);
        for y in y0..y1 {
            for x in x0..x1 {
                out.pixels[(y - y0) * out.width + (x - x0)] = self.pixels[y * self.width + x];
            }
        }
        out
    }

    /// Writes a PNG (to a temporary file beside `path`, then renamed).
    pub fn write_png(&self, path: &Path) -> Result<(), String> {
        let bytes: Vec<u8> = self.pixels.iter().flatten().copied().collect();
        ocv_render::image::write_png_rgb8(path, self.width, self.height, &bytes)
    }
}

/// The `magma`-like perceptual colour map at `t` in [0, 1] (black → purple → orange →
/// light yellow), from 9 control points.
pub fn colormap(t: f64) -> Rgb {
    const P: [[f64; 3]; 9] = [
        [0.0, 0.0, 4.0],
        [28.0, 16.0, 68.0],
        [79.0, 18.0, 123.0],
        [129.0, 37.0, 129.0],
        [181.0, 54.0, 122.0],
        [229.0, 80.0, 100.0],
        [251.0, 135.0, 97.0],
        [254.0, 194.0, 135.0],
        [252.0, 253.0, 191.0],
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let f = t * 8.0;
    let i = (f.floor() as usize).min(7);
    let u = f - i as f64;
    let c = |k: usize| (P[i][k] + u * (P[i + 1][k] - P[i][k])).round() as u8;
    [c(0), c(1), c(2)]
}

/// A linear image as an sRGB canvas (clamped to [0, 1]).
pub fn tonemap(img: &ocv_render::image::Image) -> Canvas {
    let q = |v: f64| (ocv_render::image::srgb(v.clamp(0.0, 1.0)) * 255.0 + 0.5) as u8;
    Canvas {
        width: img.width,
        height: img.height,
        pixels: img
            .data
            .iter()
            .map(|p| [q(p[0]), q(p[1]), q(p[2])])
            .collect(),
    }
}

/// Values as false colour, `0 → 0` and `max → 1` (NaN black).
pub fn false_colour(width: usize, height: usize, values: &[f64], max: f64) -> Canvas {
    let inv = if max > 0.0 { 1.0 / max } else { 0.0 };
    Canvas {
        width,
        height,
        pixels: values.iter().map(|v| colormap(v * inv)).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drawing_and_crops() {
        let mut c = Canvas::new(40, 20, [255; 3]);
        c.text(1, 1, 1, "A1", [0; 3]);
        assert!(c.pixels.contains(&[0; 3]));
        c.line((0.0, 19.0), (39.0, 19.0), 1, [9; 3]);
        assert_eq!(c.pixels[19 * 40 + 20], [9; 3]);
        let k = c.crop(30, 15, 20, 20);
        assert_eq!((k.width, k.height), (10, 5));
        let m = k.magnified(3);
        assert_eq!((m.width, m.height), (30, 15));
        assert_eq!(m.pixels[14 * 30 + 29], k.pixels[4 * 10 + 9]);
        assert_eq!(colormap(0.0), [0, 0, 4]);
        assert_eq!(colormap(1.0), [252, 253, 191]);
        assert_eq!(colormap(f64::NAN), [0, 0, 4]);
    }
}
