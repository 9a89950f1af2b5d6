//! Stage 3 of loading: resolved nodes → scene objects. This module only orchestrates:
//! every plugin reads its own parameters (`from_props` in its file), found through its
//! kind's registry — [`crate::shape::SHAPES`], [`crate::bsdf::Bsdf`] (`bsdfs!`),
//! [`crate::texture::TEXTURES`], [`crate::emitter::TOP_EMITTERS`], and
//! [`crate::integrator::Integrator`] (`integrators!`), which the scene keeps as a
//! description and builds per render. Every property a plugin does not read is an error.

use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

use super::props::{transform_of, Props};
use super::resolve::{resolve, Params};
use super::source::{SceneError, SceneResult};
use super::xml::{parse_file, parse_str, Node};
use super::{Scene, ShapeInfo, EMITTERS_FIRST};
use crate::accel::ObvhsBvh;
use crate::bsdf::{Bsdf, Diffuse, BSDF_TYPES};
use crate::camera::{FovAxis, Perspective};
use crate::emitter::{emitter_types, AreaLight, Emitter, TOP_EMITTERS};
use crate::film::{FilmSpec, Filter};
use crate::integrator::{synthetic_node, Integrator};
use crate::math::{Color, Transform};
use crate::sampler::{SamplerKind, SamplerSpec};
use crate::shape::{shape_types, Geometry, ShapeCommon, SHAPES};
use crate::texture::{texture_types, Texture, TEXTURES};

/// The largest coordinate a shape may reach (the BVH works in f32; its costs overflow
/// near 1e19).
pub const MAX_COORDINATE: f64 = 1e15;

/// What the command line adds to or overrides in a scene.
#[derive(Debug, Clone, Default)]
pub struct LoadOptions {
    /// `-D name=value`.
    pub params: Params,
    /// A parameter of `params` that no `$name` uses is an error (the command line sets
    /// it: a `-D` there is most likely misspelt); programs that pass one set of
    /// parameters to several scenes leave it off.
    pub strict_params: bool,
    /// `--integrator TYPE` with `--param name=value`: replaces the scene's integrator.
    pub integrator: Option<(String, Vec<(String, String)>)>,
    /// `--spp`.
    pub spp: Option<u32>,
    /// `--width`.
    pub width: Option<u32>,
    /// `--height`.
    pub height: Option<u32>,
    /// `--seed`.
    pub seed: Option<u64>,
    /// `--rfilter`: replaces the film's reconstruction filter.
    pub filter: Option<Filter>,
    /// `--accel`: the ray-intersection backend.
    pub accel: AccelKind,
    /// `--limit`: what the scene may make ocv read and allocate.
    pub limits: super::limits::Limits,
}

/// Ray-intersection backends.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum AccelKind {
    /// The pure-Rust obvhs CWBVH (default).
    #[default]
    Obvhs,
    /// Intel Embree 3 (cargo feature `embree`).
    Embree,
}

/// Loads a scene file.
pub fn load_file(path: &Path, opts: &LoadOptions) -> SceneResult<Scene> {
    super::limits::scoped(opts.limits, || {
        let root = parse_file(path).map_err(|e| match (&e.loc, &e.hint) {
            (None, None) => {
                e.hint("check the path; a relative path is relative to the current directory")
            }
            _ => e,
        })?;
        build(path, root, opts)
    })
}

/// Loads a scene from text (`path` names it in messages and anchors relative paths).
pub fn load_str(path: &Path, text: &str, opts: &LoadOptions) -> SceneResult<Scene> {
    super::limits::scoped(opts.limits, || {
        let root = parse_str(path, text.to_string())?;
        build(path, root, opts)
    })
}

