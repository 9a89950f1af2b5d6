//! The report folder: tables (Markdown, CSV, JSON), images (renders, false-colour error
//! and standard-deviation maps, magnified crops), convergence plots, and an `index.html`
//! that shows them side by side when opened straight from disk.

use std::fmt::Write as _;
use std::path::Path;

use crate::canvas::{false_colour, tonemap};
use crate::compare::{Row, SceneComparison};
use crate::metrics::{luminance, tvi};
use crate::plot::{Plot, Series, PALETTE};

/// Writes `text` to `path` atomically.
pub fn write_text(path: &Path, text: &str) -> Result<(), String> {
    ocv_render::image::write_atomic(path, text.as_bytes())
}

fn fmt_sig(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if !(1e-3..1000.0).contains(&a) {
        format!("{v:.3e}")
    } else if a >= 10.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.3}")
    }
}

/// The rows as a Markdown table.
pub fn markdown(rows: &[Row]) -> String {
    let mut s = String::from(
        "| Scene | Method | Mode | SPE | SPP | Time (s) | Perceptual error | relMSE | Efficiency 1/(E²t) |\n\
         |---|---|---|---:|---:|---:|---:|---:|---:|\n",
    );
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {:.2} | {:.4} | {} | {} |",
            r.scene,
            r.method,
            r.mode,
            r.spe,
            r.spp,
            r.seconds,
            r.errors.perceptual,
            fmt_sig(r.errors.rel_mse),
            fmt_sig(r.efficiency)
        );
    }
    s
}

/// The rows as CSV.
pub fn csv(rows: &[Row]) -> String {
    let mut s = String::from(
        "scene,method,mode,spe,spp,seconds,perceptual_error,perceptual_error_uncorrected,reference_noise,mse,rel_mse,efficiency\n",
    );
    for r in rows {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{}",
            r.scene,
            r.method,
            r.mode,
            r.spe,
            r.spp,
            r.seconds,
            r.errors.perceptual,
            r.errors.perceptual_raw,
            r.errors.reference_noise,
            r.errors.mse,
            r.errors.rel_mse,
            r.efficiency
        );
    }
    s
}

fn json_str(s: &str) -> String {
    let mut o = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => o.push_str("\\\""),
            '\\' => o.push_str("\\\\"),
            c if (c as u32) < 0x20 => {
                let _ = write!(o, "\\u{:04x}", c as u32);
            }
            c => o.push(c),
        }
    }
    o.push('"');
    o
}

fn json_num(v: f64) -> String {
    if v.is_finite() {
        format!("{v}")
    } else {
        "null".into()
    }
}

