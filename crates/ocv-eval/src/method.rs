//! Methods: what `ocv compare`, `ocv paper` and `ocv sweep` put side by side. A method is
//! an integrator with its settings, written `NAME[@KEY=VALUE]...`:
//!
//! - `NAME` is an estimator of the registry (`mis`, `ocv`, …: the `dms` integrator with
//!   that estimator and the scene's other `dms` settings) or an integrator plugin
//!   (`direct`: one light and one BSDF sample per camera sample with the power
//!   heuristic, as Mitsuba 3's and pbrt's `direct`; `dms`: the scene's own `dms`).
//! - `@spp=N` sets the camera samples per pixel at equal samples. Without it a method gets
//!   the same number of *shading* samples per pixel as the others: `SPP × SPE / S`, with
//!   `S` its shading samples per camera sample (`dms`: its SPE; `direct`: emitter plus
//!   BSDF samples, 2 by default), so `direct` at SPE 64 × 4 spp renders 128 spp.
//! - `@spe=N` sets a `dms` (or `irrcache`) method's samples per estimate; every other `@key=value` is a
//!   parameter of the integrator, typed and checked by its plugin
//!   (`direct@emitter_samples=2`, `mis@bsdf_weight=0.3`).
//!
//! Methods are comma-separated: `--methods direct,mis@spe=64,ocv@spe=8`.

use ocv_estimators::registry::{find, names};
use ocv_estimators::EstimatorInfo;
use ocv_render::integrator::{DmsSettings, Integrator, IntegratorPlugin, INTEGRATOR_TYPES};
use ocv_render::scene::xml::Node;
use ocv_render::scene::Scene;

/// What a method renders with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind {
    /// The `dms` integrator with this estimator (the scene's when `None`).
    Dms(Option<&'static EstimatorInfo>),
    /// Another integrator plugin (`direct`, …).
    Plugin(&'static str),
    /// Images made elsewhere (another renderer's EXRs: `ocv compare --images`), scored
    /// like the methods but not rendered.
    External,
}

/// One method of a comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct Method {
    /// Its label in tables and reports, as written (`ocv@spe=8`).
    pub label: String,
    /// What it renders with.
    pub kind: Kind,
    /// Samples per estimate (`dms` methods; `None`: the comparison's).
    pub spe: Option<u32>,
    /// Camera samples per pixel at equal samples (`None`: equal shading samples).
    pub spp: Option<u32>,
    /// Further integrator parameters, `(name, value)`.
    pub params: Vec<(String, String)>,
}

/// The name of the plain baseline every direct-lighting comparison includes.
pub const PLAIN: &str = "direct";

/// The plain baseline users would otherwise run for what `base` renders: `direct` for
/// direct lighting (`max_depth` 2, the paper's), `path` (with `base`'s depths) for
/// global illumination.
pub fn plain_name(base: &DmsSettings) -> &'static str {
    if base.max_depth == Some(2) {
        PLAIN
    } else {
        ocv_render::integrator::PathSettings::NAME
    }
}

impl Method {
    /// Parses `NAME[@KEY=VALUE]...`.
    pub fn parse(text: &str) -> Result<Self, String> {
        let text = text.trim();
        let mut parts = text.split('@');
        let name = parts.next().unwrap_or("").trim();
        let kind = if let Some(e) = find(name) {
            Kind::Dms(Some(e))
        } else if name == DmsSettings::NAME {
            Kind::Dms(None)
        } else if let Some(t) = INTEGRATOR_TYPES.iter().find(|t| **t == name) {
            Kind::Plugin(t)
        } else {
            return Err(format!(
                "unknown method \"{name}\" in \"{text}\"; a method is an estimator ({}) or an \
                 integrator ({}), optionally followed by @key=value settings, e.g. ocv@spe=8",
                names(),
                INTEGRATOR_TYPES.join(", ")
            ));
        };
        let mut m = Method {
            label: text.to_string(),
            kind,
            spe: None,
            spp: None,
            params: Vec::new(),
        };
        for part in parts {
            let (k, v) = part.split_once('=').ok_or_else(|| {
                format!("\"{part}\" in method \"{text}\" is not key=value (e.g. {name}@spp=16)")
            })?;
            let (k, v) = (k.trim(), v.trim());
            let count = |what: &str| -> Result<u32, String> {
                v.parse::<u32>().ok().filter(|n| *n >= 1).ok_or_else(|| {
                    format!("{what} in method \"{text}\" must be a whole number ≥ 1, got \"{v}\"")
                })
            };
            match k {
                "spp" => m.spp = Some(count("spp")?),
                "spe" if takes_spe(kind) => m.spe = Some(count("spe")?),
                "spe" => {
                    return Err(format!(
                        "method \"{text}\": spe is a setting of dms estimators and irrcache, not of {name}"
                    ))
                }
                "estimator" if matches!(kind, Kind::Dms(_)) => {
                    return Err(format!(
                        "method \"{text}\": name the estimator first instead (e.g. ocv@spe=8)"
                    ))
                }
                "" => return Err(format!("method \"{text}\": empty setting name")),
                _ => {
                    if m.params.iter().any(|(p, _)| p == k) {
                        return Err(format!("method \"{text}\" sets {k} twice"));
                    }
                    m.params.push((k.to_string(), v.to_string()));
                }
            }
        }
        Ok(m)
    }

