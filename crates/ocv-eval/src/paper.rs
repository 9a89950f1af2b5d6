//! The paper's Table 1 (Fan et al. 2006) on the built-in scenes: the three
//! direct-lighting rows and the Box row (irradiance caching with global illumination);
//! presets, the published numbers, the driver that renders references and comparisons
//! for every scene, and the side-by-side summary.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use ocv_render::scene::{load_file, LoadOptions};

use crate::compare::{compare, CompareSpec, SceneComparison};
use crate::reference::{ensure, ReferenceSpec};

/// One row pair of Table 1 (MIS and OCV) and our scene for it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperScene {
    /// Our scene name (file `<name>.xml` in the built-in scene folder).
    pub name: &'static str,
    /// The paper's name for it.
    pub paper_name: &'static str,
    /// Samples per estimate.
    pub spe: u32,
    /// Samples per pixel.
    pub spp: u32,
    /// The paper's resolution (ours for Room, which the paper does not give).
    pub size: (u32, u32),
    /// The paper's MIS time (s) and error.
    pub mis: (f64, f64),
    /// The paper's OCV time (s) and error.
    pub ocv: (f64, f64),
    /// Our target for the OCV/MIS error ratio at equal samples (the paper's ratio).
    pub target: f64,
    /// The methods of the row's MIS and OCV (`ocv compare --methods` syntax).
    pub methods: [&'static str; 2],
    /// Samples per estimate of the reference's MIS: the row's SPE for direct lighting;
    /// 2 for the Box, whose error is in the paths after the first vertex (7.4× less time
    /// per reference sample than SPE 18, measured at 64²).
    pub ref_spe: u32,
    /// Global illumination (the comparison's `dms` with `max_depth` −1, the baseline
    /// `path`) instead of direct lighting (the baseline `direct`).
    pub gi: bool,
}

/// Table 1's scenes: three with direct lighting, then the Box with irradiance caching.
pub const TABLE1: [PaperScene; 4] = [
    PaperScene {
        name: "checkers",
        paper_name: "Checks",
        spe: 64,
        spp: 4,
        size: (500, 500),
        mis: (172.8, 0.60),
        ocv: (180.8, 0.48),
        target: 0.80,
        methods: DIRECT_METHODS,
        ref_spe: 64,
        gi: false,
    },
    PaperScene {
        name: "buddha",
        paper_name: "Buddha",
        spe: 64,
        spp: 4,
        size: (256, 512),
        mis: (98.3, 0.72),
        ocv: (105.6, 0.46),
        target: 0.64,
        methods: DIRECT_METHODS,
        ref_spe: 64,
        gi: false,
    },
    PaperScene {
        name: "room",
        paper_name: "Room",
        spe: 18,
        spp: 5,
        size: (448, 336),
        mis: (37.4, 0.75),
        ocv: (43.2, 0.68),
        target: 0.91,
        methods: DIRECT_METHODS,
        ref_spe: 18,
        gi: false,
    },
    PaperScene {
        name: "cbox",
        paper_name: "Box, irradiance cache",
        spe: 18,
        spp: 9,
        size: (256, 256),
        mis: (196.5, 4.9),
        ocv: (207.0, 4.0),
        target: 0.82,
        methods: ["irrcache@estimator=mis", "irrcache@estimator=ocv"],
        ref_spe: 2,
        gi: true,
    },
];

/// The direct-lighting rows' methods: `dms` with balance MIS and with OCV.
const DIRECT_METHODS: [&str; 2] = ["mis", "ocv"];

/// The paper's time overhead target of ours: OCV at most 3% slower than MIS.
pub const TIME_TARGET: f64 = 1.03;

/// How much work a run does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Preset {
    /// Name.
    pub name: &'static str,
    /// Image size per scene, in [`TABLE1`] order.
    pub sizes: [(u32, u32); 4],
    /// Reference samples per pixel per scene.
    pub ref_spp: [u32; 4],
    /// Reference passes.
    pub ref_passes: u32,
    /// Equal-time budget as a multiple of MIS's equal-samples time.
    pub budget_factor: f64,
    /// The factor [`Preset::with_ref_scale`] applied to `ref_spp` (1: the preset's own).
    pub ref_scale: f64,
}

