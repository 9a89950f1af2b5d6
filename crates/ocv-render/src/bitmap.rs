//! `bitmap` textures: PNG (8/16-bit, grey/RGB with or without alpha, palettes), JPEG,
//! Radiance `.hdr` and OpenEXR images, looked up as Mitsuba 3 does.
//!
//! | parameter | type | default |
//! |---|---|---|
//! | `filename` | string | required |
//! | `filter_type` | `bilinear` / `nearest` | `bilinear` |
//! | `wrap_mode` | `repeat` / `mirror` / `clamp` | `repeat` |
//! | `raw` | boolean (PNG, JPEG: skip the sRGB → linear conversion) | false |
//! | `to_uv` | transform | identity |
//!
//! uv (0, 0) is the top-left corner of the image (the first row of the file), pixel
//! centres sit at `(i + ½) / width`; bilinear interpolation happens on linear values.
//!
//! ```xml
//! <texture type="bitmap" name="reflectance"><string name="filename" value="wood.png"/></texture>
//! ```

use std::path::Path;

use crate::math::{Color, Transform, Vec3};
use crate::scene::props::Props;
use crate::scene::{SceneError, SceneResult};
use crate::texture::Texture;

/// Interpolation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FilterType {
    /// Nearest pixel.
    Nearest,
    /// Bilinear.
    Bilinear,
}

/// What happens outside [0, 1].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WrapMode {
    /// Tile.
    Repeat,
    /// Tile mirrored.
    Mirror,
    /// Clamp to the edge.
    Clamp,
}

/// A loaded image texture (linear RGB).
#[derive(Debug, Clone, PartialEq)]
pub struct Bitmap {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Row-major pixels, row 0 on top (shared by the copies of a texture).
    pub data: std::sync::Arc<[Color]>,
    /// Interpolation.
    pub filter: FilterType,
    /// Wrapping.
    pub wrap: WrapMode,
    /// Transform of the uv coordinates.
    pub to_uv: Transform,
    mean: Color,
    max: Color,
}

