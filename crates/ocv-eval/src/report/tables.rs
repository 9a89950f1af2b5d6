//! Serialising results: the Markdown table (for terminals and README files), CSV (the
//! `csv` crate, so every field is quoted as needed) and JSON (serde, with the schema as
//! the types below).

use std::fmt::Write as _;

use serde::Serialize;

use crate::compare::{Row, SceneComparison};

/// A number with 3–4 significant digits (scientific outside [1e-3, 1000)).
pub fn fmt_sig(v: f64) -> String {
    if v.is_nan() {
        return "—".into();
    }
    if !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if !(0.1..1000.0).contains(&a) {
        // Small values (relMSE is often 1e-5 … 1e-2) keep four significant digits.
        format!("{v:.3e}")
    } else if a >= 10.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.3}")
    }
}

/// A ratio to plain `direct` (— without one).
fn fmt_ratio(r: Option<f64>) -> String {
    r.filter(|v| v.is_finite())
        .map_or_else(|| "—".into(), |v| format!("{v:.3}"))
}

/// A signed relative bias in percent with its z-score: `+1.20% (z 3.1)`.
pub fn fmt_bias(b: &crate::bias::RegionBias) -> String {
    let rel = if b.relative.is_finite() {
        format!("{:+.2}%", 100.0 * b.relative)
    } else {
        "—".into()
    };
    if b.z.is_finite() {
        format!("{rel} (z {:.1})", b.z)
    } else {
        rel
    }
}

/// The rows as a Markdown table.
pub fn markdown(rows: &[Row]) -> String {
    let mut s = String::from(
        "| Scene | Method | Mode | SPE | SPP | Time (s) | Perceptual error | relMSE | Error / plain | relMSE / plain | Efficiency 1/(E²t) | Bias, image (z) | Bias, worst of 4×4 cells (z) | Passes |\n\
         |---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {:.4} | {} | {} | {} | {} | {} | {} | {} |",
            r.scene,
            r.method,
            r.mode,
            r.spe.map_or_else(|| "—".into(), |v| v.to_string()),
            r.spp,
            if r.seconds.is_finite() {
                format!("{:.2}", r.seconds)
            } else {
                "—".into()
            },
            r.errors.perceptual,
            fmt_sig(r.errors.rel_mse),
            fmt_ratio(r.vs_plain.map(|v| v.0)),
            fmt_ratio(r.vs_plain.map(|v| v.1)),
            fmt_sig(r.efficiency),
            fmt_bias(&r.bias.image),
            fmt_bias(&r.bias.worst_cell()),
            r.bias.passes
        );
    }
    s
}

/// One row of `results.csv` and of `rows` in `results.json`.
#[derive(Debug, Serialize)]
struct RowRecord<'a> {
    #[serde(skip_serializing_if = "Option::is_none")]
    scene: Option<&'a str>,
    method: &'a str,
    mode: &'a str,
    spe: Option<u32>,
    spp: u64,
    seconds: Option<f64>,
    perceptual_error: Option<f64>,
    perceptual_error_uncorrected: Option<f64>,
    reference_noise: Option<f64>,
    mse: Option<f64>,
    rel_mse: Option<f64>,
    efficiency: Option<f64>,
    perceptual_error_over_direct: Option<f64>,
    rel_mse_over_direct: Option<f64>,
    bias_image: Option<f64>,
    bias_image_z: Option<f64>,
    bias_worst_cell: Option<f64>,
    bias_worst_cell_z: Option<f64>,
    bias_passes: u32,
}

/// Finite numbers as numbers, the others as `null` (JSON has no NaN) or an empty field.
fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

fn record<'a>(r: &'a Row, with_scene: bool) -> RowRecord<'a> {
    RowRecord {
        scene: with_scene.then_some(r.scene.as_str()),
        method: &r.method,
        mode: r.mode,
        spe: r.spe,
        spp: r.spp,
        seconds: finite(r.seconds),
        perceptual_error: finite(r.errors.perceptual),
        perceptual_error_uncorrected: finite(r.errors.perceptual_raw),
        reference_noise: finite(r.errors.reference_noise),
        mse: finite(r.errors.mse),
        rel_mse: finite(r.errors.rel_mse),
        efficiency: finite(r.efficiency),
        perceptual_error_over_direct: r.vs_plain.and_then(|v| finite(v.0)),
        rel_mse_over_direct: r.vs_plain.and_then(|v| finite(v.1)),
        bias_image: finite(r.bias.image.relative),
        bias_image_z: finite(r.bias.image.z),
        bias_worst_cell: finite(r.bias.worst_cell().relative),
        bias_worst_cell_z: finite(r.bias.worst_cell().z),
        bias_passes: r.bias.passes,
    }
}