/// The most reference samples per pixel `--ref-scale` may ask for (the samplers' limit).
pub const MAX_REF_SPP: u32 = 1 << 24;

impl Preset {
    /// How the command and the report name this preset: "quick preset", or under
    /// `--ref-scale` "quick preset, references at 0.25× its samples".
    pub fn label(&self) -> String {
        if self.ref_scale == 1.0 {
            format!("{} preset", self.name)
        } else {
            format!(
                "{} preset, references at {}× its samples",
                self.name, self.ref_scale
            )
        }
    }

    /// This preset with its references' samples per pixel scaled by `factor` (rounded,
    /// at least one per pass): `ocv paper --ref-scale`. Above 1 the reference's own noise,
    /// which the errors are corrected for, falls (the run warns when it is over 1% of an
    /// error); below 1 a first look costs less. A reference is cached per sample count.
    pub fn with_ref_scale(mut self, factor: f64) -> Result<Self, String> {
        if !(factor > 0.0 && factor.is_finite()) {
            return Err(format!(
                "--ref-scale must be a positive number (the references' samples as a \
                 multiple of the preset's), got {factor}"
            ));
        }
        for spp in &mut self.ref_spp {
            let scaled = (f64::from(*spp) * factor).round();
            if scaled > f64::from(MAX_REF_SPP) {
                return Err(format!(
                    "--ref-scale {factor} asks for {scaled} reference samples per pixel; \
                     at most {MAX_REF_SPP} are allowed"
                ));
            }
            *spp = (scaled as u32).max(self.ref_passes);
        }
        self.ref_scale *= factor;
        Ok(self)
    }
}

/// A few minutes on two cores: reduced resolutions, references at 32× the samples of
/// the measured images (the Box, whose `dms` reference traces whole paths, at 64² and
/// 256 spp, 28×).
pub const QUICK: Preset = Preset {
    name: "quick",
    sizes: [(200, 200), (128, 256), (224, 168), (64, 64)],
    ref_spp: [128, 128, 160, 2048],
    ref_passes: 16,
    budget_factor: 2.0,
    ref_scale: 1.0,
};

/// The paper's resolutions, references at 64× the samples of the measured images (the
/// Box, whose resolution the paper does not give, at 256² and 32×; about two hours on
/// two cores the first time; the references are cached).
pub const FULL: Preset = Preset {
    name: "full",
    sizes: [(500, 500), (256, 512), (448, 336), (256, 256)],
    ref_spp: [256, 256, 320, 4096],
    ref_passes: 16,
    budget_factor: 2.0,
    ref_scale: 1.0,
};

/// What [`run`] needs.
#[derive(Debug, Clone)]
pub struct PaperOptions {
    /// Folder with `checkers.xml`, `buddha.xml`, `room.xml`, `cbox.xml`.
    pub scenes: PathBuf,
    /// A mesh for the buddha scene's statue (`None`: its procedural statue).
    pub statue: Option<PathBuf>,
    /// The preset.
    pub preset: Preset,
    /// Which scenes (names from [`TABLE1`]); empty: all.
    pub only: Vec<String>,
    /// Reference cache.
    pub cache: PathBuf,
    /// Luminance scale, cd/m² per unit.
    pub scale: f64,
    /// Worker threads (0: all cores).
    pub threads: usize,
    /// Methods compared besides the row's MIS and OCV (which come first, MIS setting
    /// the equal-time budget); the plain baseline (`direct`, or `path` for the Box) is
    /// added when missing.
    pub methods: Vec<crate::method::Method>,
}

impl PaperOptions {
    /// The methods of scene `p`: its MIS and OCV, the extra ones, the plain baseline.
    pub fn all_methods(&self, p: &PaperScene) -> Result<Vec<crate::method::Method>, String> {
        let mut m = crate::method::parse_methods(&p.methods.join(","), None)?;
        for x in &self.methods {
            if !m.iter().any(|o| o.label == x.label) {
                m.push(x.clone());
            }
        }
        if !m.iter().any(crate::method::Method::is_plain) {
            let plain = if p.gi {
                <ocv_render::integrator::PathSettings as ocv_render::integrator::IntegratorPlugin>::NAME
            } else {
                crate::method::PLAIN
            };
            m.push(crate::method::Method::parse(plain)?);
        }
        Ok(m)
    }
}