    /// The estimator of a `dms` method (`None` for other integrators and for `dms` itself,
    /// whose estimator is the scene's).
    pub fn estimator(&self) -> Option<&'static EstimatorInfo> {
        match self.kind {
            Kind::Dms(e) => e,
            Kind::Plugin(_) | Kind::External => None,
        }
    }

    /// Whether this is a plain baseline: `direct` or `path` with its defaults (`path`
    /// takes the comparison's depths).
    pub fn is_plain(&self) -> bool {
        matches!(self.kind, Kind::Plugin(k) if k == PLAIN || k == ocv_render::integrator::PathSettings::NAME)
            && self.params.is_empty()
    }

    /// A file-name-safe form of the label (`ocv@spe=8` → `ocv_spe8`).
    pub fn file_stem(&self) -> String {
        let mut s = String::new();
        for c in self.label.chars() {
            match c {
                'a'..='z' | 'A'..='Z' | '0'..='9' | '-' | '.' => s.push(c),
                '@' => s.push('_'),
                _ => {}
            }
        }
        s
    }

    /// This method's integrator for `scene`: `dms` methods start from `base` (the
    /// comparison's shared settings) with their estimator and SPE (`default_spe` unless
    /// set); other integrators from the scene's own element when it names them, else from
    /// their defaults, with `hide_emitters` as `base`'s so all methods render the same
    /// image.
    pub fn build(
        &self,
        scene: &Scene,
        base: &DmsSettings,
        default_spe: u32,
    ) -> Result<Integrator, String> {
        let fail = |e: String| format!("method \"{}\": {e}", self.label);
        let spe = self.spe.unwrap_or(default_spe);
        match self.kind {
            Kind::Dms(e) if self.params.is_empty() => {
                crate::variant::dms_with(scene, base, e.unwrap_or(base.estimator), Some(spe))
                    .map_err(fail)
            }
            Kind::Dms(e) => {
                let mut params = vec![
                    (
                        "estimator".to_string(),
                        e.unwrap_or(base.estimator).name.to_string(),
                    ),
                    ("spe".to_string(), spe.to_string()),
                ];
                params.extend(self.params.iter().cloned());
                let node = node_with(scene, DmsSettings::NAME, &params, base.hide_emitters);
                Integrator::from_node(&node, scene).map_err(|e| fail(e.to_string()))
            }
            Kind::Plugin(kind) => {
                let mut params = self.params.clone();
                // `irrcache` takes the comparison's SPE, as the `dms` methods do.
                if takes_spe(self.kind) {
                    params.push(("spe".to_string(), spe.to_string()));
                }
                // `path` and `irrcache` render what the comparison's `dms` renders: the
                // same depths.
                if kind == ocv_render::integrator::PathSettings::NAME
                    || kind == ocv_render::integrator::IrrcacheSettings::NAME
                {
                    let depth = base.max_depth.map_or(-1, i64::from);
                    for (k, v) in [
                        ("max_depth", depth.to_string()),
                        ("rr_depth", base.rr_depth.to_string()),
                    ] {
                        if !params.iter().any(|(p, _)| p == k) {
                            params.push((k.to_string(), v));
                        }
                    }
                }
                let node = node_with(scene, kind, &params, base.hide_emitters);
                Integrator::from_node(&node, scene).map_err(|e| fail(e.to_string()))
            }
            Kind::External => Err(fail("images made elsewhere are not rendered".into())),
        }
    }

    /// Images made elsewhere, labelled `label`.
    pub fn external(label: &str) -> Self {
        Self {
            label: label.to_string(),
            kind: Kind::External,
            spe: None,
            spp: None,
            params: Vec::new(),
        }
    }
}

