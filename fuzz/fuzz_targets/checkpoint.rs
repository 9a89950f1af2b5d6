//! Reference checkpoints (the cache's resumable files): loaded with the key of their
//! header's second word, so inputs reach past the key check.
#![no_main]

use libfuzzer_sys::fuzz_target;
use ocv_eval::accum::Accum;

fuzz_target!(|data: &[u8]| {
    let key = data
        .get(8..16)
        .map_or(0, |b| u64::from_le_bytes(b.try_into().unwrap_or([0; 8])));
    let path = ocv_fuzz::scratch_file("checkpoint.bin", data);
    if let Ok(Some(a)) = Accum::load(&path, key) {
        let _ = a.image();
        let _ = a.lum_variance();
    }
});
