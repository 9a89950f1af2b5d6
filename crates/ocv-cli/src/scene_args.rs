//! Flags shared by the subcommands that load a scene.

use std::collections::HashMap;
use std::path::PathBuf;

use ocv_render::film::Filter;
use ocv_render::scene::limits::Limits;
use ocv_render::scene::{AccelKind, LoadOptions};

/// Scene file and the overrides every scene command accepts.
#[derive(Debug, clap::Args)]
pub struct SceneArgs {
    /// A Mitsuba 3 XML scene file.
    pub scene: PathBuf,
    /// Scene parameter `name=value` (overrides `<default>`; repeatable).
    #[arg(short = 'D', long = "define", value_name = "NAME=VALUE", value_parser = parse_pair)]
    pub define: Vec<(String, String)>,
    /// Replace the scene's integrator (public scenes often name one Mitsuba lacks).
    #[arg(long, value_name = "TYPE")]
    pub integrator: Option<String>,
    /// A property `name=value` of the integrator given by --integrator (repeatable).
    #[arg(long = "param", value_name = "NAME=VALUE", value_parser = parse_pair, requires = "integrator")]
    pub params: Vec<(String, String)>,
    /// Estimator of the `dms` integrator (any of the estimator registry; light sampling
    /// alone: `--integrator dms --param bsdf_weight=0 --estimator mis`); implies
    /// --integrator dms.
    #[arg(long, value_parser = estimator_names())]
    pub estimator: Option<String>,
    /// Samples per estimate of the `dms` integrator; implies --integrator dms.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=65_536))]
    pub spe: Option<u32>,
    /// Samples per pixel (overrides the scene's sampler).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=16_777_216))]
    pub spp: Option<u32>,
    /// Image width in pixels.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=65_536))]
    pub width: Option<u32>,
    /// Image height in pixels.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=65_536))]
    pub height: Option<u32>,
    /// Random seed.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Ray-intersection backend: obvhs (pure Rust, default) or embree (needs a build with
    /// `--features embree`).
    #[arg(long, value_parser = ["obvhs", "embree"], default_value = "obvhs")]
    pub accel: String,
    /// Replace the film's reconstruction filter (box, tent or gaussian, default radii).
    #[arg(long, value_parser = ["box", "tent", "gaussian"])]
    pub rfilter: Option<String>,
    /// Raise (or lower) a limit on what the scene may make ocv read and allocate,
    /// `NAME=VALUE` (repeatable). Limits: xml-depth, xml-bytes, includes, value-bytes,
    /// material-nodes, image-pixels, film-pixels, mesh-elements; an error that hits one
    /// names it.
    #[arg(long = "limit", value_name = "NAME=VALUE", value_parser = parse_limit)]
    pub limits: Vec<(String, u64)>,
}

fn parse_limit(s: &str) -> Result<(String, u64), String> {
    let (k, v) = s
        .split_once('=')
        .ok_or_else(|| format!("expected NAME=VALUE, got {s:?}"))?;
    let v: u64 = v
        .trim()
        .parse()
        .map_err(|_| format!("the value of limit {k} must be a whole number, got {v:?}"))?;
    // Checked here, so that a misspelt name is an error before anything is loaded.
    Limits::default().set(k, v)?;
    Ok((k.to_string(), v))
}

fn parse_pair(s: &str) -> Result<(String, String), String> {
    match s.split_once('=') {
        Some((k, v))
            if !k.is_empty() && k.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') =>
        {
            Ok((k.to_string(), v.to_string()))
        }
        _ => Err(format!(
            "expected NAME=VALUE (NAME of letters, digits and _), got {s:?}"
        )),
    }
}

/// The estimator registry's names, as the values `--estimator` accepts.
pub fn estimator_names() -> clap::builder::PossibleValuesParser {
    clap::builder::PossibleValuesParser::new(
        ocv_estimators::ESTIMATORS
            .iter()
            .map(|e| clap::builder::PossibleValue::new(e.name).help(e.summary)),
    )
}