fn srgb_to_linear(v: f64) -> f64 {
    if v <= 0.04045 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

/// `bitmap`: `filename` (PNG or EXR, relative to the scene file), `filter_type`
/// (bilinear/nearest), `wrap_mode` (repeat/mirror/clamp), `raw`, `to_uv`.
pub fn from_props(p: &mut Props<'_>) -> SceneResult<Texture> {
    let (file, fnode) = p.string("filename")?.ok_or_else(|| {
        SceneError::at(
            &p.node().loc,
            "a bitmap texture needs a \"filename\" string",
        )
    })?;
    let filter = match p.choice("filter_type", "bilinear", &["bilinear", "nearest"])? {
        "nearest" => FilterType::Nearest,
        _ => FilterType::Bilinear,
    };
    let wrap = match p.choice("wrap_mode", "repeat", &["repeat", "mirror", "clamp"])? {
        "mirror" => WrapMode::Mirror,
        "clamp" => WrapMode::Clamp,
        _ => WrapMode::Repeat,
    };
    let raw = p.bool("raw", false)?;
    // Mitsuba's storage precision: "auto" and "variant" keep full precision, as ocv always
    // does; the reduced ones would round the values, which ocv does not imitate.
    p.choice("format", "auto", &["auto", "variant"])?;
    let to_uv = p.transform("to_uv")?;
    let path = fnode.loc.dir().join(&file);
    let loc = fnode.attr("value").map_or(&fnode.loc, |a| &a.loc);
    let (w, h, data) = Bitmap::read(&path, raw).map_err(|e| {
        SceneError::at(loc, e).hint(format!(
            "{}; PNG and EXR are supported",
            crate::scene::RESOURCE_HINT
        ))
    })?;
    if w == 0 || h == 0 {
        return Err(SceneError::at(loc, format!("{} is empty", path.display())));
    }
    Ok(Texture::Bitmap(Box::new(Bitmap::new(
        w, h, data, filter, wrap, to_uv,
    ))))
}

impl Bitmap {
    /// A texture from linear pixels.
    pub fn new(
        width: usize,
        height: usize,
        data: Vec<Color>,
        filter: FilterType,
        wrap: WrapMode,
        to_uv: Transform,
    ) -> Self {
        let n = data.len().max(1) as f64;
        let mean = data.iter().fold(Color::ZERO, |a, c| a + *c) / n;
        let max = data.iter().fold(Color::ZERO, |a, c| a.zip(*c, f64::max));
        Self {
            width,
            height,
            data: data.into(),
            filter,
            wrap,
            to_uv,
            mean,
            max,
        }
    }

    /// Reads a PNG, JPEG, HDR or EXR file into linear RGB (`raw`: PNG and JPEG values are
    /// used as they are).
    pub fn read(path: &Path, raw: bool) -> Result<(usize, usize, Vec<Color>), String> {
        crate::scene::xml::regular_file_len(path, "image")?;
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("exr") => {
                let meta = exr::meta::MetaData::read_from_file(path, false)
                    .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
                for h in &meta.headers {
                    check_pixels(path, h.layer_size.width(), h.layer_size.height())?;
                }
                let img = crate::image::Image::read_exr(path)?;
                Ok((
                    img.width,
                    img.height,
                    img.data.into_iter().map(Color::from_array).collect(),
                ))
            }
            Some("png") => read_png(path, raw),
            Some("jpg" | "jpeg" | "hdr") => read_with_image(path, raw),
            _ => Err(format!(
                "{}: unsupported image format (use .png, .jpg, .hdr or .exr)",
                path.display()
            )),
        }
    }

    fn texel(&self, x: i64, y: i64) -> Color {
        let wrap = |i: i64, n: usize| -> usize {
            let n = n as i64;
            let j = match self.wrap {
                WrapMode::Repeat => i.rem_euclid(n),
                WrapMode::Clamp => i.clamp(0, n - 1),
                WrapMode::Mirror => {
                    let m = i.rem_euclid(2 * n);
                    if m < n {
                        m
                    } else {
                        2 * n - 1 - m
                    }
                }
            };
            j as usize
        };
        self.data[wrap(y, self.height) * self.width + wrap(x, self.width)]
    }

    /// The value at surface coordinates `uv`.
    pub fn eval(&self, uv: [f64; 2]) -> Color {
        let p = self.to_uv.point(Vec3::new(uv[0], uv[1], 0.0));
        if !(p.x.is_finite() && p.y.is_finite()) {
            return Color::ZERO;
        }
        let (x, y) = (p.x * self.width as f64, p.y * self.height as f64);
        match self.filter {
            FilterType::Nearest => self.texel(x.floor() as i64, y.floor() as i64),
            FilterType::Bilinear => {
                let (x, y) = (x - 0.5, y - 0.5);
                let (x0, y0) = (x.floor(), y.floor());
                let (fx, fy) = (x - x0, y - y0);
                let (x0, y0) = (x0 as i64, y0 as i64);
                self.texel(x0, y0) * ((1.0 - fx) * (1.0 - fy))
                    + self.texel(x0 + 1, y0) * (fx * (1.0 - fy))
                    + self.texel(x0, y0 + 1) * ((1.0 - fx) * fy)
                    + self.texel(x0 + 1, y0 + 1) * (fx * fy)
            }
        }
    }

    /// The gradient `(∂/∂u, ∂/∂v)` of the luminance of [`Self::eval`] (zero almost
    /// everywhere when nearest-filtered). As Mitsuba's `eval_1_grad`, from the four texels
    /// of the bilinear lookup; the chain rule through `to_uv` is exact (Mitsuba scales by
    /// the resolution after the transform, which differs for rotated uv on a non-square
    /// image).
    pub fn eval_grad(&self, uv: [f64; 2]) -> [f64; 2] {
        if self.filter == FilterType::Nearest {
            return [0.0; 2];
        }
        let p = self.to_uv.point(Vec3::new(uv[0], uv[1], 0.0));
        if !(p.x.is_finite() && p.y.is_finite()) {
            return [0.0; 2];
        }
        let (x, y) = (
            p.x * self.width as f64 - 0.5,
            p.y * self.height as f64 - 0.5,
        );
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let (x0, y0) = (x0 as i64, y0 as i64);
        let f00 = self.texel(x0, y0).luminance();
        let f10 = self.texel(x0 + 1, y0).luminance();
        let f01 = self.texel(x0, y0 + 1).luminance();
        let f11 = self.texel(x0 + 1, y0 + 1).luminance();
        // Per pixel of x and y, then per unit of the transformed (x, y), then of (u, v).
        let dfx = ((1.0 - fy) * (f10 - f00) + fy * (f11 - f01)) * self.width as f64;
        let dfy = ((1.0 - fx) * (f01 - f00) + fx * (f11 - f10)) * self.height as f64;
        let du = self.to_uv.vector(Vec3::new(1.0, 0.0, 0.0));
        let dv = self.to_uv.vector(Vec3::new(0.0, 1.0, 0.0));
        [dfx * du.x + dfy * du.y, dfx * dv.x + dfy * dv.y]
    }

    /// Mean over the pixels.
    pub fn mean(&self) -> Color {
        self.mean
    }

    /// Largest value per channel.
    pub fn max(&self) -> Color {
        self.max
    }
}

