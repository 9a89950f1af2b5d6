//! One scene, several estimators: switching the `dms` integrator's estimator (and samples
//! per estimate) of a loaded scene, so every method renders the same geometry.

use ocv_render::integrator::{DmsEstimator, IntegratorSpec};
use ocv_render::scene::Scene;

/// Sets the estimator (and, when given, the samples per estimate) of `scene`'s `dms`
/// integrator and re-derives its plan. Errors when the scene's integrator is not `dms`.
pub fn set_estimator(
    scene: &mut Scene,
    estimator: DmsEstimator,
    spe: Option<u32>,
) -> Result<(), String> {
    let IntegratorSpec::Dms(s) = &mut scene.integrator else {
        return Err(format!(
            "{} renders with the {} integrator; estimators are compared with dms \
             (add --integrator dms)",
            scene.path.display(),
            scene.integrator.name()
        ));
    };
    s.estimator = estimator;
    if let Some(n) = spe {
        s.spe = n;
    }
    s.plan = None;
    scene
        .integrator
        .prepare(&scene.geometry, &scene.emitters)
        .map_err(|e| format!("{}: {e}", scene.path.display()))
}

/// Parses a comma-separated list of estimator names.
pub fn parse_estimators(list: &str) -> Result<Vec<DmsEstimator>, String> {
    let names: Vec<&str> = DmsEstimator::ALL.iter().map(|(n, _)| *n).collect();
    let mut out = Vec::new();
    for name in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let e = DmsEstimator::parse(name).ok_or_else(|| {
            format!(
                "unknown estimator {name:?}; choose from {}",
                names.join(", ")
            )
        })?;
        if out.contains(&e) {
            return Err(format!("estimator {name:?} is listed twice"));
        }
        out.push(e);
    }
    if out.is_empty() {
        return Err("no estimators given; e.g. --estimators mis,ocv".into());
    }
    Ok(out)
}
