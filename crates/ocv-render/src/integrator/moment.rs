//! `moment`: Mitsuba 3's moment integrator — the image of one nested integrator, and the
//! per-pixel second moment of its samples as AOVs.
//!
//! | parameter | type | default |
//! |---|---|---|
//! | (nested) | one `<integrator>` | required |
//!
//! The image is the nested integrator's; the AOVs are the nested integrator's own, then
//! `m2_r`, `m2_g`, `m2_b`: the mean of each sample's squared radiance, so that
//! `m2 − image²` is the variance of one sample (Mitsuba's test scenes wrap their
//! integrators in it to measure variance). Mitsuba accepts several nested integrators and
//! writes each one's channels; `ocv` renders one image per run and accepts one. Nested
//! integrators whose samples are corrected per pixel after the pass (`dms` with
//! `ocv-pixel`) have no per-sample value to square and are refused.
//!
//! ```xml
//! <integrator type="moment"><integrator type="path"/></integrator>
//! ```

use std::sync::atomic::AtomicBool;

use super::{Integrator, IntegratorPlugin};
use crate::math::{Color, Ray};
use crate::sampler::PixelSampler;
use crate::scene::props::Props;
use crate::scene::{Scene, SceneError, SceneResult};

/// Settings of `moment`.
#[derive(Debug, Clone, PartialEq)]
pub struct MomentSettings {
    /// The integrator whose samples are squared.
    pub nested: Box<Integrator>,
}

impl IntegratorPlugin for MomentSettings {
    const NAME: &'static str = "moment";

    fn from_props(p: &mut Props<'_>) -> SceneResult<Self> {
        let children = p.objects(&["integrator"]);
        let [child] = children.as_slice() else {
            return Err(SceneError::at(
                &p.node().loc,
                format!(
                    "moment needs exactly one nested <integrator>, got {}",
                    children.len()
                ),
            )
            .hint("ocv renders one integrator per run: keep one nested integrator, or override it with --integrator TYPE"));
        };
        Ok(Self {
            nested: Box::new(Integrator::from_node_unprepared(child)?),
        })
    }

    fn prepare(&mut self, scene: &Scene) -> Result<(), String> {
        if self.nested.deferred_controls() > 0 {
            return Err(format!(
                "moment cannot wrap this {} configuration: its samples are corrected per pixel after the pass, so they have no second moment",
                self.nested.name()
            ));
        }
        self.nested.prepare_for(scene)
    }

    fn li(&self, scene: &Scene, ray: &Ray, sampler: &mut PixelSampler, aov: &mut [f64]) -> Color {
        let n = aov.len().saturating_sub(3);
        let (own, m2) = aov.split_at_mut(n);
        let c = self.nested.li_aov(scene, ray, sampler, own);
        if m2.len() == 3 {
            m2.copy_from_slice(&[c.r * c.r, c.g * c.g, c.b * c.b]);
        }
        c
    }

    fn aov_names(&self) -> Vec<String> {
        let mut names = self.nested.aov_names();
        names.extend(["m2_r", "m2_g", "m2_b"].map(String::from));
        names
    }

    fn shading_samples(&self) -> u32 {
        self.nested.shading_samples()
    }

    fn begin_pass(&self, scene: &Scene, stream: u64, cancel: &AtomicBool) {
        self.nested.begin_pass(scene, stream, cancel);
    }

    fn report(&self) -> Option<String> {
        self.nested.report()
    }
}
