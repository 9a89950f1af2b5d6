//! Scene XML with `$name` substitution, `<default>`, `<include>` (of `inc.xml`, or of the
//! input itself: a cycle) and the meshes and images of the scratch folder: loaded with
//! small limits and, when it loads, rendered at 4×4 pixels and 1 sample per pixel.
#![no_main]

use libfuzzer_sys::fuzz_target;
use ocv_render::integrator::Integrator;
use ocv_render::scene::{load_str, LoadOptions};

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let path = ocv_fuzz::scratch().join("main.xml");
    let opts = LoadOptions {
        width: Some(4),
        height: Some(4),
        spp: Some(1),
        limits: ocv_fuzz::limits(),
        ..LoadOptions::default()
    };
    let Ok(scene) = load_str(&path, &text, &opts) else {
        return;
    };
    let Ok(integrator) = Integrator::from_scene(&scene) else {
        return;
    };
    let _ = ocv_render::render::render(&scene, &integrator, 1, 0, &|_, _| {});
});
