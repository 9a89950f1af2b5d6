//! The `dms` integrator with every estimator against closed-form answers (camera inside an
//! emitting sphere: `Le (1 + ρ)`; a plane under a rectangle and under a disk light), the
//! degenerate cases (SPE smaller than the number of lights, a light behind the surface, a
//! light occluded at every sample, zero-radiance lights), and OCV's error below MIS's on a
//! scene where BSDF and light sampling each win in different regions.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "test code"
)]

mod common;

use std::f64::consts::PI;

use ocv_render::image::Image;
use ocv_render::integrator::Integrator;
use ocv_render::render::render;

/// Unbiased estimators: their images must match the closed forms within noise.
/// (`light` here: light sampling alone, `mis` with `bsdf_weight` 0.)
const UNBIASED: [&str; 8] = [
    "single",
    "light",
    "mis",
    "power",
    "ocv-unbiased",
    "ocv-carry",
    "mis-adapt",
    "ocv-adapt",
];
/// Correlated sampling with an exact control integral: consistent (its weight is fitted).
const CS: &str = "cs";
/// Consistent estimators (bias O(1/SPE)): their bias must fall with SPE.
const CONSISTENT: [&str; 6] = ["ocv", "omis", CS, "ocv-pool", "ocv-shrink", "ocv-pixel"];

fn stats(img: &Image) -> ([f64; 3], [f64; 3]) {
    let n = img.data.len() as f64;
    let mut m = [0.0; 3];
    let mut s2 = [0.0; 3];
    for p in &img.data {
        for c in 0..3 {
            m[c] += p[c] / n;
            s2[c] += p[c] * p[c] / n;
        }
    }
    let se = [0, 1, 2].map(|c| ((s2[c] - m[c] * m[c]).max(0.0) / n).sqrt());
    (m, se)
}

