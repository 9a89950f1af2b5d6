//! Passes rendered elsewhere give the numbers of a local run: an executor that sends
//! every job through its wire form (JSON in, bytes out) to a "worker" holding its own
//! copy of the scene, rendering the jobs in reverse order and on one thread, yields the
//! same reference file and the same sweep as local rendering; a sweep's recorded plan,
//! replayed, renders the same images bit for bit; and a worker with another scene refuses
//! the job.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "test code: a failure is a test failure"
)]

use std::collections::HashMap;
use std::sync::atomic::AtomicBool;
use std::sync::Mutex;

use ocv_eval::exec::{Event, Executor, Job, PassOutput, WireJob};
use ocv_eval::reference::{ensure, ensure_on, ReferenceSpec};
use ocv_eval::sweep::{sweep, sweep_on, SweepSpec};
use ocv_eval::variant::base_dms;
use ocv_render::integrator::{DmsSettings, Integrator};
use ocv_render::scene::Scene;

mod common;
use common::{builtin, temp};

/// A worker elsewhere: its own scene, jobs only as JSON, answers only as bytes, on one
/// thread; the chains of a batch in reverse order (each chain's passes in order, with
/// the integrator it keeps between batches), independent passes last first.
struct Wire {
    scene: Scene,
    base: DmsSettings,
    driver_hash: u64,
    chains: Mutex<HashMap<u64, Integrator>>,
}

impl Executor for Wire {
    fn run(
        &self,
        jobs: &[Job],
        _tiles: &(dyn Fn(usize, usize) + Sync),
        on: &mut dyn FnMut(Event) -> Result<(), String>,
    ) -> Result<bool, String> {
        let never = AtomicBool::new(false);
        let mut order: Vec<usize> = (0..jobs.len()).collect();
        let first = |c: Option<u64>| jobs.iter().position(|j| j.chain == c);
        // Chains by first appearance, reversed; within a chain, in order.
        order.sort_by_key(|&i| match jobs[i].chain {
            Some(c) => (usize::MAX - first(Some(c)).unwrap_or(0), i),
            None => (0, usize::MAX - i),
        });
        let mut answers: Vec<Option<Vec<u8>>> = vec![None; jobs.len()];
        let mut chains = self.chains.lock().unwrap();
        for i in order {
            let w = WireJob::parse(&jobs[i].to_json(&["ctx".into()], self.driver_hash, 1))?;
            let fresh = w.work.build(&self.scene, &self.base)?;
            let integrator = match w.chain {
                Some(c) => chains.entry(c).or_insert(fresh),
                None => &fresh,
            };
            answers[i] = Some(w.render(&self.scene, integrator, &never)?.to_bytes());
        }
        for (i, a) in answers.iter().enumerate() {
            on(Event::Started(i))?;
            on(Event::Done(i, PassOutput::from_bytes(a.as_ref().unwrap())?))?;
        }
        Ok(true)
    }
}

fn wire(name: &str, w: u32, h: u32) -> Wire {
    let scene = builtin(name, w, h);
    let base = base_dms(&scene).unwrap();
    Wire {
        driver_hash: scene.content_hash,
        scene,
        base,
        chains: Mutex::new(HashMap::new()),
    }
}

#[test]
fn a_reference_rendered_elsewhere_is_the_local_one_bit_for_bit() {
    let scene = builtin("cbox", 20, 16);
    let base = base_dms(&scene).unwrap();
    let spec = ReferenceSpec {
        spp: 8,
        passes: 4,
        spe: 8,
    };
    let never = AtomicBool::new(false);
    let (a, b) = (temp("ref-local"), temp("ref-wire"));
    let (local, _) = ensure(&scene, &base, &a, &spec, 0, &|_, _, _, _| {}, &never).unwrap();
    let w = wire("cbox", 20, 16);
    let (remote, info) = ensure_on(&scene, &base, &b, &spec, &w, &|_, _, _, _| {}).unwrap();
    assert_eq!(info.rendered_passes, 4);
    assert_eq!(local.image.data, remote.image.data);
    assert_eq!(local.variance.data, remote.variance.data);
    assert_eq!(local.lum_variance, remote.lum_variance);
    let _ = (std::fs::remove_dir_all(a), std::fs::remove_dir_all(b));
}

