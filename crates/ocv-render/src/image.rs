//! Images and their files: linear EXR (float32 RGB) and an sRGB PNG preview, both written
//! atomically (to a temporary file beside the target, then renamed).

use std::path::{Path, PathBuf};

/// A linear RGB image.
#[derive(Debug, Clone, PartialEq)]
pub struct Image {
    /// Width.
    pub width: usize,
    /// Height.
    pub height: usize,
    /// Row-major pixels.
    pub data: Vec<[f64; 3]>,
}

fn temp_path(path: &Path) -> PathBuf {
    let mut name = path
        .file_name()
        .map(|n| n.to_os_string())
        .unwrap_or_default();
    name.push(format!(".tmp{}", std::process::id()));
    path.with_file_name(name)
}

fn commit(tmp: &Path, path: &Path) -> Result<(), String> {
    std::fs::rename(tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(tmp);
        format!("cannot write {}: {e}", path.display())
    })
}

/// Writes `bytes` to `path` atomically: to a temporary file beside it, then renamed (an
/// interrupted write never leaves a truncated file under the real name).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), String> {
    let tmp = temp_path(path);
    if let Err(e) = std::fs::write(&tmp, bytes) {
        let _ = std::fs::remove_file(&tmp);
        return Err(format!("cannot write {}: {e}", path.display()));
    }
    commit(&tmp, path)
}

/// Writes 8-bit RGB pixels (`3 · width · height` bytes, row-major) as a PNG, atomically.
pub fn write_png_rgb8(
    path: &Path,
    width: usize,
    height: usize,
    bytes: &[u8],
) -> Result<(), String> {
    let mut buf = Vec::new();
    let encoded = (|| -> Result<(), String> {
        let mut enc = png::Encoder::new(&mut buf, width as u32, height as u32);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header().map_err(|e| e.to_string())?;
        writer.write_image_data(bytes).map_err(|e| e.to_string())?;
        writer.finish().map_err(|e| e.to_string())
    })();
    encoded.map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    write_atomic(path, &buf)
}

impl Image {
    /// Writes a float32 RGB OpenEXR file.
    pub fn write_exr(&self, path: &Path) -> Result<(), String> {
        let tmp = temp_path(path);
        let (w, data) = (self.width, &self.data);
        exr::prelude::write_rgb_file(&tmp, self.width, self.height, |x, y| {
            let p = data[y * w + x];
            (p[0] as f32, p[1] as f32, p[2] as f32)
        })
        .map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            format!("cannot write {}: {e}", path.display())
        })?;
        commit(&tmp, path)
    }

    /// Writes an 8-bit sRGB PNG (values clamped to [0, 1]).
    pub fn write_png(&self, path: &Path) -> Result<(), String> {
        let bytes: Vec<u8> = self
            .data
            .iter()
            .flat_map(|p| p.map(|v| (srgb(v) * 255.0 + 0.5) as u8))
            .collect();
        write_png_rgb8(path, self.width, self.height, &bytes)
    }

    /// Reads the first RGB(A) layer of an EXR file.
    pub fn read_exr(path: &Path) -> Result<Self, String> {
        use exr::prelude::*;
        let img = read_first_rgba_layer_from_file(
            path,
            |res, _| {
                (
                    res.width(),
                    res.height(),
                    vec![[0.0f64; 3]; res.width() * res.height()],
                )
            },
            |(w, _, px), pos, (r, g, b, _a): (f32, f32, f32, f32)| {
                px[pos.y() * *w + pos.x()] = [f64::from(r), f64::from(g), f64::from(b)]
            },
        )
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let (width, height, data) = img.layer_data.channel_data.pixels;
        Ok(Self {
            width,
            height,
            data,
        })
    }

    /// Mean of every channel over the image.
    pub fn mean(&self) -> [f64; 3] {
        let n = self.data.len().max(1) as f64;
        let mut m = [0.0; 3];
        for p in &self.data {
            for c in 0..3 {
                m[c] += p[c] / n;
            }
        }
        m
    }
}

/// Linear → sRGB transfer, clamped to [0, 1].
pub fn srgb(v: f64) -> f64 {
    let v = if v.is_finite() {
        v.clamp(0.0, 1.0)
    } else {
        0.0
    };
    if v <= 0.003_130_8 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    }
}