fn build(path: &Path, root: Node, opts: &LoadOptions) -> SceneResult<Scene> {
    let root = resolve(root, &opts.params, opts.strict_params)?;
    let content_hash = super::content::hash_tree(&root);
    let inputs = super::content::input_files(&root);
    let mut ids = HashMap::new();
    collect_ids(&root, &mut ids);
    let mut l = Loader {
        ids,
        bsdf_by_id: HashMap::new(),
        shared_bsdfs: HashMap::new(),
        shared_textures: HashMap::new(),
        building: Vec::new(),
        material_nodes: 0,
        bsdfs: Vec::new(),
        geometry: Vec::new(),
        shapes: Vec::new(),
        emitters: Vec::new(),
        environment: None,
    };
    let (mut sensor, mut integrator) = (None, None);
    for child in &root.children {
        match child.tag.as_str() {
            "shape" => l.shape(child)?,
            "sensor" => {
                if sensor.replace(child).is_some() {
                    return Err(SceneError::at(&child.loc, "a second <sensor>")
                        .hint("ocv renders one sensor per scene; remove the others"));
                }
            }
            "integrator" => {
                if integrator.replace(child).is_some() {
                    return Err(SceneError::at(&child.loc, "a second <integrator>"));
                }
            }
            "emitter" => l.top_emitter(child)?,
            // Referenced by id and instantiated where used; check the type now.
            "bsdf" => {
                if child.attr("id").is_none() {
                    l.bsdf(child)?;
                } else {
                    known_type(child, BSDF_TYPES)?;
                }
            }
            "texture" => {
                known_type(child, &texture_types())?;
            }
            // Referenced by id from the sensor (Mitsuba's `<ref id="..."/>` in a sensor).
            "sampler" | "film" if child.attr("id").is_some() => {}
            "sampler" | "film" => {
                return Err(SceneError::at(
                    &child.loc,
                    format!("a top-level <{}> without an id is not used", child.tag),
                )
                .hint("move it into the <sensor>, or give it an id and put <ref id=\"...\"/> in the sensor"))
            }
            "medium" => return Err(media_unsupported(&child.loc)),
            other => return Err(SceneError::at(
                &child.loc,
                format!("unsupported element <{other}> in <scene>"),
            )
            .hint(
                "supported: shape, bsdf, texture, emitter, sensor, integrator, default, include",
            )),
        }
    }
    let (camera, film, mut sampler) = match sensor {
        Some(s) => sensor_of(s, opts, &l)?,
        None => default_sensor(opts),
    };
    if let Some(seed) = opts.seed {
        sampler.seed = seed;
    }
    let mut film = film;
    if let Some(f) = opts.filter {
        film.filter = f;
    }
    film.check_size().map_err(|m| {
        let at = sensor.map_or(&root.loc, |s| &s.loc);
        SceneError::at(at, m).hint("lower the film's width and height (or --width, --height)")
    })?;
    let integrator_node = match &opts.integrator {
        Some((kind, params)) => Some(synthetic_node(&root.loc, kind, params)),
        None => integrator.cloned(),
    };
    let build_start = std::time::Instant::now();
    let accel: Box<dyn crate::accel::Intersector> = match opts.accel {
        AccelKind::Obvhs => Box::new(ObvhsBvh::build(&l.geometry)),
        #[cfg(feature = "embree")]
        AccelKind::Embree => Box::new(crate::accel_embree::EmbreeBvh::build(&l.geometry)),
        #[cfg(not(feature = "embree"))]
        AccelKind::Embree => {
            return Err(SceneError::new("this ocv was built without Embree").hint(
                "install libembree-dev and rebuild with `cargo build --release --features embree`",
            ))
        }
    };
    let emits = |s: usize| l.shapes[s].emitter.is_some();
    let emitting: usize = (0..l.geometry.len())
        .filter(|&s| emits(s))
        .map(|s| l.geometry[s].primitive_count())
        .sum();
    let emitter_accel =
        (emitting <= EMITTERS_FIRST).then(|| ObvhsBvh::build_selected(&l.geometry, &emits));
    let scene = Scene {
        path: path.to_path_buf(),
        geometry: l.geometry,
        shapes: l.shapes,
        bsdfs: l.bsdfs,
        emitters: l.emitters,
        environment: l.environment,
        camera,
        film,
        sampler,
        integrator_node,
        root_loc: root.loc.clone(),
        accel,
        emitter_accel,
        accel_build_seconds: build_start.elapsed().as_secs_f64(),
        content_hash,
        inputs,
    };
    // The integrator is built per render; check its description now, so a bad parameter
    // is reported at load time with its location.
    Integrator::from_scene(&scene)?;
    Ok(scene)
}