#[test]
fn a_sweep_elsewhere_replays_here_to_the_same_numbers_and_back() {
    let scene = builtin("checkers", 24, 24);
    let base = base_dms(&scene).unwrap();
    let never = AtomicBool::new(false);
    let spec_ref = ReferenceSpec {
        spp: 16,
        passes: 2,
        spe: 8,
    };
    let dir = temp("sweep-ref");
    let (reference, _) =
        ensure(&scene, &base, &dir, &spec_ref, 0, &|_, _, _, _| {}, &never).unwrap();
    let mut spec = SweepSpec {
        base,
        estimators: ["mis", "ocv", "ocv-carry"]
            .iter()
            .map(|n| ocv_estimators::registry::find(n).unwrap())
            .collect(),
        spes: vec![2, 8],
        budget: 0.03,
        scale: 80.0,
        threads: 0,
        replay: None,
    };
    let w = wire("checkers", 24, 24);
    let remote = sweep_on(
        &scene,
        "checkers",
        reference.clone(),
        16,
        &spec,
        &w,
        &|_, _| {},
    )
    .unwrap();
    let plan = ocv_eval::plan::of(&remote.comparison);
    assert_eq!(plan.len(), 7);
    // Through plan.json, as `ocv sweep --replay` reads it.
    let text = ocv_eval::plan::to_json(&remote.comparison).unwrap();
    let (name, parsed) = ocv_eval::plan::from_json(&text, "plan.json").unwrap();
    assert_eq!((name.as_str(), &parsed), ("checkers", &plan));
    spec.replay = Some(parsed);
    spec.threads = 1;
    let here = sweep(
        &scene,
        "checkers",
        reference.clone(),
        16,
        &spec,
        &|_, _| {},
        &never,
    )
    .unwrap();
    let same = |a: &ocv_eval::sweep::Sweep, b: &ocv_eval::sweep::Sweep| {
        assert_eq!(a.comparison.methods.len(), b.comparison.methods.len());
        for (x, y) in a.comparison.methods.iter().zip(&b.comparison.methods) {
            let (ox, oy) = (x.time.as_ref().unwrap(), y.time.as_ref().unwrap());
            assert_eq!(x.label(), y.label());
            assert_eq!(ox.acc.image().data, oy.acc.image().data, "{}", x.label());
            assert_eq!(ox.acc.spp, oy.acc.spp);
            assert_eq!(ox.errors.rel_mse.to_bits(), oy.errors.rel_mse.to_bits());
            assert_eq!(
                ox.errors.perceptual.to_bits(),
                oy.errors.perceptual.to_bits()
            );
            assert_eq!(
                format!("{:?}", ox.bias),
                format!("{:?}", oy.bias),
                "{}",
                x.label()
            );
            assert_eq!(x.passes, y.passes);
        }
    };
    same(&remote, &here);
    // And back: the local replay's plan, rendered elsewhere.
    spec.replay = Some(ocv_eval::plan::of(&here.comparison));
    let back = sweep_on(&scene, "checkers", reference, 16, &spec, &w, &|_, _| {}).unwrap();
    same(&here, &back);
    // A plan of other configurations is refused, naming the one it lacks.
    spec.spes = vec![2];
    let e = sweep(
        &scene,
        "checkers",
        here.comparison.reference.clone(),
        16,
        &spec,
        &|_, _| {},
        &never,
    )
    .expect_err("the plan has spe=8 passes");
    assert!(e.contains("@spe=8"), "{e}");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_worker_with_another_scene_refuses_the_job() {
    let scene = builtin("cbox", 20, 16);
    let base = base_dms(&scene).unwrap();
    let spec = ReferenceSpec {
        spp: 4,
        passes: 2,
        spe: 8,
    };
    let mut w = wire("cbox", 20, 16);
    w.driver_hash ^= 1;
    let dir = temp("ref-other");
    let e = ensure_on(&scene, &base, &dir, &spec, &w, &|_, _, _, _| {}).expect_err("other scene");
    assert!(e.contains("same scene files at the same path"), "{e}");
    let _ = std::fs::remove_dir_all(dir);
}
