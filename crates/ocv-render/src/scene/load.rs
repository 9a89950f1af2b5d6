//! Stage 3 of loading: resolved nodes → scene objects.
//!
//! Registries (one line per plugin) live in the `match`es of `shape`, `bsdf`, `texture`,
//! `emitter` and `integrator`. Every property a plugin does not read is an error.

use std::collections::HashMap;
use std::path::Path;

use super::props::{transform_of, Props};
use super::resolve::{resolve, Params};
use super::source::{SceneError, SceneResult};
use super::xml::{parse_file, parse_str, Node};
use super::{Scene, ShapeInfo};
use crate::accel::ObvhsBvh;
use crate::bitmap::{Bitmap, FilterType, WrapMode};
use crate::bsdf::{Bsdf, Diffuse, BSDF_TYPES};
use crate::camera::{FovAxis, Perspective};
use crate::emitter::{AreaLight, ConstantLight, Emitter, PointLight};
use crate::film::{FilmSpec, Filter};
use crate::integrator::{synthetic_node, Integrator};
use crate::math::{Color, Transform, Vec3};
use crate::sampler::{SamplerKind, SamplerSpec};
use crate::shape::mesh::{Mesh, MeshData};
use crate::shape::{obj, ply, primitives, Disk, Geometry, Sphere};
use crate::texture::Texture;

/// What the command line adds to or overrides in a scene.
#[derive(Debug, Clone, Default)]
pub struct LoadOptions {
    /// `-D name=value`.
    pub params: Params,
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
    let root = parse_file(path)?;
    build(path, root, opts)
}

/// Loads a scene from text (`path` names it in messages and anchors relative paths).
pub fn load_str(path: &Path, text: &str, opts: &LoadOptions) -> SceneResult<Scene> {
    let root = parse_str(path, text.to_string())?;
    build(path, root, opts)
}

fn build(path: &Path, root: Node, opts: &LoadOptions) -> SceneResult<Scene> {
    let root = resolve(root, &opts.params)?;
    let content_hash = super::content::hash_tree(&root);
    let mut ids = HashMap::new();
    collect_ids(&root, &mut ids);
    let mut l = Loader {
        ids,
        bsdf_by_id: HashMap::new(),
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
                known_type(child, TEXTURE_TYPES)?;
            }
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
        Some(s) => sensor_of(s, opts)?,
        None => default_sensor(opts),
    };
    if let Some(seed) = opts.seed {
        sampler.seed = seed;
    }
    let mut film = film;
    if let Some(f) = opts.filter {
        film.filter = f;
    }
    let integrator_node = match &opts.integrator {
        Some((kind, params)) => Some(synthetic_node(&root.loc, kind, params)),
        None => integrator.cloned(),
    };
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
        content_hash,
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