fn collect_ids<'a>(n: &'a Node, ids: &mut HashMap<String, &'a Node>) {
    if n.tag != "ref" {
        if let Some(id) = n.attr("id") {
            ids.insert(id.value.clone(), n);
        }
    }
    for c in &n.children {
        collect_ids(c, ids);
    }
}

fn known_type<'a>(n: &'a Node, types: &[&str]) -> SceneResult<&'a str> {
    let t = n.required("type")?;
    if types.contains(&t.value.as_str()) {
        Ok(&t.value)
    } else {
        Err(
            SceneError::at(&t.loc, format!("unknown {} type \"{}\"", n.tag, t.value))
                .hint(format!("supported {} types: {}", n.tag, types.join(", "))),
        )
    }
}

/// The state of one load: what plugins' `from_props` use to read nested objects
/// (textures, BSDFs) and to follow `<ref>`s.
pub struct Loader<'a> {
    ids: HashMap<String, &'a Node>,
    bsdf_by_id: HashMap<String, usize>,
    /// BSDFs and textures with an id, made once and shared by every `<ref>` to them, with
    /// the number of nodes each expands to.
    shared_bsdfs: HashMap<String, (Arc<Bsdf>, u64)>,
    shared_textures: HashMap<String, (Texture, u64)>,
    /// The ids being made (outermost first): a `<ref>` back into them is a cycle.
    building: Vec<&'a str>,
    /// Nodes of the material being made, each `<ref>` counting its target's whole tree.
    material_nodes: u64,
    bsdfs: Vec<Bsdf>,
    geometry: Vec<Geometry>,
    shapes: Vec<ShapeInfo>,
    emitters: Vec<Emitter>,
    environment: Option<usize>,
}

