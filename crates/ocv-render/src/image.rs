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

/// Writes several files so that they land together: every one to a temporary file beside
/// its target first, then all renamed (if any write fails, none is renamed and the old
/// files stay).
pub fn write_all_atomic(files: &[(PathBuf, Vec<u8>)]) -> Result<(), String> {
    let mut temps = Vec::new();
    for (path, bytes) in files {
        let tmp = temp_path(path);
        if let Err(e) = std::fs::write(&tmp, bytes) {
            let _ = std::fs::remove_file(&tmp);
            for t in &temps {
                let _ = std::fs::remove_file(t);
            }
            return Err(format!("cannot write {}: {e}", path.display()));
        }
        temps.push(tmp);
    }
    for (tmp, (path, _)) in temps.iter().zip(files) {
        commit(tmp, path)?;
    }
    Ok(())
}

/// Encodes 8-bit RGB pixels (`3 · width · height` bytes, row-major) as a PNG.
pub fn png_rgb8_bytes(width: usize, height: usize, bytes: &[u8]) -> Result<Vec<u8>, String> {
    let mut buf = Vec::new();
    let mut enc = png::Encoder::new(&mut buf, width as u32, height as u32);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    // fdeflate's PNG-tuned deflate: the default (zlib level 6 through miniz_oxide) took
    // most of the time of writing a render's files.
    enc.set_compression(png::Compression::Fast);
    let mut writer = enc.write_header().map_err(|e| e.to_string())?;
    writer.write_image_data(bytes).map_err(|e| e.to_string())?;
    writer.finish().map_err(|e| e.to_string())?;
    Ok(buf)
}

/// Writes 8-bit RGB pixels (`3 · width · height` bytes, row-major) as a PNG, atomically.
pub fn write_png_rgb8(
    path: &Path,
    width: usize,
    height: usize,
    bytes: &[u8],
) -> Result<(), String> {
    let buf = png_rgb8_bytes(width, height, bytes)
        .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    write_atomic(path, &buf)
}

impl Image {
    /// Writes a float32 RGB OpenEXR file, atomically.
    pub fn write_exr(&self, path: &Path) -> Result<(), String> {
        let bytes = self
            .exr_bytes(&[])
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        write_atomic(path, &bytes)
    }

    /// Encodes a float32 RGB OpenEXR file (RLE, 64×64 tiles) with `meta` (name, value)
    /// in its header, as the text attribute `ocv` of `name: value` lines. The tiles are written in increasing order, so
    /// the same pixels always give the same bytes (completion order would not).
    pub fn exr_bytes(&self, meta: &[(String, String)]) -> Result<Vec<u8>, String> {
        use exr::prelude::*;
        let (w, data) = (self.width, &self.data);
        let channels = SpecificChannels::rgb(|Vec2(x, y): Vec2<usize>| {
            let p = data[y * w + x];
            (p[0] as f32, p[1] as f32, p[2] as f32)
        });
        let encoding = Encoding {
            line_order: LineOrder::Increasing,
            ..Encoding::FAST_LOSSLESS
        };
        let mut attributes = LayerAttributes::default();
        if !meta.is_empty() {
            // One attribute, `ocv`, holding `name: value` lines: the crate keeps
            // attributes in a HashMap, whose order (and so the file's bytes) would vary
            // from run to run. EXR text is Latin-1: anything else is written escaped.
            let lines: Vec<String> = meta.iter().map(|(k, v)| format!("{k}: {v}")).collect();
            let joined = lines.join("\n");
            let text = Text::new_or_none(&joined).unwrap_or_else(|| {
                Text::new_or_none(joined.escape_default().to_string()).unwrap_or_default()
            });
            attributes
                .other
                .insert(Text::from("ocv"), AttributeValue::Text(text));
        }
        let layer = Layer::new((self.width, self.height), attributes, encoding, channels);
        let mut out = std::io::Cursor::new(Vec::new());
        Image::from_layer(layer)
            .write()
            .to_buffered(&mut out)
            .map_err(|e| e.to_string())?;
        Ok(out.into_inner())
    }

    /// Writes an 8-bit sRGB PNG (values clamped to [0, 1]), atomically.
    pub fn write_png(&self, path: &Path) -> Result<(), String> {
        let buf = self
            .png_bytes()
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        write_atomic(path, &buf)
    }

    /// Encodes an 8-bit sRGB PNG (values clamped to [0, 1]).
    pub fn png_bytes(&self) -> Result<Vec<u8>, String> {
        let bytes: Vec<u8> = self
            .data
            .iter()
            .flat_map(|p| p.map(|v| (srgb(v) * 255.0 + 0.5) as u8))
            .collect();
        png_rgb8_bytes(self.width, self.height, &bytes)
    }

    /// Pixels with a channel beyond f32's range: finite here, +Inf or −Inf in an EXR.
    pub fn overflowing_pixels(&self) -> usize {
        self.data
            .iter()
            .filter(|p| p.iter().any(|v| v.is_finite() && (*v as f32).is_infinite()))
            .count()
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

#[cfg(test)]
mod tests {
    use super::*;

    fn noise(w: usize, h: usize) -> Image {
        let mut x = 1u64;
        let data = (0..w * h)
            .map(|_| {
                x = x.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
                [(x >> 40) as f64 / 1e7, 0.5, (x >> 50) as f64]
            })
            .collect();
        Image {
            width: w,
            height: h,
            data,
        }
    }

    /// Many tiles are compressed in parallel; the bytes must not depend on which finished
    /// first, and the metadata must be readable back.
    #[test]
    fn exr_bytes_are_deterministic_and_carry_metadata() {
        let img = noise(700, 500);
        let meta = vec![
            ("partial".to_string(), "no".to_string()),
            ("scene".to_string(), "/tmp/é.xml".to_string()),
        ];
        let first = img.exr_bytes(&meta).unwrap();
        for _ in 0..8 {
            assert!(
                img.exr_bytes(&meta).unwrap() == first,
                "EXR bytes differ between runs"
            );
        }
        let text = String::from_utf8_lossy(&first);
        assert!(
            text.contains("partial: no\nscene: /tmp/"),
            "metadata missing"
        );
        let dir = std::env::temp_dir().join(format!("ocv-exr-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("a.exr");
        write_all_atomic(&[
            (p.clone(), first),
            (dir.join("a.png"), img.png_bytes().unwrap()),
        ])
        .unwrap();
        let back = Image::read_exr(&p).unwrap();
        assert_eq!((back.width, back.height), (700, 500));
        assert_eq!(back.data[1234][0], img.data[1234][0] as f32 as f64);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn overflowing_pixels_are_counted() {
        let mut img = noise(4, 4);
        img.data[3] = [1e300, 0.0, 0.0];
        img.data[5] = [0.0, -1e39, 0.0];
        img.data[6] = [3e38, 0.0, 0.0];
        assert_eq!(img.overflowing_pixels(), 2);
    }
}