/// Whether methods of `kind` take `@spe=N` (and the comparison's SPE): `dms` estimators
/// and `irrcache`, whose records' source estimates are `dms` estimates.
fn takes_spe(kind: Kind) -> bool {
    match kind {
        Kind::Dms(_) => true,
        Kind::Plugin(k) => k == ocv_render::integrator::IrrcacheSettings::NAME,
        Kind::External => false,
    }
}

/// The scene's integrator element when it is of type `kind`, else an empty one, with
/// `params` set (replacing the element's own) and `hide_emitters` unless the element or
/// `params` set it.
fn node_with(scene: &Scene, kind: &str, params: &[(String, String)], hide_emitters: bool) -> Node {
    let own = scene
        .integrator_node
        .as_ref()
        .filter(|n| n.attr("type").map(|a| a.value.as_str()) == Some(kind));
    let mut node = match own {
        Some(n) => n.clone(),
        None => ocv_render::integrator::synthetic_node(&scene.root_loc, kind, &[]),
    };
    let mut all: Vec<(String, String)> = params.to_vec();
    let named = |c: &Node| c.attr("name").map(|a| a.value.clone());
    let sets = |n: &Node, name: &str| n.children.iter().any(|c| named(c).as_deref() == Some(name));
    if !sets(&node, "hide_emitters") && !all.iter().any(|(k, _)| k == "hide_emitters") {
        all.push(("hide_emitters".into(), hide_emitters.to_string()));
    }
    let extra = ocv_render::integrator::synthetic_node(&scene.root_loc, kind, &all);
    node.children.retain(|c| {
        !all.iter()
            .any(|(k, _)| named(c).as_deref() == Some(k.as_str()))
    });
    node.children.extend(extra.children);
    node
}

/// Builds every method's integrator for `scene` once, so a bad setting is reported
/// before any rendering.
pub fn check_all(
    methods: &[Method],
    scene: &Scene,
    base: &DmsSettings,
    default_spe: u32,
) -> Result<(), String> {
    for m in methods {
        m.build(scene, base, default_spe)?;
    }
    Ok(())
}

/// Parses a comma-separated list of methods; with `plain` (a baseline's name, see
/// [`plain_name`]), adds that baseline at the end when the list has no plain one.
pub fn parse_methods(list: &str, plain: Option<&str>) -> Result<Vec<Method>, String> {
    let mut out: Vec<Method> = Vec::new();
    for item in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let m = Method::parse(item)?;
        if out
            .iter()
            .any(|o| o.label == m.label || o.file_stem() == m.file_stem())
        {
            return Err(format!("method \"{}\" is listed twice", m.label));
        }
        out.push(m);
    }
    if out.is_empty() {
        return Err("no methods given; e.g. --methods direct,mis,ocv@spe=8".into());
    }
    if let Some(name) = plain {
        if !out.iter().any(Method::is_plain) {
            out.push(Method::parse(name)?);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn methods_parse_with_their_settings() {
        let m = Method::parse("ocv@spe=8@spp=32").unwrap();
        assert_eq!(m.estimator().map(|e| e.name), Some("ocv"));
        assert_eq!((m.spe, m.spp), (Some(8), Some(32)));
        assert_eq!(m.file_stem(), "ocv_spe8_spp32");
        let d = Method::parse("direct@emitter_samples=2").unwrap();
        assert_eq!(d.kind, Kind::Plugin("direct"));
        assert_eq!(d.params, vec![("emitter_samples".into(), "2".into())]);
        assert!(!d.is_plain());
        assert!(Method::parse("direct").unwrap().is_plain());
        assert_eq!(Method::parse("dms").unwrap().kind, Kind::Dms(None));
    }

    #[test]
    fn bad_methods_say_why() {
        for (text, says) in [
            ("nope", "unknown method"),
            ("ocv@spe", "not key=value"),
            ("ocv@spe=0", "whole number"),
            ("direct@spe=8", "setting of dms"),
            ("mis@estimator=ocv", "name the estimator first"),
            ("ocv@lambda=1@lambda=2", "twice"),
        ] {
            let e = Method::parse(text).unwrap_err();
            assert!(e.contains(says), "{text}: {e}");
        }
        assert!(parse_methods("ocv,ocv", None)
            .unwrap_err()
            .contains("twice"));
        assert!(parse_methods(" , ", None).is_err());
    }

    #[test]
    fn the_plain_baseline_is_added_once() {
        let m = parse_methods("mis,ocv@spe=8", Some(PLAIN)).unwrap();
        assert_eq!(m.len(), 3);
        assert!(m[2].is_plain());
        assert_eq!(parse_methods("direct,ocv", Some(PLAIN)).unwrap().len(), 2);
        assert_eq!(parse_methods("mis", None).unwrap().len(), 1);
    }
}