/// A `dms` element; `light` is light sampling alone (`mis` with `bsdf_weight` 0).
fn dms(estimator: &str, spe: u32) -> String {
    let (estimator, extra) = match estimator {
        "light" => ("mis", r#"<float name="bsdf_weight" value="0"/>"#),
        e => (e, ""),
    };
    format!(
        r#"<integrator type="dms"><string name="estimator" value="{estimator}"/><integer name="spe" value="{spe}"/>{extra}</integrator>"#
    )
}

fn measure(xml: &str) -> ([f64; 3], [f64; 3]) {
    let scene = common::scene(xml);
    let (img, st) = render(
        &scene,
        &Integrator::from_scene(&scene).unwrap(),
        2,
        0,
        &|_, _| {},
    )
    .unwrap();
    assert_eq!(st.invalid, 0);
    stats(&img)
}

/// Relative bias at SPE 8 and 64 (4 SE of noise subtracted), which must fall.
fn check_consistent(label: &str, make: impl Fn(u32) -> String, want: f64) {
    let mut rel = Vec::new();
    for spe in [8, 64] {
        let (m, se) = measure(&make(spe));
        println!(
            "{label:40} SPE {spe:2}: {:.6} ± {:.6} (expected {want:.6})",
            m[0], se[0]
        );
        rel.push(((m[0] - want).abs() - 4.0 * se[0] - 1e-6 * want).max(0.0) / want);
    }
    assert!(
        rel[1] <= rel[0] && rel[1] < 0.005,
        "{label}: excess relative bias {rel:?} does not fall below 0.5%"
    );
}

fn check(label: &str, xml: &str, want: [f64; 3]) {
    let (m, se) = measure(xml);
    println!(
        "{label:40} {:.6} ± {:.6} (expected {:.6})",
        m[0], se[0], want[0]
    );
    for c in 0..3 {
        let tol = 4.0 * se[c] + 1e-6 * want[c].abs();
        assert!(
            (m[c] - want[c]).abs() <= tol,
            "{label}: channel {c}: {} vs {} (tolerance {tol})",
            m[c],
            want[c]
        );
    }
}

#[test]
fn every_estimator_inside_an_emitting_sphere() {
    let sphere = |e: &str, spe: u32| {
        format!(
            r#"<scene version="3.0.0">{}
            <sensor type="perspective"><float name="fov" value="90"/>
                <transform name="to_world"><lookat origin="0.3,0.2,0" target="1,0.5,0.2" up="0,1,0"/></transform>
                <film type="hdrfilm"><integer name="width" value="16"/><integer name="height" value="16"/><rfilter type="box"/></film>
                <sampler type="independent"><integer name="sample_count" value="2"/></sampler></sensor>
            <shape type="sphere"><float name="radius" value="3"/><boolean name="flip_normals" value="true"/>
                <bsdf type="diffuse"><float name="reflectance" value="0.6"/></bsdf>
                <emitter type="area"><rgb name="radiance" value="1, 2, 0.5"/></emitter></shape>
            </scene>"#,
            dms(e, spe)
        )
    };
    for e in UNBIASED {
        check(&format!("sphere, {e}"), &sphere(e, 16), [1.6, 3.2, 0.8]);
    }
    for e in CONSISTENT {
        check_consistent(&format!("sphere, {e}"), |spe| sphere(e, spe), 1.6);
    }
}

fn plane_scene(light: &str, integrator: &str, spp: u32) -> String {
    format!(
        r#"<scene version="3.0.0">{integrator}
        <sensor type="perspective"><float name="fov" value="0.2"/>
            <transform name="to_world"><lookat origin="4,0,1.5" target="0,0,0" up="0,0,1"/></transform>
            <film type="hdrfilm"><integer name="width" value="16"/><integer name="height" value="16"/><rfilter type="box"/></film>
            <sampler type="independent"><integer name="sample_count" value="{spp}"/></sampler></sensor>
        <shape type="rectangle"><transform name="to_world"><scale value="10"/></transform>
            <bsdf type="diffuse"><float name="reflectance" value="0.5"/></bsdf></shape>
        {light}
        </scene>"#
    )
}

fn rectangle_irradiance(a: f64, b: f64, h: f64, l: f64) -> f64 {
    let (x, y) = (a / h, b / h);
    let f = (x / (1.0 + x * x).sqrt() * (y / (1.0 + x * x).sqrt()).atan()
        + y / (1.0 + y * y).sqrt() * (x / (1.0 + y * y).sqrt()).atan())
        / (2.0 * PI);
    4.0 * f * PI * l
}

#[test]
fn every_estimator_under_a_rectangle_and_a_disk() {
    let rect = r#"<shape type="rectangle"><transform name="to_world"><scale x="0.6" y="0.4" z="1"/><rotate x="1" angle="180"/><translate z="1"/></transform>
           <emitter type="area"><rgb name="radiance" value="3"/></emitter></shape>"#;
    let want_rect = 0.5 * rectangle_irradiance(0.6, 0.4, 1.0, 3.0) / PI;
    let disk = r#"<shape type="disk"><transform name="to_world"><scale value="0.7"/><rotate x="1" angle="180"/><translate z="1.2"/></transform>
           <emitter type="area"><rgb name="radiance" value="2"/></emitter></shape>"#;
    let want_disk = 0.5 * 2.0 * 0.49 / (1.44 + 0.49);
    for e in UNBIASED {
        check(
            &format!("rectangle, {e}"),
            &plane_scene(rect, &dms(e, 16), 16),
            [want_rect; 3],
        );
        check(
            &format!("disk, {e}"),
            &plane_scene(disk, &dms(e, 16), 16),
            [want_disk; 3],
        );
    }
    for e in CONSISTENT {
        check_consistent(
            &format!("rectangle, {e}"),
            |spe| plane_scene(rect, &dms(e, spe), 16),
            want_rect,
        );
        check_consistent(
            &format!("disk, {e}"),
            |spe| plane_scene(disk, &dms(e, spe), 16),
            want_disk,
        );
    }
}

#[test]
fn degenerate_light_setups() {
    let lights = |extra: &str| {
        format!(
            r#"<shape type="rectangle"><transform name="to_world"><scale x="0.6" y="0.4" z="1"/><rotate x="1" angle="180"/><translate z="1"/></transform>
               <emitter type="area"><rgb name="radiance" value="3"/></emitter></shape>{extra}"#
        )
    };
    let want = 0.5 * rectangle_irradiance(0.6, 0.4, 1.0, 3.0) / PI;
    // A light below the plane (behind the surface), a zero-radiance light, and a light
    // boxed in by an occluder: none may change the answer, for any estimator.
    let extra = r#"
        <shape type="disk"><transform name="to_world"><scale value="0.5"/><translate z="-1"/></transform>
            <emitter type="area"><rgb name="radiance" value="5"/></emitter></shape>
        <shape type="sphere"><point name="center" x="2" y="2" z="1"/><float name="radius" value="0.2"/>
            <emitter type="area"><rgb name="radiance" value="0"/></emitter></shape>
        <shape type="sphere"><point name="center" x="-2" y="1" z="1"/><float name="radius" value="0.1"/>
            <emitter type="area"><rgb name="radiance" value="50"/></emitter></shape>
        <shape type="cube"><transform name="to_world"><scale value="0.3"/><translate x="-2" y="1" z="1"/></transform></shape>"#;
    for e in UNBIASED {
        check(
            &format!("4 lights (3 contribute nothing), {e}"),
            &plane_scene(&lights(extra), &dms(e, 16), 16),
            [want; 3],
        );
    }
    for e in ["ocv", "omis"] {
        check_consistent(
            &format!("4 lights (3 contribute nothing), {e}"),
            |spe| plane_scene(&lights(extra), &dms(e, spe), 16),
            want,
        );
    }
    // Correlated sampling's correlated function ignores occlusion: with a light boxed in by
    // an occluder, BSDF samples rarely see it and the fitted weight is biased at small N.
    // It must still converge: the excess bias falls with SPE.
    let mut rel = Vec::new();
    for spe in [8, 64, 256] {
        let (m, se) = measure(&plane_scene(&lights(extra), &dms(CS, spe), 16));
        println!(
            "4 lights with a boxed-in light, cs SPE {spe:3}: {:.6} ± {:.6} (expected {want:.6})",
            m[0], se[0]
        );
        rel.push(((m[0] - want).abs() - 4.0 * se[0]).max(0.0) / want);
    }
    assert!(
        rel[2] < rel[1] && rel[1] < rel[0],
        "cs bias does not fall with SPE: {rel:?}"
    );
    // SPE smaller than the number of components: lights are grouped, still unbiased
    // (OCV needs several samples per component; the paper: SPE < ~10 is unusable).
    for e in ["single", "light", "mis", "power"] {
        check(
            &format!("SPE 3 < 5 components, {e}"),
            &plane_scene(&lights(extra), &dms(e, 3), 64),
            [want; 3],
        );
    }
    // SPE 1 cannot hold two components deterministically: the estimators that take
    // random components draw each sample's component at random and stay unbiased ...
    for e in ["mis", "ocv-carry"] {
        check(
            &format!("SPE 1 < 2 components, random mixture, {e}"),
            &plane_scene(&lights(""), &dms(e, 1), 256),
            [want; 3],
        );
    }
    // ... the others are refused by the loader with a message, not a panic.
    let xml = plane_scene(&lights(""), &dms("power", 1), 4);
    let err = ocv_render::scene::load_str(std::path::Path::new("t.xml"), &xml, &Default::default())
        .err()
        .map(|e| e.to_string());
    assert!(
        err.as_deref().is_some_and(
            |m| m.contains("samples cannot cover") || m.contains("deterministic mixture")
        ),
        "{err:?}"
    );
}

#[test]
fn light_weights_change_the_mixture_not_the_answer() {
    let lights = r#"<shape type="rectangle"><transform name="to_world"><scale x="0.6" y="0.4" z="1"/><rotate x="1" angle="180"/><translate z="1"/></transform>
           <emitter type="area"><rgb name="radiance" value="3"/></emitter></shape>
        <shape type="sphere"><point name="center" x="30" y="0" z="1"/><float name="radius" value="0.01"/>
           <emitter type="area"><rgb name="radiance" value="1"/></emitter></shape>"#;
    // The far sphere adds ≈ 0.5·1·(0.01/30)²·cos — below the noise; the rectangle dominates.
    let want = 0.5 * rectangle_irradiance(0.6, 0.4, 1.0, 3.0) / PI;
    for e in ["mis", "ocv-unbiased"] {
        let integrator = format!(
            r#"<integrator type="dms"><string name="estimator" value="{e}"/><integer name="spe" value="16"/>
               <string name="light_weights" value="3, 1"/></integrator>"#
        );
        let scene = common::scene(&plane_scene(lights, &integrator, 16));
        let Ok(Integrator::Dms(s)) = Integrator::from_scene(&scene) else {
            panic!("{e}: not a dms integrator");
        };
        let counts = s.plan.as_ref().unwrap().layout.counts().to_vec();
        assert_eq!(counts, vec![8, 6, 2], "{e}: α_BSDF 0.5, lights 3:1");
        check(
            &format!("light_weights 3:1, {e}"),
            &plane_scene(lights, &integrator, 16),
            [want; 3],
        );
    }
    let bad = plane_scene(
        lights,
        r#"<integrator type="dms"><string name="light_weights" value="1, 2, 3"/></integrator>"#,
        4,
    );
    let err = ocv_render::scene::load_str(std::path::Path::new("t.xml"), &bad, &Default::default())
        .err()
        .map(|e| e.to_string());
    assert!(
        err.as_deref()
            .is_some_and(|m| m.contains("light_weights has 3 entries")),
        "{err:?}"
    );
    let bad = plane_scene(
        lights,
        r#"<integrator type="dms"><string name="light_weights" value="1, x"/></integrator>"#,
        4,
    );
    let err = ocv_render::scene::load_str(std::path::Path::new("t.xml"), &bad, &Default::default())
        .err()
        .map(|e| e.to_string());
    assert!(
        err.as_deref()
            .is_some_and(|m| m.contains("must be numbers")),
        "{err:?}"
    );
}

#[test]
fn every_estimator_renders_every_scene() {
    use ocv_render::scene::{load_file, LoadOptions};
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut scenes = vec![
        root.join("scenes/builtin/veach-plates.xml"),
        root.join("scenes/builtin/checkers.xml"),
        // With its default, procedural statue.
        root.join("scenes/builtin/buddha.xml"),
        root.join("scenes/builtin/room.xml"),
        root.join("scenes/builtin/cbox.xml"),
        root.join("scenes/crosscheck/materials.xml"),
        root.join("scenes/crosscheck/meshes.xml"),
        root.join("scenes/crosscheck/lights.xml"),
    ];
    let cbox = root.join("../shared/data/scenes/cornell-box/scene.xml");
    if cbox.exists() {
        scenes.push(cbox);
    }
    // Every registered estimator, and light sampling alone.
    let all: Vec<(&str, &str)> = ocv_estimators::ESTIMATORS
        .iter()
        .map(|e| (e.name, "0.5"))
        .chain([("mis", "0")])
        .collect();
    for path in &scenes {
        // On veach-plates' small lights the BSDF alone (`single`, `cs`) is the method's
        // bad case: at 2 spp its image mean varied by about 37% per render (8 seeds), so a
        // factor of 2 was 1.4σ; 16 spp makes it about 4σ.
        let spp = if path.ends_with("veach-plates.xml") {
            16
        } else {
            2
        };
        let mut means = Vec::new();
        for (e, bsdf_weight) in all.iter().copied() {
            let opts = LoadOptions {
                integrator: Some((
                    "dms".into(),
                    vec![
                        ("estimator".into(), e.into()),
                        ("spe".into(), "32".into()),
                        ("bsdf_weight".into(), bsdf_weight.into()),
                    ],
                )),
                spp: Some(spp),
                width: Some(24),
                height: Some(16),
                ..Default::default()
            };
            let scene = load_file(path, &opts)
                .unwrap_or_else(|err| panic!("{}: {e}: {err}", path.display()));
            let (img, st) = render(
                &scene,
                &Integrator::from_scene(&scene).unwrap(),
                2,
                0,
                &|_, _| {},
            )
            .unwrap();
            assert_eq!(st.invalid, 0, "{} {e}", path.display());
            let m = img.mean();
            assert!(
                m.iter().all(|v| v.is_finite() && *v >= 0.0),
                "{} {e}: {m:?}",
                path.display()
            );
            means.push(m[1]);
        }
        let name = path.file_name().unwrap().to_string_lossy();
        println!(
            "{name:18} green means: {}",
            all.iter()
                .zip(&means)
                .map(|((e, w), m)| format!("{e}@bsdf_weight={w} {m:.4}"))
                .collect::<Vec<_>>()
                .join(", ")
        );
        // Tiny renders: every estimator lands within a factor of 2 of balance MIS.
        let mis = means[1];
        assert_eq!(all[1], ("mis", "0.5"));
        for ((e, _), m) in all.iter().zip(&means) {
            assert!(
                *m > 0.5 * mis && *m < 2.0 * mis,
                "{name} {e}: {m} vs mis {mis}"
            );
        }
    }
}

/// `ocv-pixel` completes every estimate with its pixel's slopes after the pixel's
/// samples (the render loop's deferred path): on the rectangle light, where OCV pays,
/// its pixels are less noisy than balance MIS's on the same random numbers, and its
/// image is not MIS's (which the estimate is before the slopes are applied).
#[test]
fn pixel_pooled_ocv_applies_its_slopes_in_the_render_loop() {
    let rect = r#"<shape type="rectangle"><transform name="to_world"><scale x="0.6" y="0.4" z="1"/><rotate x="1" angle="180"/><translate z="1"/></transform>
           <emitter type="area"><rgb name="radiance" value="3"/></emitter></shape>"#;
    let want = 0.5 * rectangle_irradiance(0.6, 0.4, 1.0, 3.0) / PI;
    let (mis, mis_se) = measure(&plane_scene(rect, &dms("mis", 8), 16));
    let (pixel, pixel_se) = measure(&plane_scene(rect, &dms("ocv-pixel", 8), 16));
    let (carry, carry_se) = measure(&plane_scene(rect, &dms("ocv-carry", 8), 16));
    println!(
        "SE of the mean: mis {:.3e}, ocv-carry {:.3e}, ocv-pixel {:.3e}; means {:.6} {:.6} {:.6} (expected {want:.6})",
        mis_se[0], carry_se[0], pixel_se[0], mis[0], carry[0], pixel[0]
    );
    assert!(
        pixel != mis,
        "ocv-pixel rendered balance MIS: slopes not applied"
    );
    assert!(
        pixel_se[0] < 0.8 * mis_se[0],
        "ocv-pixel {:.3e} vs mis {:.3e}",
        pixel_se[0],
        mis_se[0]
    );
}

/// The rectangle light of [`RECT`] and a small bright sphere light beside it.
const RECT_AND_SPHERE: &str = r#"<shape type="rectangle"><transform name="to_world"><scale x="0.6" y="0.4" z="1"/><rotate x="1" angle="180"/><translate z="1"/></transform>
    <emitter type="area"><rgb name="radiance" value="3"/></emitter></shape>
    <shape type="sphere"><point name="center" x="-1" y="1" z="1.5"/><float name="radius" value="0.1"/>
    <emitter type="area"><rgb name="radiance" value="40"/></emitter></shape>"#;

/// The estimators that carry state from one camera sample of a pixel to the next
/// (pools, learned weights, deferred slopes) render the same bits on 1 and 3 threads.
#[test]
fn per_pixel_state_does_not_depend_on_the_thread_count() {
    for e in ["ocv-carry", "ocv-pixel", "mis-adapt", "ocv-adapt"] {
        let xml =
            plane_scene(RECT_AND_SPHERE, &dms(e, 8), 8).replace(r#"value="0.2""#, r#"value="40""#);
        let scene = common::scene(&xml);
        let image = |threads| {
            render(
                &scene,
                &Integrator::from_scene(&scene).unwrap(),
                threads,
                0,
                &|_, _| {},
            )
            .unwrap()
            .0
        };
        let (a, b) = (image(1), image(3));
        assert!(
            a.data
                .iter()
                .zip(&b.data)
                .all(|(x, y)| x.map(f64::to_bits) == y.map(f64::to_bits)),
            "{e}: the image depends on the thread count"
        );
    }
}

/// A pass marked last ([`Pass::last`], `ocv render`'s one pass) renders each pixel with a
/// fresh state of its own (the tile's previous pixel's, cleared): the same image bit for
/// bit as a pass on the plan's per-pixel states, which it never allocates (the other pass
/// leaves its pools filled). A clear that forgot the pool or `ocv-shrink`'s scatter sums
/// was seen to fail here.
#[test]
fn a_last_pass_keeps_no_pixel_state_and_renders_the_same_bits() {
    use ocv_render::integrator::Integrator as I;
    use ocv_render::render::{render_pass, Pass};
    use std::sync::atomic::AtomicBool;
    for (e, spe) in [
        ("ocv-carry", 1),
        ("ocv-carry", 8),
        ("ocv-shrink", 8),
        ("ocv-pixel", 8),
        ("mis-adapt", 8),
        ("ocv-adapt", 8),
    ] {
        let scene = common::scene(&plane_scene(RECT_AND_SPHERE, &dms(e, spe), 8));
        let run = |last: bool| {
            let i = I::from_scene(&scene).unwrap();
            let pass = if last {
                Pass::only(8, 0, false)
            } else {
                Pass::whole(8, 0, false)
            };
            let r = render_pass(&scene, &i, &pass, 2, &|_, _| {}, &AtomicBool::new(false));
            let I::Dms(s) = &i else { panic!("not dms") };
            let pools = s.plan.as_ref().unwrap().pools.as_ref().unwrap();
            (r.unwrap().image, pools.holding(), pools.allocated())
        };
        let ((kept, held, allocated), (released, left, allocated_last)) = (run(false), run(true));
        assert!(
            allocated && !allocated_last,
            "{e} SPE {spe}: per-pixel states allocated"
        );
        let bits = |img: &Image| {
            img.data
                .iter()
                .map(|p| p.map(f64::to_bits))
                .collect::<Vec<_>>()
        };
        assert!(
            bits(&kept) == bits(&released),
            "{e} SPE {spe}: the image changed"
        );
        let pixels = (scene.film.width * scene.film.height) as usize;
        assert!(
            held > pixels / 2,
            "{e} SPE {spe}: {held} of {pixels} pixels kept state"
        );
        assert_eq!(
            left, 0,
            "{e} SPE {spe}: pixels still hold state after the last pass"
        );
    }
}

/// The render loop holds a pixel's state over its samples of a pass
/// ([`Integrator::pixel_memory`], [`Integrator::li_pixel`] with it) instead of letting
/// the integrator lock it per sample (`li_pixel` without it): the same radiance and
/// controls, bit for bit, for every estimator that keeps state per pixel, over two
/// passes (the state carries from the first to the second), on two lights.
#[test]
fn a_held_pixel_state_gives_what_a_locked_one_gives() {
    use ocv_render::sampler::{PixelSampler, SamplerSpec};
    let mut held_any = 0;
    for (e, spe) in [
        ("ocv-carry", 1),
        ("ocv-carry", 4),
        ("ocv-pool", 2),
        ("ocv-shrink", 8),
        ("ocv-pixel", 8),
        ("ocv-adapt", 8),
        ("mis", 4),
    ] {
        let scene = common::scene(&plane_scene(RECT_AND_SPHERE, &dms(e, spe), 8));
        let (locked, held) = (
            Integrator::from_scene(&scene).unwrap(),
            Integrator::from_scene(&scene).unwrap(),
        );
        let d = locked.deferred_controls();
        let spec = SamplerSpec {
            sample_count: 8,
            ..scene.sampler
        };
        let (w, h) = (scene.film.width, scene.film.height);
        for (stream, first) in [(0, 0), (0, 4)] {
            for pixel in (0..u64::from(w * h)).step_by(7) {
                let mut memory = held.pixel_memory(pixel);
                held_any += usize::from(memory.is_some());
                assert_eq!(memory.is_some(), e != "mis", "{e}: pixel memory");
                for s in first..first + 4 {
                    let (x, y) = ((pixel % u64::from(w)) as f64, (pixel / u64::from(w)) as f64);
                    let ray = scene
                        .camera
                        .ray((x + 0.5) / f64::from(w), (y + 0.5) / f64::from(h));
                    let (mut c1, mut c2) = (vec![0.0; d], vec![0.0; d]);
                    let mut s1 = PixelSampler::new(&spec, pixel, s, stream);
                    let mut s2 = PixelSampler::new(&spec, pixel, s, stream);
                    let a = locked.li_pixel(&scene, &ray, &mut s1, &mut [], &mut c1, None);
                    let b = held.li_pixel(
                        &scene,
                        &ray,
                        &mut s2,
                        &mut [],
                        &mut c2,
                        memory.as_deref_mut(),
                    );
                    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                    assert_eq!(
                        bits(&a.to_array()),
                        bits(&b.to_array()),
                        "{e} SPE {spe}: pixel {pixel} sample {s}"
                    );
                    assert_eq!(bits(&c1), bits(&c2), "{e}: controls");
                }
            }
        }
    }
    assert!(held_any > 0);
}

/// Adaptive weights learn where the light comes from: with a light below the plane and a
/// boxed-in light (both contributing nothing), `mis-adapt` moves weight off them (the
/// `alpha_*` AOVs), down towards the defensive floor, and its pixels are less noisy than
/// balance MIS's with the fixed weights.
#[test]
fn adaptive_weights_move_off_lights_that_contribute_nothing() {
    use ocv_render::render::render_with_variance;
    let lights = r#"<shape type="rectangle"><transform name="to_world"><scale x="0.6" y="0.4" z="1"/><rotate x="1" angle="180"/><translate z="1"/></transform>
               <emitter type="area"><rgb name="radiance" value="3"/></emitter></shape>
        <shape type="disk"><transform name="to_world"><scale value="0.5"/><translate z="-1"/></transform>
            <emitter type="area"><rgb name="radiance" value="5"/></emitter></shape>
        <shape type="sphere"><point name="center" x="-2" y="1" z="1"/><float name="radius" value="0.1"/>
            <emitter type="area"><rgb name="radiance" value="50"/></emitter></shape>
        <shape type="cube"><transform name="to_world"><scale value="0.3"/><translate x="-2" y="1" z="1"/></transform></shape>"#;
    let run = |e: &str| {
        let scene = common::scene(&plane_scene(lights, &dms(e, 16), 32));
        let integrator = Integrator::from_scene(&scene).unwrap();
        let r = render_with_variance(&scene, &integrator, 2, 0, &|_, _| {}).unwrap();
        (stats(&r.image), r.aovs)
    };
    let ((mis, mis_se), _) = run("mis");
    let ((ad, ad_se), aovs) = run("mis-adapt");
    let names: Vec<&str> = aovs.iter().map(|(n, _)| n.as_str()).collect();
    let alphas: Vec<f64> = aovs
        .iter()
        .map(|(_, v)| v.iter().sum::<f64>() / v.len() as f64)
        .collect();
    println!(
        "AOVs {names:?}, mean learned α {alphas:?}; SE mis {:.3e} mis-adapt {:.3e}; means {:.6} {:.6}",
        mis_se[0], ad_se[0], mis[0], ad[0]
    );
    assert_eq!(
        names,
        ["alpha_bsdf", "alpha_light0", "alpha_light1", "alpha_light2"]
    );
    // The plan's weights: BSDF 0.5, each light 1/6; the two dark lights lose weight.
    let dark = alphas[1..].iter().filter(|a| **a < 0.12).count();
    assert!(dark >= 2, "{alphas:?}");
    assert!(ad_se[0] < 0.9 * mis_se[0], "{} vs {}", ad_se[0], mis_se[0]);
}

const RECT: &str = r#"<shape type="rectangle"><transform name="to_world"><scale x="0.6" y="0.4" z="1"/><rotate x="1" angle="180"/><translate z="1"/></transform>
    <emitter type="area"><rgb name="radiance" value="3"/></emitter></shape>"#;

/// With one sample per component the sample counts cannot move, so the adaptive
/// estimators learn nothing there: they keep no weight learner (its work would only cost
/// time) and render the fixed-weight image bit for bit; with room to move they learn.
#[test]
fn adaptive_weights_learn_only_where_the_counts_can_move() {
    use ocv_render::integrator::Integrator as I;
    // One light: two components (BSDF, light).
    let xml = |integrator: &str| plane_scene(RECT, integrator, 4);
    for (fixed, adaptive) in [("mis", "mis-adapt"), ("ocv-carry", "ocv-adapt")] {
        for spe in [2, 8] {
            let scene = common::scene(&xml(&dms(adaptive, spe)));
            let i = I::from_scene(&scene).unwrap();
            let I::Dms(s) = &i else { panic!("not dms") };
            let plan = s.plan.as_ref().unwrap();
            let learners = plan.pools.as_ref().map_or(0, |p| p.learners());
            assert_eq!(
                learners > 0,
                spe > 2,
                "{adaptive} at SPE {spe}: {learners} learners"
            );
            if spe == 2 {
                let a = render(&scene, &i, 1, 0, &|_, _| {}).unwrap().0;
                let fs = common::scene(&xml(&dms(fixed, spe)));
                let fi = I::from_scene(&fs).unwrap();
                let b = render(&fs, &fi, 1, 0, &|_, _| {}).unwrap().0;
                assert_eq!(a.data, b.data, "{adaptive} vs {fixed} at SPE {spe}");
            }
        }
    }
}
