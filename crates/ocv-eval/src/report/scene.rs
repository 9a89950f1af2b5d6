//! One scene's part of the report: writes its images (renders, error and std-dev maps,
//! magnified crops, convergence plots) into `<report>/<scene>/` and returns the view the
//! page template shows.

use std::path::Path;

use serde::Serialize;

use super::analysis::{crop_windows, error_map, percentile, stddev_map};
use super::html::{Figure, Table};
use super::tables::{fmt_sig, markdown};
use crate::canvas::{false_colour, tonemap};
use crate::compare::{CurvePoint, Outcome, SceneComparison};
use crate::plot::{Plot, Series, PALETTE};

/// A scene's section of the page.
#[derive(Debug, Serialize)]
pub struct SceneView {
    name: String,
    width: usize,
    height: usize,
    spe: u32,
    spp: u32,
    mode: &'static str,
    reference_spp: u64,
    budget: Option<String>,
    table: Table,
    notes: Vec<String>,
    warnings: Vec<String>,
    images: Vec<Figure>,
    maps: Vec<MapRow>,
    crops: Vec<CropRow>,
    plots: Vec<Figure>,
}

#[derive(Debug, Serialize)]
struct MapRow {
    kind: &'static str,
    max: String,
    figures: Vec<Figure>,
}

#[derive(Debug, Serialize)]
struct CropRow {
    index: usize,
    x: usize,
    y: usize,
    size: usize,
    magnification: usize,
    figures: Vec<Figure>,
}

/// The figure of image `file` in the scene's folder.
fn figure(scene: &str, file: &str, caption: String, class: &'static str) -> Figure {
    Figure {
        src: format!("{scene}/{file}"),
        caption,
        class,
    }
}

/// Writes the scene's images into `dir/<scene>/` and returns its section.
/// Only the methods labelled in `shown` get images and curves (all when `None`).
pub fn scene_view(
    dir: &Path,
    c: &SceneComparison,
    shown: Option<&[String]>,
) -> Result<SceneView, String> {
    let picked =
        |m: &crate::compare::MethodResult| shown.is_none_or(|s| s.iter().any(|l| l == m.label()));
    let sub = dir.join(&c.name);
    std::fs::create_dir_all(&sub).map_err(|e| format!("cannot create {}: {e}", sub.display()))?;
    let fig = |file: &str, caption: String, class| figure(&c.name, file, caption, class);
    let (w, h) = (c.reference.image.width, c.reference.image.height);
    let reference = tonemap(&c.reference.image);
    reference.write_png(&sub.join("reference.png"))?;
    c.reference.image.write_exr(&sub.join("reference.exr"))?;
    let mut notes = Vec::new();
    notes.extend(crate::compare::time_ratio_notes(c));
    // Every method's shown render: equal samples when compared so, else equal time.
    let shown: Vec<(&str, String, &Outcome)> = c
        .methods
        .iter()
        .filter(|m| picked(m))
        .filter_map(|m| m.shown().map(|o| (m.label(), m.method.file_stem(), o)))
        .collect();
    let mode = if c.methods.iter().any(|m| m.samples.is_some()) {
        "equal samples"
    } else {
        "equal time"
    };
    let err_maps: Vec<Vec<f64>> = shown
        .iter()
        .map(|(_, _, o)| error_map(&o.acc.image(), c))
        .collect();
    let sd_maps: Vec<Vec<f64>> = shown
        .iter()
        .map(|(_, _, o)| stddev_map(&o.acc, c))
        .collect();
    let all_err: Vec<f64> = err_maps.iter().flatten().copied().collect();
    let all_sd: Vec<f64> = sd_maps.iter().flatten().copied().collect();
    let (emax, sdmax) = (percentile(&all_err, 0.99), percentile(&all_sd, 0.99));
    let windows = crop_windows(&err_maps, w, h);
    // The reference with the crop windows marked.
    let mut marked = reference.clone();
    for (k, &(x, y, s)) in windows.iter().enumerate() {
        marked.outline(x as i64, y as i64, s as i64, s as i64, 1, PALETTE[k + 4]);
    }
    marked.write_png(&sub.join("reference_marked.png"))?;
    let mut images = vec![fig(
        "reference_marked.png",
        "reference (crops marked)".into(),
        "img",
    )];
    for (label, stem, o) in &shown {
        let img = o.acc.image();
        img.write_exr(&sub.join(format!("{stem}.exr")))?;
        tonemap(&img).write_png(&sub.join(format!("{stem}.png")))?;
        images.push(fig(
            &format!("{stem}.png"),
            format!("{label}: error {:.4}", o.errors.perceptual),
            "img",
        ));
    }
    let mut maps = Vec::new();
    for (kind, max, per_method, caption) in [
        ("error", emax, &err_maps, "error"),
        ("stddev", sdmax, &sd_maps, "std. dev."),
    ] {
        let mut figures = Vec::new();
        for ((label, stem, _), map) in shown.iter().zip(per_method) {
            let file = format!("{stem}_{kind}.png");
            false_colour(w, h, map, max).write_png(&sub.join(&file))?;
            figures.push(fig(&file, format!("{label} {caption}"), "img"));
        }
        maps.push(MapRow {
            kind,
            max: fmt_sig(max),
            figures,
        });
    }
    let crops = crop_rows(&sub, c, &shown, &reference, &windows, &err_maps, emax)?;
    let plots = convergence_plots(&sub, c, &picked)?
        .into_iter()
        .map(|(file, caption)| fig(file, caption.into(), "plot"))
        .collect();
    Ok(SceneView {
        name: c.name.clone(),
        width: w,
        height: h,
        spe: c.spe,
        spp: c.spp,
        mode,
        reference_spp: c.reference_spp,
        budget: c.budget.map(|b| format!("{b:.2}")),
        table: Table::from_markdown(&markdown(&c.rows())),
        notes,
        warnings: c.warnings.clone(),
        images,
        maps,
        crops,
        plots,
    })
}

