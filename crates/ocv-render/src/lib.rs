//! # ocv-render
//!
//! A physically based CPU renderer for Mitsuba 3 scenes, whose direct-lighting estimators
//! come from `ocv-estimators`. See the repository's `ARCHITECTURE.md` for the data flow.

pub mod accel;
#[cfg(feature = "embree")]
pub mod accel_embree;
pub mod bitmap;
pub mod bsdf;
pub mod camera;
pub mod emitter;
pub mod film;
pub mod image;
pub mod integrator;
pub mod math;
pub mod render;
pub mod sampler;
pub mod sampling;
pub mod scene;
pub mod shape;
pub mod spectrum;
pub mod texture;