/// Every comparison as JSON: rows, convergence curves, warnings.
pub fn json(cs: &[SceneComparison]) -> String {
    let mut s = String::from("{\n  \"scenes\": [\n");
    for (i, c) in cs.iter().enumerate() {
        let _ = write!(
            s,
            "    {{\"scene\": {}, \"width\": {}, \"height\": {}, \"spe\": {}, \"spp\": {}, \"reference_spp\": {}, \"luminance_scale\": {}, \"equal_time_budget\": {},\n      \"rows\": [\n",
            json_str(&c.name),
            c.reference.image.width,
            c.reference.image.height,
            c.spe,
            c.spp,
            c.reference_spp,
            json_num(c.scale),
            c.budget.map_or("null".into(), json_num)
        );
        let rows = c.rows();
        for (j, r) in rows.iter().enumerate() {
            let _ = writeln!(
                s,
                "        {{\"method\": {}, \"mode\": {}, \"spe\": {}, \"spp\": {}, \"seconds\": {}, \"perceptual_error\": {}, \"perceptual_error_uncorrected\": {}, \"reference_noise\": {}, \"mse\": {}, \"rel_mse\": {}, \"efficiency\": {}}}{}",
                json_str(&r.method),
                json_str(r.mode),
                r.spe,
                r.spp,
                json_num(r.seconds),
                json_num(r.errors.perceptual),
                json_num(r.errors.perceptual_raw),
                json_num(r.errors.reference_noise),
                json_num(r.errors.mse),
                json_num(r.errors.rel_mse),
                json_num(r.efficiency),
                if j + 1 < rows.len() { "," } else { "" }
            );
        }
        s.push_str("      ],\n      \"curves\": {");
        for (j, m) in c.methods.iter().enumerate() {
            let pts: Vec<String> = m
                .curve
                .iter()
                .map(|p| {
                    format!(
                        "[{}, {}, {}, {}]",
                        p.spp,
                        json_num(p.seconds),
                        json_num(p.errors.perceptual),
                        json_num(p.errors.rel_mse)
                    )
                })
                .collect();
            let _ = write!(
                s,
                "{}{}: [{}]",
                if j > 0 { ", " } else { "" },
                json_str(m.estimator.name),
                pts.join(", ")
            );
        }
        let warns: Vec<String> = c.warnings.iter().map(|w| json_str(w)).collect();
        let _ = write!(
            s,
            "}},\n      \"curve_columns\": [\"spp\", \"seconds\", \"perceptual_error\", \"rel_mse\"],\n      \"warnings\": [{}]}}{}\n",
            warns.join(", "),
            if i + 1 < cs.len() { "," } else { "" }
        );
    }
    s.push_str("  ]\n}\n");
    s
}

/// Per pixel, |L − L_ref| / TVI(L_ref) in just-noticeable differences.
fn error_map(img: &ocv_render::image::Image, c: &SceneComparison) -> Vec<f64> {
    img.data
        .iter()
        .zip(&c.reference.image.data)
        .map(|(x, y)| {
            let lr = luminance(*y);
            (luminance(*x) - lr).abs() / (tvi(lr * c.scale) / c.scale)
        })
        .collect()
}

/// Per pixel, the standard deviation of the pixel estimate in just-noticeable differences.
fn stddev_map(acc: &crate::accum::Accum, c: &SceneComparison) -> Vec<f64> {
    acc.lum_variance()
        .iter()
        .zip(&c.reference.image.data)
        .map(|(v, y)| {
            let lr = luminance(*y);
            v.sqrt() / (tvi(lr * c.scale) / c.scale)
        })
        .collect()
}

fn percentile(values: &[f64], q: f64) -> f64 {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return 1.0;
    }
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * q) as usize]
}

