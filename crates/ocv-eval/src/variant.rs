//! One scene, several estimators: the `dms` integrator of every method, built from the
//! scene's own `dms` settings (or dms's defaults) with another estimator and samples per
//! estimate. The scene is loaded once and never changed; each method gets its own
//! integrator (`ocv_render::render::render(&scene, &integrator, …)`).

use ocv_estimators::EstimatorInfo;
use ocv_render::integrator::{DmsSettings, Integrator, IntegratorPlugin};
use ocv_render::scene::Scene;

/// The scene's `dms` settings: its file's (or `--integrator`'s) when that is `dms`, else
/// dms's defaults. Estimators are compared with these settings (mixture weights, light
/// grouping, hidden emitters), each with its own estimator and SPE.
pub fn base_dms(scene: &Scene) -> Result<DmsSettings, String> {
    let fail = |e: ocv_render::scene::SceneError| e.to_string();
    match Integrator::from_scene(scene).map_err(fail)? {
        Integrator::Dms(s) => Ok(s),
        _ => match Integrator::build(scene, DmsSettings::NAME, &[]).map_err(fail)? {
            Integrator::Dms(s) => Ok(s),
            other => Err(format!("dms built a {} integrator", other.name())),
        },
    }
}

/// `base` with `estimator` (and, when given, `spe` samples per estimate), prepared for
/// `scene`.
pub fn dms_with(
    scene: &Scene,
    base: &DmsSettings,
    estimator: &'static EstimatorInfo,
    spe: Option<u32>,
) -> Result<Integrator, String> {
    let mut s = base.clone();
    s.estimator = estimator;
    if let Some(n) = spe {
        s.spe = n;
    }
    s.plan = None;
    s.prepare(scene)
        .map_err(|e| format!("{}: {e}", scene.path.display()))?;
    Ok(Integrator::Dms(s))
}