/// Progress: a message and the fraction of the current step done.
pub type PaperProgress<'a> = &'a (dyn Fn(&str, f64) + Sync);

/// Renders references (cached) and compares MIS with OCV at equal samples and equal time
/// on every selected scene. The Box's reference and comparison `dms` trace unbounded
/// paths (`max_depth` −1), so its `irrcache` and `path` methods render what they do.
pub fn run(
    o: &PaperOptions,
    progress: PaperProgress<'_>,
    cancel: &AtomicBool,
) -> Result<Vec<(PaperScene, SceneComparison)>, String> {
    for name in &o.only {
        if !TABLE1.iter().any(|p| p.name == name) {
            return Err(format!(
                "unknown scene {name:?}; Table 1's scenes here are {}",
                TABLE1.map(|p| p.name).join(", ")
            ));
        }
    }
    let mut out = Vec::new();
    for (i, p) in TABLE1.iter().enumerate() {
        if !o.only.is_empty() && !o.only.iter().any(|n| n == p.name) {
            continue;
        }
        let path = o.scenes.join(format!("{}.xml", p.name));
        let (w, h) = o.preset.sizes[i];
        let mut params: HashMap<String, String> = HashMap::new();
        params.insert("width".into(), w.to_string());
        params.insert("height".into(), h.to_string());
        params.insert("spp".into(), p.spp.to_string());
        params.insert("spe".into(), p.spe.to_string());
        if p.name == "buddha" {
            if let Some(s) = &o.statue {
                params.insert("statue".into(), s.display().to_string());
            }
        }
        let opts = LoadOptions {
            params,
            ..LoadOptions::default()
        };
        let scene = load_file(&path, &opts).map_err(|e| e.to_string())?;
        let mut base = crate::variant::base_dms(&scene)?;
        if p.gi {
            base.max_depth = None;
        }
        let methods = o.all_methods(p)?;
        crate::method::check_all(&methods, &scene, &base, p.spe)?;
        let spec = ReferenceSpec {
            spp: o.preset.ref_spp[i],
            passes: o.preset.ref_passes,
            spe: p.ref_spe,
        };
        let (reference, info) = ensure(
            &scene,
            &base,
            &o.cache,
            &spec,
            o.threads,
            &|k, n, d, t| {
                let f = (f64::from(k) + d as f64 / t.max(1) as f64) / f64::from(n.max(1));
                progress(
                    &format!("{}: reference pass {}/{n}", p.name, (k + 1).min(n)),
                    f,
                );
            },
            cancel,
        )?;
        let cspec = CompareSpec {
            base: base.clone(),
            methods,
            spe: Some(p.spe),
            spp: p.spp,
            equal_samples: true,
            equal_time: true,
            budget_factor: o.preset.budget_factor,
            budget_seconds: None,
            scale: o.scale,
            threads: o.threads,
            replay: None,
        };
        let c = compare(
            &scene, p.name, reference, info.spp, &cspec, progress, cancel,
        )?;
        out.push((*p, c));
    }
    Ok(out)
}

fn verdict(ok: bool) -> &'static str {
    if ok {
        "hit"
    } else {
        "miss"
    }
}

/// The side-by-side table: the paper's ratios next to ours, with the targets. Scenes of
/// [`TABLE1`] that were not run get the paper's numbers and "not run".
pub fn summary_markdown(results: &[(PaperScene, SceneComparison)], preset: &Preset) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| Scene | SPE | SPP | Paper time MIS / OCV (s) | Paper error MIS / OCV | Paper OCV/MIS error | Paper OCV/MIS time | Ours ({}) OCV/MIS error, equal samples | target ≤ | Ours OCV/MIS time per pass, median of pairs (target ≤ {TIME_TARGET}) | Ours OCV/MIS error, equal time | Ours OCV / plain baseline error, equal time (`direct`; `path` for the Box) |",
        preset.label()
    );
    s.push_str("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for p in &TABLE1 {
        let paper = format!(
            "| {} ({}) | {} | {} | {} / {} | {:.2} / {:.2} | {:.3} | {:.3} |",
            p.paper_name,
            p.name,
            p.spe,
            p.spp,
            p.mis.0,
            p.ocv.0,
            p.mis.1,
            p.ocv.1,
            p.ocv.1 / p.mis.1,
            p.ocv.0 / p.mis.0,
        );
        let ours = results
            .iter()
            .find(|(q, _)| q.name == p.name)
            .and_then(|(_, c)| ours_cells(p, c));
        match ours {
            Some(cells) => {
                let _ = writeln!(s, "{paper} {cells}");
            }
            None => {
                let _ = writeln!(s, "{paper} not run | {:.2} | | | |", p.target);
            }
        }
    }
    s
}

