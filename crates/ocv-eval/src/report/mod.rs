//! The report folder: tables (Markdown, CSV, JSON), images (renders, false-colour error
//! and standard-deviation maps, magnified crops), convergence plots, and an `index.html`
//! that shows them side by side when opened straight from disk.
//!
//! One concept per module: [`analysis`] (error and std-dev maps, crops), [`viewer`] (the
//! interactive HDR viewer page), [`tables`]
//! (Markdown; CSV with the `csv` crate; JSON with serde), [`scene`] (a scene's images and
//! its view), [`html`] (minijinja templates in `templates/`).

pub mod analysis;
pub mod html;
pub mod scene;
pub mod tables;
pub mod viewer;

use std::fmt::Write as _;
use std::path::Path;

use serde::Serialize;

use crate::compare::{Row, SceneComparison};
pub use tables::{csv, json, markdown};

/// Writes `text` to `path` atomically.
pub fn write_text(path: &Path, text: &str) -> Result<(), String> {
    ocv_render::image::write_atomic(path, text.as_bytes())
}

#[derive(Serialize)]
struct IndexView {
    style: &'static str,
    title: String,
    intro: Vec<html::IntroBlock>,
    results: html::Table,
    figures: Vec<html::Figure>,
    scenes: Vec<scene::SceneView>,
}

/// What a report shows besides its tables.
#[derive(Debug, Clone, Default)]
pub struct Extras {
    /// Figures under the introduction: `(file in the report folder, caption)`.
    pub figures: Vec<(String, String)>,
    /// Only these methods' images and curves in the scene sections (all when `None`);
    /// the tables keep every method.
    pub shown: Option<Vec<String>>,
}

/// Writes the whole report: `index.html`, `results.md`, `results.csv`, `results.json` and
/// one folder of images per scene. `intro_md` (Markdown table allowed) heads the page and
/// `results.md`.
pub fn write(
    dir: &Path,
    title: &str,
    intro_md: &str,
    cs: &[SceneComparison],
) -> Result<(), String> {
    write_with(dir, title, intro_md, cs, &Extras::default())
}

/// [`write`] with figures under the introduction and a choice of the methods whose
/// images are shown.
pub fn write_with(
    dir: &Path,
    title: &str,
    intro_md: &str,
    cs: &[SceneComparison],
    extras: &Extras,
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
    write_text(&dir.join("results.csv"), &csv(&rows)?)?;
    write_text(&dir.join("results.json"), &json(cs)?)?;
    let view = IndexView {
        style: html::STYLE,
        title: title.to_string(),
        intro: html::intro_blocks(intro_md),
        results: html::Table::from_markdown(&table),
        figures: extras
            .figures
            .iter()
            .map(|(src, caption)| html::Figure {
                src: src.clone(),
                caption: caption.clone(),
                class: "plot",
            })
            .collect(),
        scenes: cs
            .iter()
            .map(|c| scene::scene_view(dir, c, extras.shown.as_deref()))
            .collect::<Result<_, _>>()?,
    };
    write_text(
        &dir.join("viewer.html"),
        &viewer::page(
            title,
            cs,
            extras.shown.as_deref(),
            &viewer::ViewerMeta::of_this_process(),
        )?,
    )?;
    write_text(&dir.join("index.html"), &html::render_index(&view)?)
}
