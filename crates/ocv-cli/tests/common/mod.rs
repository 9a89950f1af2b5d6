//! Helpers of the `ocv` end-to-end tests.

#![allow(
    clippy::expect_used,
    reason = "a test helper: failing to start the binary fails the test"
)]
#![allow(dead_code)]

use std::process::Command;

/// Runs `ocv args…`: (success, stdout, stderr).
pub fn ocv(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_ocv"))
        .args(args)
        .output()
        .expect("the ocv binary runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}