/// JPEG (8-bit sRGB, linearised unless `raw`) and Radiance RGBE `.hdr` (linear), decoded
/// by the `image` crate.
fn read_with_image(path: &Path, raw: bool) -> Result<(usize, usize, Vec<Color>), String> {
    let (w, h) = image::ImageReader::open(path)
        .map_err(|e| format!("cannot open {}: {e}", path.display()))?
        .with_guessed_format()
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?
        .into_dimensions()
        .map_err(|e| format!("cannot decode {}: {e}", path.display()))?;
    check_pixels(path, w as usize, h as usize)?;
    let img = image::ImageReader::open(path)
        .map_err(|e| format!("cannot open {}: {e}", path.display()))?
        .with_guessed_format()
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?
        .decode()
        .map_err(|e| format!("cannot decode {}: {e}", path.display()))?;
    let (w, h) = (img.width() as usize, img.height() as usize);
    let float = matches!(
        img,
        image::DynamicImage::ImageRgb32F(_) | image::DynamicImage::ImageRgba32F(_)
    );
    let data = if float {
        img.to_rgb32f()
            .pixels()
            .map(|p| Color::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2])))
            .collect()
    } else {
        let lin = |v: u8| {
            let x = f64::from(v) / 255.0;
            if raw {
                x
            } else {
                srgb_to_linear(x)
            }
        };
        img.to_rgb8()
            .pixels()
            .map(|p| Color::new(lin(p[0]), lin(p[1]), lin(p[2])))
            .collect()
    };
    Ok((w, h, data))
}

/// Refuses an image whose header claims more pixels than the `image-pixels` limit, or
/// more than the machine's free memory holds, before anything is allocated for it.
fn check_pixels(path: &Path, w: usize, h: usize) -> Result<(), String> {
    let pixels = (w as u64).saturating_mul(h as u64);
    crate::scene::limits::check("image-pixels", pixels).map_err(|e| {
        format!(
            "{}: the image claims {w}×{h} pixels: {e} ({})",
            path.display(),
            e.hint()
        )
    })?;
    // Linear RGB in f64 and the decoder's buffer.
    let need = pixels.saturating_mul(std::mem::size_of::<Color>() as u64 + 8);
    match crate::scene::limits::available_memory() {
        Some(free) if need > free => Err(format!(
            "{}: the image claims {w}×{h} pixels, which need about {:.1} GiB; {:.1} GiB of memory are free",
            path.display(),
            need as f64 / 2f64.powi(30),
            free as f64 / 2f64.powi(30)
        )),
        _ => Ok(()),
    }
}

