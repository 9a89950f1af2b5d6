//! A worker's side of a job sent elsewhere (a Ray task of the Python package): parse the
//! job ([`ocv_eval::exec::WireJob`]), load its scene from the flags it carries (the
//! driver's [`SceneArgs::context`]), build its integrator, check both fingerprints,
//! render the pass and answer its film as bytes. The last scene and its integrators are
//! kept, so a worker that gets many passes of one sweep loads the scene once, and the
//! passes of one chain (one method's, in order: see [`ocv_eval::exec::Job::chain`]) share
//! one integrator, as they do in a local run.

use std::sync::atomic::AtomicBool;
use std::sync::{Arc, Mutex};

use clap::Parser;
use ocv_eval::exec::{WireJob, Work};
use ocv_render::integrator::{DmsSettings, Integrator};
use ocv_render::scene::Scene;

use crate::eval_args::load_dms;
use crate::scene_args::SceneArgs;

/// The flags a job's context holds.
#[derive(Debug, Parser)]
#[command(name = "ocv-worker")]
struct Context {
    #[command(flatten)]
    scene: SceneArgs,
}

/// What a worker's integrator is kept under: its chain (or `None`) and its work.
type Key = (Option<u64>, Work);

struct Loaded {
    context: Vec<String>,
    scene: Scene,
    base: DmsSettings,
    /// By chain (`Some`: the integrator of one method's passes, in order) or, for
    /// independent passes, by work.
    integrators: Vec<(Key, Arc<Integrator>)>,
}

static LOADED: Mutex<Option<Loaded>> = Mutex::new(None);

/// The scene flags of a job's context, parsed.
fn parse_context(context: &[String]) -> Result<SceneArgs, String> {
    Context::try_parse_from(std::iter::once("ocv-worker").chain(context.iter().map(String::as_str)))
        .map(|c| c.scene)
        .map_err(|e| {
            format!("a job's scene flags do not parse on this worker (another ocv version?): {e}")
        })
}

/// Renders the job `job` (JSON) and returns its [`ocv_eval::exec::PassOutput`] bytes.
pub fn run_job(job: &str) -> Result<Vec<u8>, String> {
    let j = WireJob::parse(job)?;
    let mut guard = LOADED.lock().unwrap_or_else(|e| e.into_inner());
    if guard.as_ref().is_none_or(|l| l.context != j.context) {
        *guard = None;
        let args = parse_context(&j.context)?;
        let (scene, base) = load_dms(&args.scene, &args.load_options_keep_integrator())?;
        *guard = Some(Loaded {
            context: j.context.clone(),
            scene,
            base,
            integrators: Vec::new(),
        });
    }
    let l = guard.as_mut().ok_or("no scene loaded")?;
    let key: Key = (j.chain, j.work.clone());
    let integrator = match l.integrators.iter().find(|(k, _)| *k == key) {
        Some((_, i)) => i.clone(),
        None => {
            let i = Arc::new(j.work.build(&l.scene, &l.base)?);
            l.integrators.push((key, i.clone()));
            i
        }
    };
    let out = j.render(&l.scene, &integrator, &AtomicBool::new(false))?;
    Ok(out.to_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_context_parses_back_to_the_same_flags() {
        let args = Context::try_parse_from([
            "ocv-worker",
            "scenes/builtin/checkers.xml",
            "-D",
            "spp=4",
            "--define=x=-1",
            "--integrator",
            "dms",
            "--param",
            "bsdf_weight=0.25",
            "--spe",
            "8",
            "--spp",
            "16",
            "--width",
            "32",
            "--height",
            "24",
            "--seed",
            "7",
            "--rfilter",
            "box",
            "--limit",
            "xml-depth=80",
        ])
        .expect("parses")
        .scene;
        let ctx = args.context().expect("context");
        let back = parse_context(&ctx).expect("parses back");
        assert!(back.scene.is_absolute());
        let strip = |a: &SceneArgs| {
            let d = format!("{a:?}");
            d[d.find("define").unwrap_or(0)..].to_string()
        };
        assert_eq!(strip(&back), strip(&args));
        assert!(back.scene.ends_with("scenes/builtin/checkers.xml"));
        assert!(parse_context(&["--no-such-flag".into()]).is_err());
    }

    #[test]
    fn bad_jobs_are_errors_not_panics() {
        assert!(run_job("").is_err());
        assert!(run_job("{\"format\":\"ocv-job-1\"}").is_err());
    }
}