/// Writes the magnified crops of the reference and of every method's render and error
/// map (colour scale `emax`) for every window.
fn crop_rows(
    sub: &Path,
    c: &SceneComparison,
    shown: &[(&str, String, &Outcome)],
    reference: &crate::canvas::Canvas,
    windows: &[(usize, usize, usize)],
    err_maps: &[Vec<f64>],
    emax: f64,
) -> Result<Vec<CropRow>, String> {
    let (w, h) = (c.reference.image.width, c.reference.image.height);
    let fig = |file: &str, caption: String| figure(&c.name, file, caption, "crop");
    let mut crops = Vec::new();
    for (k, &(x, y, s)) in windows.iter().enumerate() {
        let mag = (192 / s).max(2);
        let file = format!("crop{}_reference.png", k + 1);
        reference
            .crop(x, y, s, s)
            .magnified(mag)
            .write_png(&sub.join(&file))?;
        let mut figures = vec![fig(&file, "reference".into())];
        for ((label, stem, o), map) in shown.iter().zip(err_maps) {
            let file = format!("crop{}_{stem}.png", k + 1);
            tonemap(&o.acc.image())
                .crop(x, y, s, s)
                .magnified(mag)
                .write_png(&sub.join(&file))?;
            figures.push(fig(&file, (*label).into()));
            let file = format!("crop{}_{stem}_error.png", k + 1);
            false_colour(w, h, map, emax)
                .crop(x, y, s, s)
                .magnified(mag)
                .write_png(&sub.join(&file))?;
            figures.push(fig(&file, format!("{label} error")));
        }
        crops.push(CropRow {
            index: k + 1,
            x,
            y,
            size: s,
            magnification: mag,
            figures,
        });
    }
    Ok(crops)
}

/// Writes the error-against-spp and error-against-time plots; returns (file, caption).
fn convergence_plots(
    sub: &Path,
    c: &SceneComparison,
    picked: &dyn Fn(&crate::compare::MethodResult) -> bool,
) -> Result<Vec<(&'static str, &'static str)>, String> {
    let series = |x: fn(&CurvePoint) -> f64| -> Vec<Series> {
        c.methods
            .iter()
            .filter(|m| picked(m))
            .enumerate()
            .map(|(i, m)| Series {
                label: m.label().to_string(),
                colour: PALETTE[i % PALETTE.len()],
                points: m
                    .curve
                    .iter()
                    .map(|p| (x(p), p.errors.perceptual))
                    .collect(),
            })
            .collect()
    };
    type Axis = fn(&CurvePoint) -> f64;
    let plots: [(&str, &str, &str, Axis, &str); 2] = [
        (
            "convergence_spp.png",
            "samples per pixel",
            "samples per pixel",
            |p| p.spp as f64,
            "error against samples per pixel",
        ),
        (
            "convergence_time.png",
            "render time",
            "seconds",
            |p| p.seconds,
            "error against render time",
        ),
    ];
    let mut out = Vec::new();
    for (file, what, x_label, x, caption) in plots {
        Plot {
            title: format!("{}: perceptual error vs {what}", c.name),
            x_label: x_label.into(),
            y_label: "error".into(),
            series: series(x),
        }
        .write_png(&sub.join(file), 640, 400)?;
        out.push((file, caption));
    }
    Ok(out)
}
