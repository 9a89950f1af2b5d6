//! Image files as textures read them: the first byte picks the format (PNG, EXR, JPEG,
//! HDR), the rest is the file.
#![no_main]

use libfuzzer_sys::fuzz_target;
use ocv_render::bitmap::Bitmap;
use ocv_render::scene::limits::scoped;

fuzz_target!(|data: &[u8]| {
    let Some((&kind, bytes)) = data.split_first() else {
        return;
    };
    let ext = ["png", "exr", "jpg", "hdr"][usize::from(kind) % 4];
    let path = ocv_fuzz::scratch_file(&format!("input.{ext}"), bytes);
    scoped(ocv_fuzz::limits(), || {
        let _ = Bitmap::read(&path, kind & 4 != 0);
    });
});
