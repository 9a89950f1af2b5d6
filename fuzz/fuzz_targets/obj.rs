//! OBJ text: parsed, and when it parses, made into a world-space mesh.
#![no_main]

use libfuzzer_sys::fuzz_target;
use ocv_render::math::Transform;
use ocv_render::shape::{obj, Mesh};

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Ok(m) = obj::parse(&text, true) {
        let _ = Mesh::new(m, &Transform::IDENTITY, false, false);
    }
});
