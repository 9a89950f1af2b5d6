//! Helpers shared by the integration tests of `ocv-eval`.

#![allow(
    clippy::unwrap_used,
    dead_code,
    reason = "test code; each test file uses its share"
)]

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use ocv_render::scene::{load_file, LoadOptions, Scene};

/// A built-in scene at `w`×`h`.
pub fn builtin(name: &str, w: u32, h: u32) -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenes/builtin")
        .join(format!("{name}.xml"));
    let mut params = HashMap::new();
    params.insert("width".to_string(), w.to_string());
    params.insert("height".to_string(), h.to_string());
    load_file(
        &path,
        &LoadOptions {
            params,
            ..LoadOptions::default()
        },
    )
    .unwrap()
}

/// An empty temporary folder of this process named after `name`.
pub fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ocv-eval-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}