impl SceneArgs {
    /// `--integrator` with its `--param`s, where `--estimator` and `--spe` add to them
    /// (and select `dms` when no integrator is named).
    fn integrator_override(&self) -> Option<(String, Vec<(String, String)>)> {
        let mut params = self.params.clone();
        if let Some(e) = &self.estimator {
            params.push(("estimator".into(), e.clone()));
        }
        if let Some(n) = self.spe {
            params.push(("spe".into(), n.to_string()));
        }
        match &self.integrator {
            Some(t) => Some((t.clone(), params)),
            None if self.estimator.is_some() || self.spe.is_some() => Some(("dms".into(), params)),
            None => None,
        }
    }

    /// Refuses `--estimator` in a command that does not use it (it would be silently
    /// ignored); `instead` says what the command takes.
    pub fn refuse_estimator(&self, command: &str, instead: &str) -> Result<(), String> {
        match &self.estimator {
            Some(e) => Err(format!(
                "ocv {command} does not use --estimator (got \"{e}\"); {instead}"
            )),
            None => Ok(()),
        }
    }

    /// These flags as a command line (`SCENE [flags]`, the scene as an absolute path) that
    /// [`SceneArgs`] parses back to the same values: what a worker elsewhere loads the
    /// scene with (see [`crate::worker`]).
    pub fn context(&self) -> Result<Vec<String>, String> {
        let scene = std::path::absolute(&self.scene)
            .map_err(|e| format!("{}: {e}", self.scene.display()))?;
        let mut v = vec![scene.to_string_lossy().into_owned()];
        let mut flag = |name: &str, value: String| {
            v.push(format!("--{name}={value}"));
        };
        for (k, x) in &self.define {
            flag("define", format!("{k}={x}"));
        }
        if let Some(t) = &self.integrator {
            flag("integrator", t.clone());
        }
        for (k, x) in &self.params {
            flag("param", format!("{k}={x}"));
        }
        if let Some(e) = &self.estimator {
            flag("estimator", e.clone());
        }
        let numbers = [
            ("spe", self.spe),
            ("spp", self.spp),
            ("width", self.width),
            ("height", self.height),
        ];
        for (name, n) in numbers {
            if let Some(n) = n {
                flag(name, n.to_string());
            }
        }
        if let Some(s) = self.seed {
            flag("seed", s.to_string());
        }
        flag("accel", self.accel.clone());
        if let Some(f) = &self.rfilter {
            flag("rfilter", f.clone());
        }
        for (k, x) in &self.limits {
            flag("limit", format!("{k}={x}"));
        }
        Ok(v)
    }

    /// The loader options these flags describe.
    pub fn load_options(&self) -> LoadOptions {
        self.options_with(self.integrator_override())
    }

    /// The loader options, keeping the scene's own integrator unless --integrator names
    /// one (--spe and --estimator are then applied to the loaded `dms` integrator, so the
    /// scene's other dms settings survive).
    pub fn load_options_keep_integrator(&self) -> LoadOptions {
        let over = self.integrator.clone().map(|t| (t, self.params.clone()));
        self.options_with(over)
    }

    fn options_with(&self, integrator: Option<(String, Vec<(String, String)>)>) -> LoadOptions {
        LoadOptions {
            params: self.define.iter().cloned().collect::<HashMap<_, _>>(),
            strict_params: true,
            integrator,
            spp: self.spp,
            width: self.width,
            height: self.height,
            seed: self.seed,
            accel: if self.accel == "embree" {
                AccelKind::Embree
            } else {
                AccelKind::Obvhs
            },
            limits: {
                let mut l = Limits::DEFAULT;
                for (k, v) in &self.limits {
                    // Names and values were checked by parse_limit.
                    let _ = l.set(k, *v);
                }
                l
            },
            filter: self.rfilter.as_deref().map(|f| match f {
                "box" => Filter::Box,
                "tent" => Filter::Tent { radius: 1.0 },
                _ => Filter::Gaussian { stddev: 0.5 },
            }),
        }
    }
}
