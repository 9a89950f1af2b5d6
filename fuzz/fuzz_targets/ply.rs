//! PLY bytes (ascii and both binary encodings), with the limits of a fuzzed load.
#![no_main]

use libfuzzer_sys::fuzz_target;
use ocv_render::math::Transform;
use ocv_render::scene::limits::scoped;
use ocv_render::shape::{ply, Mesh};

fuzz_target!(|data: &[u8]| {
    scoped(ocv_fuzz::limits(), || {
        if let Ok(m) = ply::parse(data) {
            let _ = Mesh::new(m, &Transform::IDENTITY, false, false);
        }
    });
});