fn read_png(path: &Path, raw: bool) -> Result<(usize, usize, Vec<Color>), String> {
    let file =
        std::fs::File::open(path).map_err(|e| format!("cannot open {}: {e}", path.display()))?;
    let mut decoder = png::Decoder::new(std::io::BufReader::new(file));
    decoder.set_transformations(png::Transformations::EXPAND);
    let mut reader = decoder
        .read_info()
        .map_err(|e| format!("{}: not a valid PNG: {e}", path.display()))?;
    let (w, h) = (reader.info().width as usize, reader.info().height as usize);
    check_pixels(path, w, h)?;
    // zlib expands at most about 1032:1, so a file far too small for the pixels its header
    // claims is damaged: refused before its buffer is allocated.
    let file_len = std::fs::metadata(path).map_or(u64::MAX, |m| m.len());
    let least = (h as u64).saturating_mul(1 + w as u64 / 8) / 1100;
    if file_len < least {
        return Err(format!(
            "{}: damaged PNG: {file_len} bytes cannot hold the {w}×{h} pixels its header claims",
            path.display()
        ));
    }
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| format!("{}: the image is too large", path.display()))?;
    let mut buf = vec![0; size];
    let info = reader
        .next_frame(&mut buf)
        .map_err(|e| format!("{}: damaged PNG data: {e}", path.display()))?;
    let (w, h) = (info.width as usize, info.height as usize);
    let channels = info.color_type.samples();
    let sixteen = info.bit_depth == png::BitDepth::Sixteen;
    let bytes = if sixteen { 2 } else { 1 };
    let stride = info.line_size;
    let mut data = Vec::with_capacity(w * h);
    for y in 0..h {
        let row = &buf[y * stride..y * stride + w * channels * bytes];
        for x in 0..w {
            let get = |c: usize| -> f64 {
                let i = (x * channels + c) * bytes;
                let v = if sixteen {
                    f64::from(u16::from_be_bytes([row[i], row[i + 1]])) / 65535.0
                } else {
                    f64::from(row[i]) / 255.0
                };
                if raw {
                    v
                } else {
                    srgb_to_linear(v)
                }
            };
            let c = match channels {
                1 | 2 => Color::splat(get(0)),
                _ => Color::new(get(0), get(1), get(2)),
            };
            data.push(c);
        }
    }
    Ok((w, h, data))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn two_by_two(filter: FilterType) -> Bitmap {
        let data = vec![
            Color::new(1.0, 0.0, 0.0),
            Color::new(0.0, 1.0, 0.0),
            Color::new(0.0, 0.0, 1.0),
            Color::ONE,
        ];
        Bitmap::new(2, 2, data, filter, WrapMode::Repeat, Transform::IDENTITY)
    }

    #[test]
    fn reads_radiance_hdr_and_jpeg() {
        #![allow(clippy::unwrap_used, reason = "test code")]
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos());
        let dir = std::env::temp_dir().join(format!(
            "ocv-bitmap-hdr-jpeg-{}-{nanos}",
            std::process::id()
        ));
        std::fs::create_dir_all(&dir).unwrap();
        // HDR: linear values survive to RGBE precision (an 8-bit mantissa per channel
        // under the pixel's largest channel's exponent).
        let hdr = dir.join("a.hdr");
        let px = [
            image::Rgb([0.25f32, 4.0, 100.0]),
            image::Rgb([1.0, 0.5, 0.0]),
        ];
        let f = std::fs::File::create(&hdr).unwrap();
        image::codecs::hdr::HdrEncoder::new(f)
            .encode(&px, 2, 1)
            .unwrap();
        let (w, h, data) = Bitmap::read(&hdr, false).unwrap();
        assert_eq!((w, h), (2, 1));
        for (got, want) in data.iter().zip(&px) {
            let top = want.0.iter().fold(0.0f32, |a, &b| a.max(b));
            for c in 0..3 {
                let (g, x) = (got.to_array()[c], f64::from(want[c]));
                assert!((g - x).abs() <= f64::from(top) / 128.0, "{g} vs {x}");
            }
        }
        // JPEG: a flat grey of 8-bit value 128 is sRGB-decoded (0.2158), or not with raw.
        let jpg = dir.join("a.jpg");
        let img = image::RgbImage::from_pixel(16, 16, image::Rgb([128, 128, 128]));
        img.save(&jpg).unwrap();
        let (_, _, data) = Bitmap::read(&jpg, false).unwrap();
        assert!(
            (data[0].r - srgb_to_linear(128.0 / 255.0)).abs() < 0.01,
            "{}",
            data[0].r
        );
        let (_, _, raw) = Bitmap::read(&jpg, true).unwrap();
        assert!((raw[0].r - 128.0 / 255.0).abs() < 0.01, "{}", raw[0].r);
        // A corrupt file is an error.
        std::fs::write(dir.join("b.jpg"), b"not a jpeg").unwrap();
        assert!(Bitmap::read(&dir.join("b.jpg"), false).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn lookups_match_mitsuba() {
        // Values measured with Mitsuba 3.9's bitmap plugin on the same 2×2 image.
        let n = two_by_two(FilterType::Nearest);
        assert_eq!(n.eval([0.25, 0.25]), Color::new(1.0, 0.0, 0.0));
        assert_eq!(n.eval([0.75, 0.25]), Color::new(0.0, 1.0, 0.0));
        assert_eq!(n.eval([0.25, 0.75]), Color::new(0.0, 0.0, 1.0));
        assert_eq!(n.eval([1.2, 0.25]), Color::new(1.0, 0.0, 0.0));
        let b = two_by_two(FilterType::Bilinear);
        assert!(
            (b.eval([0.5, 0.5]) - Color::splat(0.5))
                .max_component()
                .abs()
                < 1e-12
        );
        assert!(
            (b.eval([0.0, 0.0]) - Color::splat(0.5))
                .max_component()
                .abs()
                < 1e-12
        );
        let v = b.eval([1.2, 0.25]);
        assert!((v.r - 0.9).abs() < 1e-9 && (v.g - 0.1).abs() < 1e-9 && v.b.abs() < 1e-12);
    }

    #[test]
    fn wrap_modes() {
        let mut b = two_by_two(FilterType::Nearest);
        b.wrap = WrapMode::Clamp;
        assert_eq!(b.eval([1.7, 0.25]), Color::new(0.0, 1.0, 0.0));
        b.wrap = WrapMode::Mirror;
        assert_eq!(b.eval([1.25, 0.25]), Color::new(0.0, 1.0, 0.0));
        assert_eq!(b.eval([1.75, 0.25]), Color::new(1.0, 0.0, 0.0));
    }

    #[test]
    fn damaged_files_are_errors() {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos());
        let dir = std::env::temp_dir().join(format!(
            "ocv-bitmap-hdr-jpeg-{}-{nanos}",
            std::process::id()
        ));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("bad.png");
        std::fs::write(&p, b"\x89PNG\r\n\x1a\nnot really").unwrap();
        assert!(Bitmap::read(&p, false).is_err());
        assert!(Bitmap::read(&dir.join("missing.png"), false).is_err());
        assert!(Bitmap::read(&dir.join("x.jpg"), false).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