/// Square windows where the image matters most: the largest error of the baseline, then
/// the largest error difference between the baseline and the best other method.
fn crop_windows(maps: &[Vec<f64>], w: usize, h: usize) -> Vec<(usize, usize, usize)> {
    let size = (w.min(h) / 6).clamp(8, 64).min(w).min(h);
    let score = |f: &dyn Fn(usize) -> f64| {
        let mut best = (f64::NEG_INFINITY, 0, 0);
        let step = (size / 2).max(1);
        let mut y = 0;
        while y + size <= h {
            let mut x = 0;
            while x + size <= w {
                let mut s = 0.0;
                for yy in y..y + size {
                    for xx in x..x + size {
                        let v = f(yy * w + xx);
                        if v.is_finite() {
                            s += v;
                        }
                    }
                }
                if s > best.0 {
                    best = (s, x, y);
                }
                x += step;
            }
            y += step;
        }
        (best.1, best.2)
    };
    let first = score(&|i| maps[0][i] * maps[0][i]);
    let mut out = vec![(first.0, first.1, size)];
    if maps.len() > 1 {
        let (fx, fy) = first;
        let second = score(&|i| {
            let (x, y) = (i % w, i / w);
            if x + size > fx && x < fx + size && y + size > fy && y < fy + size {
                return 0.0;
            }
            let others = maps[1..]
                .iter()
                .map(|m| m[i] * m[i])
                .fold(f64::INFINITY, f64::min);
            maps[0][i] * maps[0][i] - others
        });
        if second != first {
            out.push((second.0, second.1, size));
        }
    }
    out
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Markdown table → HTML table (the tables written by this module only).
pub fn markdown_table_html(md: &str) -> String {
    let mut s = String::from("<table>\n");
    for (i, line) in md.lines().filter(|l| l.starts_with('|')).enumerate() {
        if i == 1 {
            continue;
        }
        let cells: Vec<&str> = line.trim_matches('|').split('|').map(str::trim).collect();
        let tag = if i == 0 { "th" } else { "td" };
        s.push_str("<tr>");
        for c in cells {
            let _ = write!(s, "<{tag}>{}</{tag}>", esc(c));
        }
        s.push_str("</tr>\n");
    }
    s.push_str("</table>\n");
    s
}

fn figure(src: &str, caption: &str, class: &str) -> String {
    format!(
        "<figure class=\"{class}\"><img src=\"{}\" alt=\"{}\"><figcaption>{}</figcaption></figure>\n",
        esc(src),
        esc(caption),
        esc(caption)
    )
}

/// Writes one scene's images and plots into `dir/<scene>/` and returns its HTML section.
fn scene_section(dir: &Path, c: &SceneComparison) -> Result<String, String> {
    let sub = dir.join(&c.name);
    std::fs::create_dir_all(&sub).map_err(|e| format!("cannot create {}: {e}", sub.display()))?;
    let (w, h) = (c.reference.image.width, c.reference.image.height);
    let reference = tonemap(&c.reference.image);
    reference.write_png(&sub.join("reference.png"))?;
    c.reference.image.write_exr(&sub.join("reference.exr"))?;
    let mut html = format!("<section id=\"{0}\">\n<h2>{0}</h2>\n", esc(&c.name));
    let _ = writeln!(
        html,
        "<p>{w}×{h}, SPE {}, SPP {} (equal samples); reference: balance MIS at {} spp.{}</p>",
        c.spe,
        c.spp,
        c.reference_spp,
        c.budget
            .map(|b| format!(" Equal-time budget {b:.2} s."))
            .unwrap_or_default()
    );
    html.push_str(&markdown_table_html(&markdown(&c.rows())));
    if let Some((base, rest)) = c.methods.split_first() {
        for m in rest {
            if let Some(r) = crate::compare::paired_time_ratio(m, base) {
                let _ = writeln!(
                    html,
                    "<p class=\"note\">{}: time per pass {r:.3}× {}'s (median over {} paired passes).</p>",
                    esc(m.estimator.name),
                    esc(base.estimator.name),
                    m.curve.len().min(base.curve.len())
                );
            }
        }
    }
    for warn in &c.warnings {
        let _ = writeln!(html, "<p class=\"warn\">warning: {}</p>", esc(warn));
    }
    let err_maps: Vec<Vec<f64>> = c
        .methods
        .iter()
        .map(|m| error_map(&m.samples.image(), c))
        .collect();
    let sd_maps: Vec<Vec<f64>> = c
        .methods
        .iter()
        .map(|m| stddev_map(&m.samples, c))
        .collect();
    let all_err: Vec<f64> = err_maps.iter().flatten().copied().collect();
    let all_sd: Vec<f64> = sd_maps.iter().flatten().copied().collect();
    let (emax, sdmax) = (percentile(&all_err, 0.99), percentile(&all_sd, 0.99));
    let windows = crop_windows(&err_maps, w, h);
    // The reference with the crop windows marked.
    let mut marked = reference.clone();
    for (k, &(x, y, s)) in windows.iter().enumerate() {
        let col = PALETTE[k + 4];
        marked.outline(x as i64, y as i64, s as i64, s as i64, 1, col);
    }
    marked.write_png(&sub.join("reference_marked.png"))?;
    html.push_str("<h3>Images (equal samples)</h3>\n<div class=\"row\">\n");
    html.push_str(&figure(
        &format!("{}/reference_marked.png", c.name),
        "reference (crops marked)",
        "img",
    ));
    for m in &c.methods {
        let name = m.estimator.name;
        let img = m.samples.image();
        img.write_exr(&sub.join(format!("{name}.exr")))?;
        tonemap(&img).write_png(&sub.join(format!("{name}.png")))?;
        html.push_str(&figure(
            &format!("{}/{name}.png", c.name),
            &format!("{name}: error {:.4}", m.samples_errors.perceptual),
            "img",
        ));
    }
    html.push_str("</div>\n");
    for (title, max, maps, suffix, caption) in [
        (
            "Per-pixel error |L − L<sub>ref</sub>| / TVI",
            emax,
            &err_maps,
            "error",
            "error",
        ),
        (
            "Per-pixel standard deviation / TVI",
            sdmax,
            &sd_maps,
            "stddev",
            "std. dev.",
        ),
    ] {
        let _ = writeln!(
            html,
            "<h3>{title} (0 … {} JND)</h3>\n<div class=\"row\">",
            fmt_sig(max)
        );
        for (m, map) in c.methods.iter().zip(maps) {
            let name = m.estimator.name;
            let file = format!("{name}_{suffix}.png");
            false_colour(w, h, map, max).write_png(&sub.join(&file))?;
            html.push_str(&figure(
                &format!("{}/{file}", c.name),
                &format!("{name} {caption}"),
                "img",
            ));
        }
        html.push_str("</div>\n");
    }
    html.push_str("<h3>Zoomed crops</h3>\n");
    for (k, &(x, y, s)) in windows.iter().enumerate() {
        let mag = (192 / s).max(2);
        let _ = writeln!(
            html,
            "<p>Crop {} at ({x}, {y}), {s}×{s} pixels, magnified {mag}×.</p>\n<div class=\"row\">",
            k + 1
        );
        let file = format!("crop{}_reference.png", k + 1);
        reference
            .crop(x, y, s, s)
            .magnified(mag)
            .write_png(&sub.join(&file))?;
        html.push_str(&figure(&format!("{}/{file}", c.name), "reference", "crop"));
        for (m, map) in c.methods.iter().zip(&err_maps) {
            let name = m.estimator.name;
            let file = format!("crop{}_{name}.png", k + 1);
            tonemap(&m.samples.image())
                .crop(x, y, s, s)
                .magnified(mag)
                .write_png(&sub.join(&file))?;
            html.push_str(&figure(&format!("{}/{file}", c.name), name, "crop"));
            let file = format!("crop{}_{name}_error.png", k + 1);
            false_colour(w, h, map, emax)
                .crop(x, y, s, s)
                .magnified(mag)
                .write_png(&sub.join(&file))?;
            html.push_str(&figure(
                &format!("{}/{file}", c.name),
                &format!("{name} error"),
                "crop",
            ));
        }
        html.push_str("</div>\n");
    }
    // Convergence plots.
    let series = |x: fn(&crate::compare::CurvePoint) -> f64| -> Vec<Series> {
        c.methods
            .iter()
            .enumerate()
            .map(|(i, m)| Series {
                label: m.estimator.name.to_string(),
                colour: PALETTE[i % PALETTE.len()],
                points: m
                    .curve
                    .iter()
                    .map(|p| (x(p), p.errors.perceptual))
                    .collect(),
            })
            .collect()
    };
    for (file, what, x_label, x) in [
        (
            "convergence_spp.png",
            "samples per pixel",
            "samples per pixel",
            (|p| p.spp as f64) as fn(&crate::compare::CurvePoint) -> f64,
        ),
        ("convergence_time.png", "render time", "seconds", |p| {
            p.seconds
        }),
    ] {
        Plot {
            title: format!("{}: perceptual error vs {what}", c.name),
            x_label: x_label.into(),
            y_label: "error".into(),
            series: series(x),
        }
        .write_png(&sub.join(file), 640, 400)?;
    }
    html.push_str("<h3>Convergence</h3>\n<div class=\"row\">\n");
    html.push_str(&figure(
        &format!("{}/convergence_spp.png", c.name),
        "error against samples per pixel",
        "plot",
    ));
    html.push_str(&figure(
        &format!("{}/convergence_time.png", c.name),
        "error against render time",
        "plot",
    ));
    html.push_str("</div>\n</section>\n");
    Ok(html)
}

const STYLE: &str = "body{font-family:sans-serif;margin:1.5em;max-width:110em}\
table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #bbb;padding:.2em .6em;text-align:right}\
th{background:#eee}td:first-child,td:nth-child(2),td:nth-child(3){text-align:left}\
.row{display:flex;flex-wrap:wrap;gap:.6em;align-items:flex-start}figure{margin:0}\
figure.img img{max-width:30em;width:100%}figure.crop img{image-rendering:pixelated;width:12em}\
figure.plot img{width:40em}figcaption{font-size:.85em;text-align:center}.warn{color:#a40}\
.note{color:#444;font-size:.9em}";

/// The script that records, on `<body>`, how many images loaded and how many failed
/// (`data-images-loaded`, `data-images-failed`, `data-images-total`) — a test in headless
/// Chromium reads these.
const SCRIPT: &str = "<script>\nwindow.addEventListener('load',function(){\
var im=document.images,ok=0,bad=0;for(var i=0;i<im.length;i++){\
if(im[i].complete&&im[i].naturalWidth>0){ok++}else{bad++}}\
document.body.setAttribute('data-images-total',im.length);\
document.body.setAttribute('data-images-loaded',ok);\
document.body.setAttribute('data-images-failed',bad);\
var s=document.getElementById('load-status');if(s){s.textContent=ok+' of '+im.length+' images loaded'}});\n</script>\n";

/// Writes the whole report: `index.html`, `results.md`, `results.csv`, `results.json` and
/// one folder of images per scene. `intro_md` (Markdown table allowed) heads the page and
/// `results.md`.
pub fn write(
    dir: &Path,
    title: &str,
    intro_md: &str,
    cs: &[SceneComparison],
) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let rows: Vec<Row> = cs.iter().flat_map(SceneComparison::rows).collect();
    let table = markdown(&rows);
    let mut md = format!("# {title}\n\n{intro_md}\n\n## All results\n\n{table}\n");
    for c in cs {
        for w in &c.warnings {
            let _ = writeln!(md, "- warning: {w}");
        }
    }
    write_text(&dir.join("results.md"), &md)?;
    write_text(&dir.join("results.csv"), &csv(&rows))?;
    write_text(&dir.join("results.json"), &json(cs))?;
    let mut html = format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title><style>{STYLE}</style></head>\n<body>\n<h1>{}</h1>\n<p id=\"load-status\" class=\"note\"></p>\n",
        esc(title),
        esc(title)
    );
    for para in intro_md.split("\n\n") {
        if para.trim_start().starts_with('|') {
            html.push_str(&markdown_table_html(para));
        } else if !para.trim().is_empty() {
            let _ = writeln!(html, "<p>{}</p>", esc(para.trim()));
        }
    }
    html.push_str("<p class=\"note\">Files: <a href=\"results.md\">results.md</a>, <a href=\"results.csv\">results.csv</a>, <a href=\"results.json\">results.json</a>. Errors are the noise-corrected perceptual RMS error of Fan et al. 2006 (eq. 12); efficiency is 1/(error² × time).</p>\n");
    html.push_str("<h2>All results</h2>\n");
    html.push_str(&markdown_table_html(&table));
    for c in cs {
        html.push_str(&scene_section(dir, c)?);
    }
    html.push_str(SCRIPT);
    html.push_str("</body></html>\n");
    write_text(&dir.join("index.html"), &html)
}
