//! `ocv metrics`: scores EXR images from any renderer (Mitsuba 3, pbrt, `ocv render`)
//! against a reference EXR with every metric: the perceptual error of Fan et al. (eq. 12),
//! relMSE, MSE, FLIP, and the measured bias of several independent renders of one method.

use std::path::{Path, PathBuf};

use ocv_eval::report::tables::{fmt_bias, fmt_sig};
use ocv_eval::score::{reference_from, score, Score, ScoreSettings};

use crate::image_args::{read, read_all};

/// Arguments of `ocv metrics`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Images to score: `FILE.exr` (or `A.exr,B.exr`: one row each), or `LABEL=A.exr,B.exr,...`
    /// for independent renders of one method (different seeds), which are averaged and whose
    /// spread gives the bias z-scores (8 renders or more).
    #[arg(required = true, value_name = "TEST")]
    tests: Vec<String>,
    /// The reference image (linear EXR).
    #[arg(long = "ref", value_name = "REF.exr")]
    reference: PathBuf,
    /// The per-pixel variance of the reference (as `ocv render --variance` or `ocv reference
    /// -o` writes it): subtracted from the squared errors, so a noisy reference does not
    /// inflate them.
    #[arg(long, value_name = "V.exr")]
    ref_variance: Option<PathBuf>,
    /// Absolute luminance scale of the perceptual error: cd/m² per unit of Y.
    #[arg(long, default_value_t = ocv_eval::metrics::DEFAULT_SCALE)]
    scale: f64,
    /// FLIP's display exposure in stops (FLIP sees the images as 8-bit sRGB, clamped to
    /// white at 2^-exposure).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    exposure: f64,
    /// FLIP's viewing condition in pixels per degree of visual angle.
    #[arg(long, default_value_t = f64::from(ocv_eval::flip::DEFAULT_PIXELS_PER_DEGREE))]
    ppd: f64,
    /// Also write the scores as JSON to this file (`-`: standard output, instead of the
    /// table).
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
}

/// Scores every TEST.
pub fn run(args: &Args) -> Result<(), String> {
    let settings = ScoreSettings {
        scale: args.scale,
        exposure: args.exposure,
        pixels_per_degree: args.ppd,
    };
    if !(settings.scale > 0.0) || !settings.scale.is_finite() {
        return Err(format!(
            "--scale must be a positive number of cd/m², got {}",
            args.scale
        ));
    }
    let image = read(&args.reference, "the reference")?;
    let variance = args
        .ref_variance
        .as_deref()
        .map(|p| read(p, "the reference variance"))
        .transpose()?;
    let has_variance = variance.is_some();
    let reference = reference_from(image, variance).map_err(|e| {
        format!(
            "{e} ({})",
            args.ref_variance
                .as_deref()
                .unwrap_or_else(|| Path::new(""))
                .display()
        )
    })?;
    let mut scores = Vec::new();
    for (label, renders) in read_all(&args.tests)? {
        let s =
            score(&label, &renders, &reference, &settings).map_err(|e| format!("{label}: {e}"))?;
        scores.push(s);
    }
    let json = serde_json::json!({
        "reference": args.reference.display().to_string(),
        "reference_variance": args.ref_variance.as_ref().map(|p| p.display().to_string()),
        "scale": args.scale,
        "exposure": args.exposure,
        "pixels_per_degree": args.ppd,
        "scores": scores.iter().map(Score::to_json).collect::<Vec<_>>(),
    });
    let text = serde_json::to_string_pretty(&json).map_err(|e| e.to_string())?;
    match args.json.as_deref() {
        Some(p) if p == Path::new("-") => {
            println!("{text}");
            return Ok(());
        }
        Some(p) => ocv_render::image::write_atomic(p, format!("{text}\n").as_bytes())?,
        None => {}
    }
    print!("{}", table(&scores));
    if has_variance {
        let noise = scores.first().map_or(0.0, |s| s.errors.reference_noise);
        println!(
            "\nThe reference's own noise ({} in perceptual units) is subtracted from every error.",
            fmt_sig(noise)
        );
    } else {
        println!(
            "\nNo --ref-variance: the reference is taken as exact; its own noise is in every error."
        );
    }
    Ok(())
}

/// The scores as a Markdown table, relMSE also as a ratio to the first row's.
fn table(scores: &[Score]) -> String {
    use std::fmt::Write;
    let mut s = String::from(
        "| Image | Renders | Perceptual error | relMSE | relMSE / first | relMSE of one render | MSE | FLIP | Bias, image (z) | Bias, worst of 4×4 cells (z) |\n\
         |---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    let first = scores.first().map_or(f64::NAN, |s| s.errors.rel_mse);
    for r in scores {
        let _ = writeln!(
            s,
            "| {} | {} | {:.4} | {} | {:.3} | {} | {} | {:.4} | {} | {} |",
            r.label,
            r.renders,
            r.errors.perceptual,
            fmt_sig(r.errors.rel_mse),
            r.errors.rel_mse / first,
            fmt_sig(r.rel_mse_each),
            fmt_sig(r.errors.mse),
            r.flip,
            fmt_bias(&r.bias.image),
            fmt_bias(&r.bias.worst_cell()),
        );
    }
    s
}