/// Our cells of `p`'s row, from its comparison (`None` when MIS or OCV is missing).
fn ours_cells(p: &PaperScene, c: &SceneComparison) -> Option<String> {
    let (m, o) = (c.method(p.methods[0])?, c.method(p.methods[1])?);
    let (os, ms) = (o.samples.as_ref()?, m.samples.as_ref()?);
    let err = os.errors.perceptual / ms.errors.perceptual;
    // Median of the paired per-pass time ratios over every pass both rendered (equal
    // samples and equal time): robust to the load spikes of a shared machine.
    let time = crate::compare::paired_time_ratio(o, m).unwrap_or(f64::NAN);
    let plain = c.plain().map_or("plain", |d| d.label());
    let vs_plain = match (&o.time, c.plain().and_then(|d| d.time.as_ref())) {
        (Some(eo), Some(ed)) => {
            // Normalised to the baseline's time (the planned sets end near the budget).
            let r = crate::compare::vs_plain(eo, ed, true).0;
            format!(
                "{r:.3} ({})",
                if r < 1.0 {
                    "OCV ahead".to_string()
                } else {
                    format!("{plain} ahead")
                }
            )
        }
        _ => "—".into(),
    };
    let eq_time = match (&o.time, &m.time) {
        (Some(eo), Some(em)) => {
            let r = crate::compare::vs_plain(eo, em, true).0;
            format!(
                "{r:.3} ({})",
                if r < 1.0 { "OCV ahead" } else { "MIS ahead" }
            )
        }
        _ => "—".into(),
    };
    Some(format!(
        "{err:.3} ({}) | {:.2} | {time:.3} ({}) | {eq_time} | {vs_plain} |",
        verdict(err <= p.target),
        p.target,
        verdict(time <= TIME_TARGET),
    ))
}

/// Where the built-in scenes are: `scenes/builtin` of the source tree this binary was
/// built from, else `./scenes/builtin`.
pub fn default_scenes() -> PathBuf {
    let built = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/builtin");
    if built.join("checkers.xml").exists() {
        return built;
    }
    PathBuf::from("scenes/builtin")
}

/// The Stanford bunny of `../shared/data/meshes` beside the repository holding `scenes`,
/// when it is there.
pub fn default_statue(scenes: &Path) -> Option<PathBuf> {
    let p = scenes.join("../../../shared/data/meshes/bunny.ply");
    p.exists().then(|| p.canonicalize().unwrap_or(p))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `--ref-scale` scales the references' samples (at least one per pass), names itself
    /// in the preset's label, and refuses what the samplers cannot take.
    #[test]
    fn ref_scale_scales_the_references_and_names_itself() {
        assert_eq!(QUICK.label(), "quick preset");
        assert_eq!(FULL.with_ref_scale(1.0).unwrap().label(), "full preset");
        let q = QUICK.with_ref_scale(0.25).unwrap();
        assert_eq!(q.ref_spp, QUICK.ref_spp.map(|s| s / 4));
        assert_eq!(q.label(), "quick preset, references at 0.25× its samples");
        let tiny = QUICK.with_ref_scale(1e-6).unwrap();
        assert_eq!(tiny.ref_spp, [QUICK.ref_passes; 4]);
        let err = QUICK.with_ref_scale(1e9).unwrap_err();
        assert!(err.contains(&MAX_REF_SPP.to_string()), "{err}");
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(QUICK.with_ref_scale(bad).is_err(), "{bad}");
        }
    }
}