const SHAPE_TYPES: &[&str] = &["obj", "ply", "rectangle", "cube", "sphere", "disk"];
const TEXTURE_TYPES: &[&str] = &["checkerboard", "bitmap"];
const EMITTER_TYPES: &[&str] = &["area", "point", "constant"];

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
        let kind = known_type(n, SHAPE_TYPES)?;
        let mut p = Props::new(n)?;
        let to_world = p.transform("to_world")?;
        let flip = p.bool("flip_normals", false)?;
        let geometry = match kind {
            "obj" | "ply" => {
                let face_normals = p.bool("face_normals", false)?;
                let flip_tex = p.bool("flip_tex_coords", kind == "obj")?;
                let (file, fnode) = p.string("filename")?.ok_or_else(|| {
                    SceneError::at(
                        &n.loc,
                        format!("a {kind} shape needs a \"filename\" string"),
                    )
                })?;
                let data = read_mesh(kind, &file, fnode, flip_tex)?;
                Geometry::Mesh(Mesh::new(data, &to_world, flip, face_normals))
            }
            "rectangle" => {
                Geometry::Mesh(Mesh::new(primitives::rectangle(), &to_world, flip, true))
            }
            "cube" => Geometry::Mesh(Mesh::new(primitives::cube(), &to_world, flip, true)),
            "sphere" => {
                let center = p.vec3("center", Vec3::ZERO)?;
                let radius = p.float("radius", 1.0)?;
                if radius <= 0.0 {
                    return Err(SceneError::at(
                        &n.loc,
                        format!("sphere radius must be > 0, got {radius}"),
                    ));
                }
                // Mitsuba: to_world applies to the unit sphere placed by center/radius.
                let c = to_world.point(center);
                let scale = to_world.vector(Vec3::new(1.0, 0.0, 0.0)).length();
                let mut m = to_world.m;
                for row in m.iter_mut().take(3) {
                    for v in row.iter_mut().take(3) {
                        *v /= scale;
                    }
                    row[3] = 0.0;
                }
                Geometry::Sphere(Sphere {
                    center: c,
                    radius: radius * scale,
                    flip,
                    orientation: Transform::from_matrix(m).unwrap_or(Transform::IDENTITY),
                })
            }
            "disk" => Geometry::Disk(Disk::new(to_world, flip)),
            _ => unreachable_type(n)?,
        };
        if !(geometry.area() > 0.0 && geometry.area().is_finite()) {
            return Err(SceneError::at(
                &n.loc,
                format!("the {kind} shape has zero or non-finite area"),
            )
            .hint("check its to_world transform and its file"));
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
                let t = known_type(e, EMITTER_TYPES)?;
                if t != "area" {
                    return Err(SceneError::at(
                        &e.loc,
                        format!("a shape can only hold an \"area\" emitter, not \"{t}\""),
                    ));
                }
                let mut ep = Props::new(e)?;
                let radiance = ep.color_opt("radiance")?.ok_or_else(|| {
                    SceneError::at(&e.loc, "an area emitter needs a \"radiance\"")
                })?;
                ep.finish()?;
                self.emitters.push(Emitter::Area(AreaLight {
                    shape: shape_index,
                    radiance,
                }));
                Some(self.emitters.len() - 1)
            }
            None => None,
        };
        self.geometry.push(geometry);
        self.shapes.push(ShapeInfo {
            kind: static_name(SHAPE_TYPES, kind),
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
        self.bsdfs.push(b);
        let i = self.bsdfs.len() - 1;
        if let Some(id) = id {
            self.bsdf_by_id.insert(id, i);
        }
        Ok(i)
    }

    /// A BSDF element (or a `<ref>` to one) made anew, e.g. nested in another BSDF.
    pub fn nested_bsdf(&mut self, n: &'a Node) -> SceneResult<Bsdf> {
        let n = self.deref(n, "bsdf")?;
        let kind = known_type(n, BSDF_TYPES)?;
        let mut p = Props::new(n)?;
        let b = Bsdf::from_props(kind, self, &mut p)?.map_or_else(|| unreachable_type(n), Ok)?;
        p.finish()?;
        Ok(b)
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
            "texture" | "ref" => {
                let t = self.deref(n, "texture")?;
                let kind = known_type(t, TEXTURE_TYPES)?;
                let mut tp = Props::new(t)?;
                let tex = match kind {
                    "checkerboard" => Texture::Checkerboard {
                        color0: tp.color("color0", Color::splat(0.4))?,
                        color1: tp.color("color1", Color::splat(0.2))?,
                        to_uv: Box::new(tp.transform("to_uv")?),
                    },
                    "bitmap" => {
                        let (file, fnode) = tp.string("filename")?.ok_or_else(|| {
                            SceneError::at(&t.loc, "a bitmap texture needs a \"filename\" string")
                        })?;
                        let filter =
                            match tp.choice("filter_type", "bilinear", &["bilinear", "nearest"])? {
                                "nearest" => FilterType::Nearest,
                                _ => FilterType::Bilinear,
                            };
                        let wrap = match tp.choice(
                            "wrap_mode",
                            "repeat",
                            &["repeat", "mirror", "clamp"],
                        )? {
                            "mirror" => WrapMode::Mirror,
                            "clamp" => WrapMode::Clamp,
                            _ => WrapMode::Repeat,
                        };
                        let raw = tp.bool("raw", false)?;
                        let to_uv = tp.transform("to_uv")?;
                        let path = fnode.loc.dir().join(&file);
                        let loc = fnode.attr("value").map_or(&fnode.loc, |a| &a.loc);
                        let (w, h, data) = Bitmap::read(&path, raw).map_err(|e| SceneError::at(loc, e).hint("image paths are relative to the scene file; PNG and EXR are supported"))?;
                        if w == 0 || h == 0 {
                            return Err(SceneError::at(
                                loc,
                                format!("{} is empty", path.display()),
                            ));
                        }
                        Texture::Bitmap(Box::new(Bitmap::new(w, h, data, filter, wrap, to_uv)))
                    }
                    _ => unreachable_type(t)?,
                };
                tp.finish()?;
                Ok(tex)
            }
            _ => Ok(Texture::Constant(super::props::color_of(n, name)?)),
        }
    }

    fn top_emitter(&mut self, n: &'a Node) -> SceneResult<()> {
        let kind = known_type(n, EMITTER_TYPES)?;
        let mut p = Props::new(n)?;
        let e = match kind {
            "point" => {
                let to_world = p.transform("to_world")?;
                let position = p
                    .vec3_opt("position")?
                    .unwrap_or_else(|| to_world.point(Vec3::ZERO));
                Emitter::Point(PointLight {
                    position,
                    intensity: p.color("intensity", Color::ONE)?,
                })
            }
            "constant" => {
                if self.environment.is_some() {
                    return Err(SceneError::at(&n.loc, "a second environment emitter")
                        .hint("a scene can have one environment"));
                }
                self.environment = Some(self.emitters.len());
                Emitter::Constant(ConstantLight {
                    radiance: p.color("radiance", Color::ONE)?,
                })
            }
            _ => {
                return Err(
                    SceneError::at(&n.loc, "an area emitter must be nested in a <shape>")
                        .hint("move it inside the shape that emits"),
                );
            }
        };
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

fn static_name(names: &[&'static str], s: &str) -> &'static str {
    names.iter().find(|n| **n == s).copied().unwrap_or("?")
}

fn read_mesh(kind: &str, file: &str, fnode: &Node, flip_tex: bool) -> SceneResult<MeshData> {
    let loc = fnode.attr("value").map_or(&fnode.loc, |a| &a.loc);
    let path = fnode.loc.dir().join(file);
    let bytes = std::fs::read(&path).map_err(|e| {
        SceneError::at(loc, format!("cannot read mesh {}: {e}", path.display()))
            .hint("mesh paths are relative to the scene file")
    })?;
    let shown = path.display();
    match kind {
        "obj" => {
            let text = String::from_utf8_lossy(&bytes);
            obj::parse(&text, flip_tex)
                .map_err(|(line, m)| SceneError::at(loc, format!("{shown}:{line}: {m}")))
        }
        _ => ply::parse(&bytes)
            .map(|mut d| {
                if flip_tex {
                    for uv in &mut d.uvs {
                        uv[1] = 1.0 - uv[1];
                    }
                }
                d
            })
            .map_err(|(w, m)| {
                let at = match w {
                    ply::PlyWhere::Line(l) => format!("{shown}:{l}"),
                    ply::PlyWhere::Byte(b) => format!("{shown} (byte {b})"),
                };
                SceneError::at(loc, format!("{at}: {m}"))
            }),
    }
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
        },
    )
}

fn sensor_of(n: &Node, opts: &LoadOptions) -> SceneResult<(Perspective, FilmSpec, SamplerSpec)> {
    let t = n.required("type")?;
    if t.value != "perspective" {
        return Err(
            SceneError::at(&t.loc, format!("unknown sensor type \"{}\"", t.value))
                .hint("supported sensor types: perspective"),
        );
    }
    let mut p = Props::new(n)?;
    let fov = p.float_required("fov")?;
    if !(fov > 0.0 && fov < 180.0) {
        return Err(SceneError::at(
            &n.loc,
            format!("fov must be in (0, 180) degrees, got {fov}"),
        ));
    }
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
    let to_world = match p.get("to_world") {
        Some(tn) if tn.tag == "transform" => transform_of(tn)?,
        Some(tn) => return Err(SceneError::at(&tn.loc, "to_world must be a <transform>")),
        None => Transform::IDENTITY,
    };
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
    };
    for obj in p.objects(&["film", "sampler"]) {
        match obj.tag.as_str() {
            "film" => film = film_of(obj)?,
            "sampler" => sampler = sampler_of(obj)?,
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

fn film_of(n: &Node) -> SceneResult<FilmSpec> {
    let t = n.required("type")?;
    if t.value != "hdrfilm" {
        return Err(
            SceneError::at(&t.loc, format!("unknown film type \"{}\"", t.value))
                .hint("supported film types: hdrfilm"),
        );
    }
    let mut p = Props::new(n)?;
    let width = p.int("width", 768, 1, 1 << 16)? as u32;
    let height = p.int("height", 576, 1, 1 << 16)? as u32;
    p.choice("file_format", "openexr", &["openexr", "exr"])?;
    p.choice("pixel_format", "rgb", &["rgb", "rgba"])?;
    p.choice("component_format", "float16", &["float16", "float32"])?;
    p.bool("sample_border", false)?;
    let mut filter = Filter::Gaussian { stddev: 0.5 };
    for f in p.objects(&["rfilter"]) {
        let kind = f.required("type")?;
        let mut fp = Props::new(f)?;
        filter = match kind.value.as_str() {
            "box" => Filter::Box,
            "tent" => Filter::Tent {
                radius: fp.float("radius", 1.0)?,
            },
            "gaussian" => Filter::Gaussian {
                stddev: fp.float("stddev", 0.5)?,
            },
            other => {
                return Err(
                    SceneError::at(&kind.loc, format!("unknown rfilter type \"{other}\""))
                        .hint("supported: box, tent, gaussian"),
                )
            }
        };
        fp.finish()?;
        if !(filter.radius() > 0.0 && filter.radius() <= 16.0) {
            return Err(SceneError::at(
                &f.loc,
                "the filter radius must be in (0, 16] pixels",
            ));
        }
    }
    p.finish()?;
    Ok(FilmSpec {
        width,
        height,
        filter,
    })
}

fn sampler_of(n: &Node) -> SceneResult<SamplerSpec> {
    let t = n.required("type")?;
    let kind = match t.value.as_str() {
        "independent" => SamplerKind::Independent,
        "stratified" => SamplerKind::Stratified,
        other => {
            return Err(
                SceneError::at(&t.loc, format!("unknown sampler type \"{other}\""))
                    .hint("supported sampler types: independent, stratified"),
            )
        }
    };
    let mut p = Props::new(n)?;
    let sample_count = p.int("sample_count", 4, 1, 1 << 24)? as u32;
    let seed = p.int("seed", 0, 0, i64::MAX)? as u64;
    if kind == SamplerKind::Stratified {
        p.bool("jitter", true)?;
    }
    p.finish()?;
    Ok(SamplerSpec {
        kind,
        sample_count,
        seed,
    })
}