/// The rows as CSV (RFC 4180 quoting), with a header.
pub fn csv(rows: &[Row]) -> Result<String, String> {
    let mut w = ::csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(record(r, true))
            .map_err(|e| format!("cannot write the CSV table: {e}"))?;
    }
    let bytes = w
        .into_inner()
        .map_err(|e| format!("cannot write the CSV table: {e}"))?;
    String::from_utf8(bytes).map_err(|e| format!("the CSV table is not UTF-8: {e}"))
}

/// `results.json`: every scene with its settings, rows, convergence curves and warnings.
#[derive(Debug, Serialize)]
struct Results<'a> {
    scenes: Vec<SceneRecord<'a>>,
}

#[derive(Debug, Serialize)]
struct SceneRecord<'a> {
    scene: &'a str,
    width: usize,
    height: usize,
    spe: u32,
    spp: u32,
    reference_spp: u64,
    luminance_scale: Option<f64>,
    equal_time_budget: Option<f64>,
    rows: Vec<RowRecord<'a>>,
    /// Per method: points `[spp, seconds, perceptual_error, rel_mse]`.
    curves: serde_json::Map<String, serde_json::Value>,
    curve_columns: [&'static str; 4],
    warnings: &'a [String],
}

/// Every comparison as JSON: rows, convergence curves, warnings.
pub fn json(cs: &[SceneComparison]) -> Result<String, String> {
    let rows: Vec<Vec<Row>> = cs.iter().map(SceneComparison::rows).collect();
    let scenes = cs
        .iter()
        .zip(&rows)
        .map(|(c, rows)| SceneRecord {
            scene: &c.name,
            width: c.reference.image.width,
            height: c.reference.image.height,
            spe: c.spe,
            spp: c.spp,
            reference_spp: c.reference_spp,
            luminance_scale: finite(c.scale),
            equal_time_budget: c.budget.and_then(finite),
            rows: rows.iter().map(|r| record(r, false)).collect(),
            curves: c
                .methods
                .iter()
                .map(|m| {
                    let points: Vec<[Option<f64>; 4]> = m
                        .curve
                        .iter()
                        .map(|p| {
                            [
                                Some(p.spp as f64),
                                finite(p.seconds),
                                finite(p.errors.perceptual),
                                finite(p.errors.rel_mse),
                            ]
                        })
                        .collect();
                    (m.label().to_string(), serde_json::json!(points))
                })
                .collect(),
            curve_columns: ["spp", "seconds", "perceptual_error", "rel_mse"],
            warnings: &c.warnings,
        })
        .collect();
    serde_json::to_string_pretty(&Results { scenes })
        .map(|s| s + "\n")
        .map_err(|e| format!("cannot write the JSON results: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::Errors;

    fn row(scene: &str, perceptual: f64) -> Row {
        Row {
            scene: scene.into(),
            method: "ocv".into(),
            mode: "equal samples",
            spe: Some(8),
            spp: 4,
            seconds: 1.5,
            errors: Errors {
                perceptual,
                perceptual_raw: perceptual,
                reference_noise: 0.0,
                mse: 1e-3,
                rel_mse: 2e-3,
            },
            efficiency: 1.0,
            vs_plain: Some((0.5, 0.25)),
            bias: crate::bias::Bias {
                image: crate::bias::RegionBias {
                    relative: 0.012,
                    z: 3.125,
                },
                cells: Vec::new(),
                passes: 4,
            },
        }
    }

    #[test]
    fn csv_quotes_fields_and_leaves_non_finite_numbers_empty() {
        let text = csv(&[row("room, \"lit\"", f64::NAN)]).unwrap();
        let mut r = ::csv::Reader::from_reader(text.as_bytes());
        let header = r.headers().unwrap().clone();
        assert_eq!(&header[0], "scene");
        assert_eq!(header.len(), 19);
        let rec = r.records().next().unwrap().unwrap();
        assert_eq!(&rec[0], "room, \"lit\"");
        assert_eq!(&rec[6], "", "NaN perceptual error: empty field");
        assert_eq!(rec[3].parse::<u32>().unwrap(), 8);
    }

    #[test]
    fn markdown_has_a_row_per_result() {
        let md = markdown(&[row("a", 0.5), row("b", 0.25)]);
        assert_eq!(md.lines().count(), 4);
        assert!(md.contains("| b | ocv | equal samples | 8 | 4 | 1.50 | 0.2500 |"));
        assert!(md.contains("| 0.500 | 0.250 |"), "{md}");
        assert!(md.contains("| +1.20% (z 3.1) | — | 4 |"), "{md}");
    }
}