impl<'a> Loader<'a> {
    /// The node a `<ref>` points at (ids were checked by the resolver), with the tag it must have.
    fn deref(&self, n: &'a Node, tag: &str) -> SceneResult<&'a Node> {
        if n.tag != "ref" {
            return Ok(n);
        }
        let id = n.required("id")?;
        let target = self.ids.get(&id.value).copied().ok_or_else(|| {
            SceneError::at(&id.loc, format!("<ref> to unknown id \"{}\"", id.value))
        })?;
        if target.tag != tag {
            return Err(SceneError::at(
                &id.loc,
                format!(
                    "\"{}\" is a <{}>, but a <{tag}> is expected here",
                    id.value, target.tag
                ),
            ));
        }
        Ok(target)
    }

    fn shape(&mut self, n: &'a Node) -> SceneResult<()> {
        let kind = known_type(n, &shape_types())?;
        let (kind, make) = SHAPES
            .iter()
            .find(|(name, _)| *name == kind)
            .copied()
            .ok_or_else(|| SceneError::at(&n.loc, format!("unsupported shape \"{kind}\"")))?;
        let mut p = Props::new(n)?;
        let to_world = p.transform("to_world")?;
        let flip = p.bool("flip_normals", false)?;
        let common = ShapeCommon { to_world, flip };
        let geometry = make(&mut p, &common)?;
        if !(geometry.area() > 0.0 && geometry.area().is_finite()) {
            return Err(SceneError::at(
                &n.loc,
                format!("the {kind} shape has zero or non-finite area"),
            )
            .hint("check its to_world transform and its file"));
        }
        // The BVH works in f32: its surface-area costs overflow above ~1e18, and a
        // coordinate beyond f32's range is infinite there (obvhs then panicked).
        let reach = (0..geometry.primitive_count())
            .map(|i| {
                let (lo, hi) = geometry.bounds(i);
                lo.map(f64::abs)
                    .max_component()
                    .max(hi.map(f64::abs).max_component())
            })
            .fold(0.0, f64::max);
        if reach > MAX_COORDINATE {
            return Err(SceneError::at(
                &n.loc,
                format!(
                    "the {kind} shape reaches coordinate {reach:e}, beyond the {MAX_COORDINATE:e} ocv can trace"
                ),
            )
            .hint("scale the scene down (its units are arbitrary), or check its to_world transform"));
        }
        let mut bsdf = None;
        let mut emitter = None;
        for obj in p.objects(&["bsdf", "emitter"]) {
            let target = self.deref(
                obj,
                if obj.tag == "ref" {
                    self.ids
                        .get(&obj.required("id")?.value)
                        .map_or("bsdf", |t| t.tag.as_str())
                } else {
                    &obj.tag
                },
            )?;
            match target.tag.as_str() {
                "bsdf" => {
                    if bsdf.is_some() {
                        return Err(SceneError::at(&obj.loc, "a shape can have only one BSDF"));
                    }
                    bsdf = Some(self.bsdf(target)?);
                }
                "emitter" => {
                    if emitter.is_some() {
                        return Err(SceneError::at(
                            &obj.loc,
                            "a shape can have only one emitter",
                        ));
                    }
                    emitter = Some(target);
                }
                "medium" => return Err(media_unsupported(&obj.loc)),
                other => {
                    return Err(SceneError::at(
                        &obj.loc,
                        format!("a shape cannot hold a <{other}>"),
                    ))
                }
            }
        }
        p.finish()?;
        // Mitsuba 3: a shape without a BSDF is diffuse with reflectance 0.5, unless it
        // carries an area emitter, which then reflects nothing.
        let bsdf = match bsdf {
            Some(b) => b,
            None => {
                let albedo = if emitter.is_some() { 0.0 } else { 0.5 };
                self.bsdfs.push(Bsdf::Diffuse(Diffuse {
                    reflectance: Texture::Constant(Color::splat(albedo)),
                }));
                self.bsdfs.len() - 1
            }
        };
        let shape_index = self.geometry.len();
        let emitter = match emitter {
            Some(e) => {
                let t = known_type(e, &emitter_types())?;
                if t != "area" {
                    return Err(SceneError::at(
                        &e.loc,
                        format!("a shape can only hold an \"area\" emitter, not \"{t}\""),
                    ));
                }
                let mut ep = Props::new(e)?;
                let light = AreaLight::from_props(&mut ep, shape_index)?;
                ep.finish()?;
                self.emitters.push(Emitter::Area(light));
                Some(self.emitters.len() - 1)
            }
            None => None,
        };
        self.geometry.push(geometry);
        self.shapes.push(ShapeInfo {
            kind,
            id: n.attr("id").map(|a| a.value.clone()),
            bsdf,
            emitter,
        });
        Ok(())
    }

    fn bsdf(&mut self, n: &'a Node) -> SceneResult<usize> {
        let n = self.deref(n, "bsdf")?;
        let id = n.attr("id").map(|a| a.value.clone());
        if let Some(i) = id.as_ref().and_then(|id| self.bsdf_by_id.get(id)) {
            return Ok(*i);
        }
        let b = self.nested_bsdf(n)?;
        self.bsdfs.push(Arc::unwrap_or_clone(b));
        let i = self.bsdfs.len() - 1;
        if let Some(id) = id {
            self.bsdf_by_id.insert(id, i);
        }
        Ok(i)
    }

    /// A BSDF element (or a `<ref>` to one), e.g. nested in another BSDF; one with an id
    /// is made once and shared.
    pub fn nested_bsdf(&mut self, n: &'a Node) -> SceneResult<Arc<Bsdf>> {
        self.start_material();
        let target = self.deref(n, "bsdf")?;
        let id = target.attr("id").map(|a| a.value.as_str());
        if let Some((b, nodes)) = id.and_then(|id| self.shared_bsdfs.get(id)).cloned() {
            self.count_nodes(n, nodes)?;
            return Ok(b);
        }
        let start = self.begin(n, target)?;
        let kind = known_type(target, BSDF_TYPES)?;
        let mut p = Props::new(target)?;
        let b =
            Bsdf::from_props(kind, self, &mut p)?.map_or_else(|| unreachable_type(target), Ok)?;
        p.finish()?;
        let b = Arc::new(b);
        let nodes = self.end(start);
        if let Some(id) = id {
            self.shared_bsdfs.insert(id.to_string(), (b.clone(), nodes));
        }
        Ok(b)
    }

    /// Before making `target` (reached through `at`, itself or a `<ref>`): refuses a
    /// cycle and a material over the node limit; returns the node count so far.
    fn begin(&mut self, at: &'a Node, target: &'a Node) -> SceneResult<u64> {
        if let Some(id) = target.attr("id") {
            if let Some(i) = self.building.iter().position(|b| *b == id.value) {
                let mut chain = self.building[i..].to_vec();
                chain.push(&id.value);
                return Err(SceneError::at(
                    &at.loc,
                    format!("\"{}\" contains itself: {}", id.value, chain.join(" → ")),
                )
                .hint("a BSDF or texture cannot reference itself, directly or through others"));
            }
        }
        let start = self.material_nodes;
        self.count_nodes(at, 1)?;
        self.building
            .push(target.attr("id").map_or("", |a| a.value.as_str()));
        Ok(start)
    }

    /// A new material's count starts at zero (a nested node adds to its outer one's).
    fn start_material(&mut self) {
        if self.building.is_empty() {
            self.material_nodes = 0;
        }
    }

    /// After making what [`Self::begin`] began: the nodes it expands to.
    fn end(&mut self, start: u64) -> u64 {
        self.building.pop();
        self.material_nodes - start
    }

    /// Adds `nodes` to the material being made, refusing one over the limit.
    fn count_nodes(&mut self, at: &Node, nodes: u64) -> SceneResult<()> {
        self.material_nodes = self.material_nodes.saturating_add(nodes);
        super::limits::check("material-nodes", self.material_nodes).map_err(|e| {
            SceneError::at(
                &at.loc,
                format!(
                    "this material expands to more BSDFs and textures than allowed ({e}); \
                     each <ref> counts its target's whole tree, and evaluating the material \
                     costs as much per ray"
                ),
            )
            .hint(e.hint())
        })
    }

    /// A colour-valued parameter that may also be a texture (nested or by `<ref name>`).
    pub fn texture(
        &mut self,
        p: &mut Props<'a>,
        name: &str,
        default: Color,
    ) -> SceneResult<Texture> {
        let Some(n) = p.get(name) else {
            return Ok(Texture::Constant(default));
        };
        match n.tag.as_str() {
            "texture" | "ref" => self.texture_node(n),
            _ => Ok(Texture::Constant(super::props::color_of(
                n,
                name,
                crate::spectrum::Use::Reflectance,
            )?)),
        }
    }

    /// A `<texture>` element (or a `<ref>` to one); one with an id is made once and
    /// shared.
    pub fn texture_node(&mut self, n: &'a Node) -> SceneResult<Texture> {
        self.start_material();
        let t = self.deref(n, "texture")?;
        let id = t.attr("id").map(|a| a.value.as_str());
        if let Some((tex, nodes)) = id.and_then(|id| self.shared_textures.get(id)).cloned() {
            self.count_nodes(n, nodes)?;
            return Ok(tex);
        }
        let start = self.begin(n, t)?;
        let kind = known_type(t, &texture_types())?;
        let mut tp = Props::new(t)?;
        let tex = match TEXTURES.iter().find(|(name, _)| *name == kind) {
            Some((_, make)) => make(&mut tp)?,
            None => unreachable_type(t)?,
        };
        tp.finish()?;
        let nodes = self.end(start);
        if let Some(id) = id {
            self.shared_textures
                .insert(id.to_string(), (tex.clone(), nodes));
        }
        Ok(tex)
    }

    fn top_emitter(&mut self, n: &'a Node) -> SceneResult<()> {
        let kind = known_type(n, &emitter_types())?;
        // An area emitter with an id is instantiated by the shapes that reference it
        // (Mitsuba 3's `<ref id="..."/>` inside a shape).
        if kind == "area" && n.attr("id").is_some() {
            return Ok(());
        }
        let mut p = Props::new(n)?;
        let e = match TOP_EMITTERS.iter().find(|(name, _)| *name == kind) {
            Some((_, make)) => make(self, &mut p)?,
            None => {
                return Err(
                    SceneError::at(&n.loc, "an area emitter must be nested in a <shape>")
                        .hint("move it inside the shape that emits, or give it an id and reference it from the shape with <ref id=\"...\"/>"),
                );
            }
        };
        if e.is_environment() {
            if self.environment.is_some() {
                return Err(SceneError::at(&n.loc, "a second environment emitter")
                    .hint("a scene can have one environment"));
            }
            self.environment = Some(self.emitters.len());
        }
        p.finish()?;
        self.emitters.push(e);
        Ok(())
    }
}

fn unreachable_type<T>(n: &Node) -> SceneResult<T> {
    Err(SceneError::at(
        &n.loc,
        format!("unsupported <{}> type", n.tag),
    ))
}

fn default_sensor(opts: &LoadOptions) -> (Perspective, FilmSpec, SamplerSpec) {
    let (w, h) = (opts.width.unwrap_or(768), opts.height.unwrap_or(576));
    (
        Perspective::new(
            Transform::IDENTITY,
            39.3077,
            FovAxis::X,
            w,
            h,
            0.01,
            10000.0,
        ),
        FilmSpec {
            width: w,
            height: h,
            filter: Filter::Gaussian { stddev: 0.5 },
        },
        SamplerSpec {
            kind: SamplerKind::Independent,
            sample_count: opts.spp.unwrap_or(4),
            seed: 0,
            jitter: true,
        },
    )
}

/// The field of view as Mitsuba 3's `parse_fov` reads it: `fov` along `fov_axis`, or else
/// a `focal_length` ("50mm" by default) of a 36 × 24 mm film, along the diagonal.
fn fov_of(p: &mut Props<'_>) -> SceneResult<(f64, FovAxis)> {
    let n = p.node();
    if p.has("fov") && p.has("focal_length") {
        return Err(SceneError::at(
            &n.loc,
            "give either a field of view (\"fov\") or a focal length (\"focal_length\"), not both",
        ));
    }
    if !p.has("fov") {
        let (f, loc) = match p.string("focal_length")? {
            Some((s, fnode)) => (
                s,
                fnode.attr("value").map_or(&fnode.loc, |a| &a.loc).clone(),
            ),
            None => ("50mm".to_string(), n.loc.clone()),
        };
        let mm: f64 = f
            .strip_suffix("mm")
            .unwrap_or(&f)
            .trim()
            .parse()
            .ok()
            .filter(|v: &f64| *v > 0.0 && v.is_finite())
            .ok_or_else(|| {
                SceneError::at(&loc, format!("cannot read the focal length \"{f}\""))
                    .hint("write it as <x>mm, e.g. <string name=\"focal_length\" value=\"35mm\"/>")
            })?;
        let fov = 2.0
            * ((36.0f64 * 36.0 + 24.0 * 24.0).sqrt() / (2.0 * mm))
                .atan()
                .to_degrees();
        return Ok((fov, FovAxis::Diagonal));
    }
    let fov = p.float_required("fov")?;
    let axis = match p.choice(
        "fov_axis",
        "x",
        &["x", "y", "diagonal", "smaller", "larger"],
    )? {
        "y" => FovAxis::Y,
        "diagonal" => FovAxis::Diagonal,
        "smaller" => FovAxis::Smaller,
        "larger" => FovAxis::Larger,
        _ => FovAxis::X,
    };
    Ok((fov, axis))
}

fn sensor_of<'a>(
    n: &'a Node,
    opts: &LoadOptions,
    l: &Loader<'a>,
) -> SceneResult<(Perspective, FilmSpec, SamplerSpec)> {
    let t = n.required("type")?;
    if t.value != "perspective" {
        return Err(
            SceneError::at(&t.loc, format!("unknown sensor type \"{}\"", t.value))
                .hint("supported sensor types: perspective"),
        );
    }
    let mut p = Props::new(n)?;
    let (fov, axis) = fov_of(&mut p)?;
    if !(fov > 0.0 && fov < 180.0) {
        return Err(SceneError::at(
            &n.loc,
            format!("fov must be in (0, 180) degrees, got {fov}"),
        ));
    }
    let to_world = match p.get("to_world") {
        Some(tn) if tn.tag == "transform" => transform_of(tn)?,
        Some(tn) => return Err(SceneError::at(&tn.loc, "to_world must be a <transform>")),
        None => Transform::IDENTITY,
    };
    // Mitsuba 3's projective cameras all read it; a pinhole is in focus at every depth.
    let focus = p.float("focus_distance", 1.0)?;
    if !(focus > 0.0 && focus.is_finite()) {
        return Err(SceneError::at(
            &n.loc,
            format!("focus_distance must be a positive distance, got {focus}"),
        ));
    }
    let near = p.float("near_clip", 0.01)?;
    let far = p.float("far_clip", 10000.0)?;
    if !(near > 0.0 && far > near) {
        return Err(SceneError::at(
            &n.loc,
            format!("clip planes must satisfy 0 < near_clip < far_clip, got {near} and {far}"),
        ));
    }
    let mut film = FilmSpec {
        width: 768,
        height: 576,
        filter: Filter::Gaussian { stddev: 0.5 },
    };
    let mut sampler = SamplerSpec {
        kind: SamplerKind::Independent,
        sample_count: 4,
        seed: 0,
        jitter: true,
    };
    let (mut seen_film, mut seen_sampler) = (None, None);
    for obj in p.objects(&["film", "sampler"]) {
        // A film or sampler declared at the top level with an id and referenced here.
        let obj = match obj.tag.as_str() {
            "ref" => {
                let id = &obj.required("id")?.value;
                let tag = l.ids.get(id).map_or("sampler", |t| t.tag.as_str());
                l.deref(obj, if tag == "film" { "film" } else { "sampler" })?
            }
            _ => obj,
        };
        let first = match obj.tag.as_str() {
            "film" => seen_film.replace(obj),
            _ => seen_sampler.replace(obj),
        };
        if let Some(first) = first {
            return Err(
                SceneError::at(&obj.loc, format!("a second <{}> in the sensor", obj.tag)).hint(
                    format!(
                        "a sensor has one {0}; the first is at {1}; remove one",
                        obj.tag,
                        first.loc.position()
                    ),
                ),
            );
        }
        match obj.tag.as_str() {
            "film" => film = FilmSpec::from_node(obj)?,
            "sampler" => sampler = SamplerSpec::from_node(obj)?,
            _ => {
                return Err(SceneError::at(
                    &obj.loc,
                    format!("a sensor cannot hold <{}>", obj.tag),
                ))
            }
        }
    }
    p.finish()?;
    if let Some(w) = opts.width {
        film.width = w;
    }
    if let Some(h) = opts.height {
        film.height = h;
    }
    if let Some(s) = opts.spp {
        sampler.sample_count = s;
    }
    let camera = Perspective::new(to_world, fov, axis, film.width, film.height, near, far);
    Ok((camera, film, sampler))
}

/// The error for a `<medium>`: `ocv` renders surfaces only.
pub(super) fn media_unsupported(at: &super::source::Loc) -> SceneError {
    SceneError::at(at, "participating media (<medium>) are not supported")
        .hint("ocv renders surfaces only (its volpath is Mitsuba's volpath without media); remove the medium and its references")
}
