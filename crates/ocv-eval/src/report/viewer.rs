//! The interactive viewer: `viewer.html`, one self-contained page per report that works
//! from disk (no server, nothing fetched). It holds every scene's reference and method
//! images as HDR data: 16-bit floats, the precision of a half EXR, base64 in the page. Its
//! script (`templates/viewer.html`) flips between them with the number keys as tev does.
//! It also offers:
//!
//! - zoom and pan at pixel-exact power-of-two magnifications, the same for every image;
//! - exposure, and false colour of log luminance;
//! - relative-error maps, each with its colour bar;
//! - a readout of the pixel under the cursor;
//! - the scene's table of errors and ratios to the plain baseline;
//! - the command line, version and times that produced it.

use serde::Serialize;

use super::analysis::percentile;
use super::html::Table;
use super::tables::markdown;
use crate::compare::SceneComparison;
use crate::metrics::luminance;
use ocv_render::image::Image;

const TEMPLATE: &str = include_str!("templates/viewer.html");
/// Where the template takes its data.
const SLOT: &str = "/*OCV-VIEWER-DATA*/null";

/// Who made the report, for its footer.
#[derive(Debug, Clone, Serialize, Default)]
pub struct ViewerMeta {
    /// The command line.
    pub command: String,
    /// `ocv`'s version.
    pub version: String,
}

impl ViewerMeta {
    /// This process's command line and the crate's version.
    pub fn of_this_process() -> Self {
        Self {
            command: std::env::args()
                .map(|a| if a.contains(' ') { format!("'{a}'") } else { a })
                .collect::<Vec<_>>()
                .join(" "),
            version: env!("CARGO_PKG_VERSION").to_string(),
        }
    }
}

#[derive(Serialize)]
struct ViewerImage {
    label: String,
    /// Render seconds (None for the reference).
    seconds: Option<f64>,
    /// Samples per pixel.
    spp: u64,
    /// RGB, row by row from the top, as little-endian IEEE half floats, base64.
    data: String,
}

#[derive(Serialize)]
struct ViewerScene {
    name: String,
    width: usize,
    height: usize,
    mode: &'static str,
    images: Vec<ViewerImage>,
    table: Table,
    /// Range of the false-colour luminance scale (the reference's 1st and 99.5th
    /// percentiles of positive luminance).
    lum_range: [f64; 2],
    /// Top of the relative-error scale (99th percentile over every method's pixels).
    error_max: f64,
}

#[derive(Serialize)]
struct ViewerData<'a> {
    title: &'a str,
    meta: &'a ViewerMeta,
    scenes: Vec<ViewerScene>,
}

/// Standard base64 of `bytes`.
fn base64(bytes: &[u8]) -> String {
    const ABC: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                s.push(char::from(ABC[((n >> (18 - 6 * k)) & 63) as usize]));
            } else {
                s.push('=');
            }
        }
    }
    s
}

/// The image as base64 half floats (non-finite values as 0).
fn encode(img: &Image) -> String {
    let mut bytes = Vec::with_capacity(img.data.len() * 6);
    for p in &img.data {
        for v in p {
            let v = if v.is_finite() { *v } else { 0.0 };
            bytes.extend_from_slice(&half::f16::from_f64(v).to_le_bytes());
        }
    }
    base64(&bytes)
}

/// Relative error `|x − r| / (r + 0.01)`, mean over channels, per pixel.
fn relative_error(img: &Image, r: &Image) -> Vec<f64> {
    img.data
        .iter()
        .zip(&r.data)
        .map(|(x, y)| {
            (0..3)
                .map(|c| (x[c] - y[c]).abs() / (y[c].abs() + 0.01))
                .sum::<f64>()
                / 3.0
        })
        .collect()
}

fn scene(c: &SceneComparison, shown: Option<&[String]>) -> ViewerScene {
    let r = &c.reference.image;
    let mut images = vec![ViewerImage {
        label: "reference".into(),
        seconds: None,
        spp: c.reference_spp,
        data: encode(r),
    }];
    let mut errors = Vec::new();
    let mut mode = "equal time";
    for m in &c.methods {
        if shown.is_some_and(|s| !s.iter().any(|l| l == m.label())) {
            continue;
        }
        if m.samples.is_some() {
            mode = "equal samples";
        }
        if let Some(o) = m.shown() {
            let img = o.acc.image();
            errors.extend(relative_error(&img, r));
            images.push(ViewerImage {
                label: m.label().to_string(),
                seconds: Some(o.acc.seconds),
                spp: o.acc.spp,
                data: encode(&img),
            });
        }
    }
    let lum: Vec<f64> = r
        .data
        .iter()
        .map(|p| luminance(*p))
        .filter(|l| *l > 0.0)
        .collect();
    let lo = percentile(&lum, 0.01);
    let hi = percentile(&lum, 0.995);
    let lum_range = if hi > lo && lo > 0.0 {
        [lo, hi]
    } else {
        [1e-3, 1.0]
    };
    let error_max = percentile(&errors, 0.99);
    ViewerScene {
        name: c.name.clone(),
        width: r.width,
        height: r.height,
        mode,
        images,
        table: Table::from_markdown(&markdown(&c.rows())),
        lum_range,
        error_max: if error_max > 0.0 { error_max } else { 1.0 },
    }
}

/// The viewer page of `cs` (only the methods labelled in `shown`, when given).
pub fn page(
    title: &str,
    cs: &[SceneComparison],
    shown: Option<&[String]>,
    meta: &ViewerMeta,
) -> Result<String, String> {
    let data = ViewerData {
        title,
        meta,
        scenes: cs.iter().map(|c| scene(c, shown)).collect(),
    };
    let json = serde_json::to_string(&data).map_err(|e| e.to_string())?;
    // Inside <script>, `</script>` or `<!--` in a label must not end the script.
    let json = json.replace('<', "\\u003c");
    if !TEMPLATE.contains(SLOT) {
        return Err("the viewer template has no data slot".into());
    }
    Ok(TEMPLATE.replace(SLOT, &json))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_the_rfc_examples() {
        for (raw, enc) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(raw.as_bytes()), enc);
        }
    }

    #[test]
    fn images_are_half_floats_in_pixel_order() {
        let img = Image {
            width: 2,
            height: 1,
            data: vec![[1.0, 0.5, -2.0], [f64::NAN, 65504.0, 0.0]],
        };
        // 1.0 = 0x3c00, 0.5 = 0x3800, -2 = 0xc000, NaN → 0, 65504 = 0x7bff.
        let want = [0x00, 0x3c, 0x00, 0x38, 0x00, 0xc0, 0, 0, 0xff, 0x7b, 0, 0];
        assert_eq!(encode(&img), base64(&want));
    }
}
