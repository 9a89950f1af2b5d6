//! Typed access to a plugin's properties, with every property required to be known and
//! used: whatever a plugin does not read is an error at its location.

use super::source::{SceneError, SceneResult};
use super::xml::Node;
use crate::math::{Color, Transform, Vec3};
use crate::spectrum::Use;

/// Tags of property elements (as opposed to nested objects).
pub const PROPERTY_TAGS: &[&str] = &[
    "float",
    "integer",
    "boolean",
    "string",
    "rgb",
    "spectrum",
    "point",
    "vector",
    "transform",
    // A value given on the command line (`--param name=value`): untyped text.
    "cli",
];

/// The properties of one plugin node.
pub struct Props<'a> {
    node: &'a Node,
    used: Vec<bool>,
}

fn parse_f64(s: &str, node: &Node, what: &str) -> SceneResult<f64> {
    let v: f64 = s.trim().parse().map_err(|_| {
        SceneError::at(value_loc(node), format!("\"{s}\" is not a number ({what})"))
    })?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(SceneError::at(
            value_loc(node),
            format!("{what} must be finite, got {s}"),
        ))
    }
}

fn value_loc(node: &Node) -> &super::source::Loc {
    node.attr("value").map_or(&node.loc, |a| &a.loc)
}

fn name_of(node: &Node) -> Option<&str> {
    node.attr("name").map(|a| a.value.as_str())
}

/// Splits "a, b, c" or "a b c".
fn numbers(s: &str, node: &Node, what: &str) -> SceneResult<Vec<f64>> {
    s.split(|c: char| c == ',' || c.is_whitespace())
        .filter(|t| !t.is_empty())
        .map(|t| parse_f64(t, node, what))
        .collect()
}

impl<'a> Props<'a> {
    /// The properties of `node`, whose own attributes must be among `type`, `id`, `name`.
    pub fn new(node: &'a Node) -> SceneResult<Self> {
        node.only_attrs(&["type", "id", "name"])?;
        // A value holds no elements (a <transform> holds its steps, read by transform_of).
        for c in &node.children {
            if c.tag != "transform" && PROPERTY_TAGS.contains(&c.tag.as_str()) {
                if let Some(inner) = c.children.first() {
                    return Err(SceneError::at(
                        &inner.loc,
                        format!(
                            "<{}> inside <{}>, which holds no elements",
                            inner.tag, c.tag
                        ),
                    )
                    .hint(format!("close the <{}> before it", c.tag)));
                }
            }
        }
        Ok(Self {
            node,
            used: vec![false; node.children.len()],
        })
    }

    /// The plugin node.
    pub fn node(&self) -> &'a Node {
        self.node
    }

    /// The plugin type attribute.
    pub fn plugin_type(&self) -> SceneResult<&'a str> {
        Ok(self.node.required("type")?.value.as_str())
    }

    /// The child property or object named `name` (marked as used).
    pub fn get(&mut self, name: &str) -> Option<&'a Node> {
        let node = self.node;
        let i = node
            .children
            .iter()
            .position(|c| name_of(c) == Some(name))?;
        self.used[i] = true;
        Some(&node.children[i])
    }

    fn typed(&mut self, name: &str, tags: &[&str]) -> SceneResult<Option<&'a Node>> {
        match self.get(name) {
            None => Ok(None),
            Some(n) if tags.contains(&n.tag.as_str()) => Ok(Some(n)),
            Some(n) => Err(SceneError::at(
                &n.loc,
                format!("property \"{name}\" is <{}>, expected <{}>", n.tag, tags[0]),
            )
            .hint(format!(
                "write <{} name=\"{name}\" value=\"...\"/>",
                tags[0]
            ))),
        }
    }

    fn value(n: &Node) -> SceneResult<&str> {
        if n.tag != "cli" {
            n.only_attrs(&["name", "value"])?;
        }
        Ok(n.required("value")?.value.as_str())
    }

    /// A float (an `<integer>` is accepted too).
    pub fn float(&mut self, name: &str, default: f64) -> SceneResult<f64> {
        match self.typed(name, &["float", "integer", "cli"])? {
            None => Ok(default),
            Some(n) => parse_f64(Self::value(n)?, n, name),
        }
    }

    /// A float that must be given.
    pub fn float_required(&mut self, name: &str) -> SceneResult<f64> {
        match self.typed(name, &["float", "integer", "cli"])? {
            None => Err(SceneError::at(
                &self.node.loc,
                format!(
                    "<{} type=\"{}\"> needs the float property \"{name}\"",
                    self.node.tag,
                    self.plugin_type().unwrap_or("?")
                ),
            )),
            Some(n) => parse_f64(Self::value(n)?, n, name),
        }
    }

    /// An integer in `[min, max]`.
    pub fn int(&mut self, name: &str, default: i64, min: i64, max: i64) -> SceneResult<i64> {
        let Some(n) = self.typed(name, &["integer", "cli"])? else {
            return Ok(default);
        };
        let s = Self::value(n)?;
        let v: i64 = s.trim().parse().map_err(|_| {
            SceneError::at(value_loc(n), format!("\"{s}\" is not an integer ({name})"))
        })?;
        if v < min || v > max {
            return Err(
                SceneError::at(value_loc(n), format!("{name} = {v} is out of range"))
                    .hint(format!("use a value in [{min}, {max}]")),
            );
        }
        Ok(v)
    }

    /// A boolean (`true` / `false`).
    pub fn bool(&mut self, name: &str, default: bool) -> SceneResult<bool> {
        let Some(n) = self.typed(name, &["boolean", "cli"])? else {
            return Ok(default);
        };
        match Self::value(n)?.trim() {
            "true" | "1" => Ok(true),
            "false" | "0" => Ok(false),
            s => Err(
                SceneError::at(value_loc(n), format!("\"{s}\" is not a boolean ({name})"))
                    .hint("use true or false"),
            ),
        }
    }

    /// A string.
    pub fn string(&mut self, name: &str) -> SceneResult<Option<(String, &'a Node)>> {
        let Some(n) = self.typed(name, &["string", "cli"])? else {
            return Ok(None);
        };
        Ok(Some((Self::value(n)?.to_string(), n)))
    }

    /// A string from a fixed set.
    pub fn choice(
        &mut self,
        name: &str,
        default: &'static str,
        options: &[&'static str],
    ) -> SceneResult<&'static str> {
        let Some((s, n)) = self.string(name)? else {
            return Ok(default);
        };
        options.iter().find(|o| **o == s).copied().ok_or_else(|| {
            SceneError::at(value_loc(n), format!("unknown {name} \"{s}\""))
                .hint(format!("choose one of: {}", options.join(", ")))
        })
    }

    /// A reflectance-like colour: `<rgb value="r, g, b">` (or one value), `<spectrum
    /// value="v">` (uniform) or `value="λ:v, ..."` (converted as Mitsuba's RGB variants do,
    /// [`crate::spectrum`]), or `<float>`.
    pub fn color(&mut self, name: &str, default: Color) -> SceneResult<Color> {
        Ok(self.color_as(name, Use::Reflectance)?.unwrap_or(default))
    }

    /// A reflectance-like colour that may be absent.
    pub fn color_opt(&mut self, name: &str) -> SceneResult<Option<Color>> {
        self.color_as(name, Use::Reflectance)
    }

    /// An emitted quantity (radiance, intensity, irradiance): spectra are converted without
    /// the D65 weighting and unclipped above.
    pub fn emission(&mut self, name: &str, default: Color) -> SceneResult<Color> {
        Ok(self.color_as(name, Use::Emission)?.unwrap_or(default))
    }

    /// An emitted quantity that may be absent.
    pub fn emission_opt(&mut self, name: &str) -> SceneResult<Option<Color>> {
        self.color_as(name, Use::Emission)
    }

    /// An unbounded material value (a conductor's `eta`, `k`) that may be absent.
    pub fn unbounded_opt(&mut self, name: &str) -> SceneResult<Option<Color>> {
        self.color_as(name, Use::Unbounded)
    }

    fn color_as(&mut self, name: &str, u: Use) -> SceneResult<Option<Color>> {
        match self.typed(name, &["rgb", "spectrum", "float", "integer", "cli"])? {
            None => Ok(None),
            Some(n) => color_of(n, name, u).map(Some),
        }
    }

    /// A point or vector: `x`, `y`, `z` attributes or `value="x, y, z"`.
    pub fn vec3(&mut self, name: &str, default: Vec3) -> SceneResult<Vec3> {
        let Some(n) = self.typed(name, &["point", "vector"])? else {
            return Ok(default);
        };
        vec3_of(n, name)
    }

    /// A point that may be absent.
    pub fn vec3_opt(&mut self, name: &str) -> SceneResult<Option<Vec3>> {
        let Some(n) = self.typed(name, &["point", "vector"])? else {
            return Ok(None);
        };
        vec3_of(n, name).map(Some)
    }

    /// A transform (identity when absent).
    pub fn transform(&mut self, name: &str) -> SceneResult<Transform> {
        match self.typed(name, &["transform"])? {
            None => Ok(Transform::IDENTITY),
            Some(n) => transform_of(n),
        }
    }

    /// True when a transform named `name` is present (not marking it used).
    pub fn has(&self, name: &str) -> bool {
        self.node.children.iter().any(|c| name_of(c) == Some(name))
    }

    /// True when the property `name` is an object (a nested `<texture>` or a `<ref>`), not a
    /// value.
    pub fn is_object(&self, name: &str) -> bool {
        self.node
            .children
            .iter()
            .any(|c| name_of(c) == Some(name) && !PROPERTY_TAGS.contains(&c.tag.as_str()))
    }

    /// Nested objects with one of the tags (e.g. `bsdf`), or `<ref>`s without a name or
    /// named by one of the tags (`<ref name="bsdf" id="..."/>`), in order.
    /// `<ref>`s are returned too; the caller resolves them.
    pub fn objects(&mut self, tags: &[&str]) -> Vec<&'a Node> {
        let node = self.node;
        let mut out = Vec::new();
        for (i, c) in node.children.iter().enumerate() {
            if !self.used[i]
                && !PROPERTY_TAGS.contains(&c.tag.as_str())
                && (tags.contains(&c.tag.as_str())
                    || (c.tag == "ref" && name_of(c).is_none_or(|n| tags.contains(&n))))
            {
                self.used[i] = true;
                out.push(c);
            }
        }
        out
    }

    /// Errors on the first property or object the plugin did not use.
    pub fn finish(self) -> SceneResult<()> {
        let plugin = format!(
            "<{} type=\"{}\">",
            self.node.tag,
            self.node.attr("type").map_or("?", |a| a.value.as_str())
        );
        for (c, used) in self.node.children.iter().zip(&self.used) {
            if !used {
                if c.tag == "medium" {
                    return Err(super::load::media_unsupported(&c.loc));
                }
                let what = match name_of(c) {
                    Some(n) => format!("unused property \"{n}\" (<{}>) in {plugin}", c.tag),
                    None => format!("unexpected <{}> in {plugin}", c.tag),
                };
                return Err(SceneError::at(&c.loc, what).hint(
                    "remove it, or check its spelling and the plugin's documented parameters",
                ));
            }
        }
        Ok(())
    }
}

/// A colour from a property node, a spectrum converted for use `u`.
pub fn color_of(n: &Node, name: &str, u: Use) -> SceneResult<Color> {
    if !matches!(
        n.tag.as_str(),
        "rgb" | "spectrum" | "float" | "integer" | "cli"
    ) {
        return Err(SceneError::at(
            &n.loc,
            format!("property \"{name}\" is <{}>, expected a colour", n.tag),
        )
        .hint(format!(
            "write <rgb name=\"{name}\" value=\"r, g, b\"/> (or <spectrum>, <float>)"
        )));
    }
    if n.tag != "cli" {
        n.only_attrs(&["name", "value"])?;
    }
    let s = &n.required("value")?.value;
    if n.tag == "spectrum" && s.contains(':') {
        let c = crate::spectrum::list_to_srgb(&spectrum_pairs(s, n, name)?, u);
        return in_range(c, n, name, u);
    }
    let v = numbers(s, n, name)?;
    let c = match v.as_slice() {
        [x] if n.tag == "spectrum" => crate::spectrum::uniform(*x, u),
        [x] => Color::splat(*x),
        [r, g, b] if n.tag != "spectrum" => Color::new(*r, *g, *b),
        _ => {
            return Err(SceneError::at(
                value_loc(n),
                format!("{name} needs 1 or 3 values, got {}", v.len()),
            ))
        }
    };
    in_range(c, n, name, u)
}

/// A colour within what the renderer can represent and what is physical: every channel
/// within f32's range (an EXR pixel is f32; larger values became silent +Inf pixels), and
/// no negative reflectance or emission (they made negative pixels).
fn in_range(c: Color, n: &Node, name: &str, u: Use) -> SceneResult<Color> {
    let big = f64::from(f32::MAX);
    if [c.r, c.g, c.b].iter().any(|v| v.abs() > big) {
        return Err(SceneError::at(
            value_loc(n),
            format!("{name} is beyond the range of a 32-bit float (±{big:e}), which Mitsuba and EXR images use"),
        ));
    }
    if u != Use::Unbounded && [c.r, c.g, c.b].iter().any(|v| *v < 0.0) {
        let what = if u == Use::Emission {
            "an emitted quantity"
        } else {
            "a reflectance"
        };
        return Err(SceneError::at(
            value_loc(n),
            format!(
                "{name} is negative ({}, {}, {}); {what} cannot be",
                c.r, c.g, c.b
            ),
        ));
    }
    Ok(c)
}

/// `λ:v, λ:v, ...` (nm, increasing; at least two pairs).
fn spectrum_pairs(s: &str, n: &Node, name: &str) -> SceneResult<Vec<(f64, f64)>> {
    let hint = "write wavelength:value pairs in nm with increasing wavelengths, e.g. value=\"400:0.1, 500:0.4, 700:0.6\"";
    let mut pairs: Vec<(f64, f64)> = Vec::new();
    for t in s.split(',').map(str::trim).filter(|t| !t.is_empty()) {
        let Some((w, v)) = t.split_once(':') else {
            return Err(SceneError::at(
                value_loc(n),
                format!("{name}: \"{t}\" is not a wavelength:value pair"),
            )
            .hint(hint));
        };
        let (w, v) = (parse_f64(w.trim(), n, name)?, parse_f64(v.trim(), n, name)?);
        if pairs.last().is_some_and(|p| p.0 >= w) {
            return Err(SceneError::at(
                value_loc(n),
                format!("{name}: wavelength {w} does not increase"),
            )
            .hint(hint));
        }
        pairs.push((w, v));
    }
    if pairs.len() < 2 {
        return Err(SceneError::at(
            value_loc(n),
            format!("{name}: a spectrum needs at least two wavelength:value pairs"),
        )
        .hint(hint));
    }
    Ok(pairs)
}

fn vec3_of(n: &Node, name: &str) -> SceneResult<Vec3> {
    if let Some(v) = n.attr("value") {
        n.only_attrs(&["name", "value"])?;
        let xs = numbers(&v.value, n, name)?;
        return match xs.as_slice() {
            [x, y, z] => Ok(Vec3::new(*x, *y, *z)),
            [x] => Ok(Vec3::splat(*x)),
            _ => Err(SceneError::at(
                &v.loc,
                format!("{name} needs 3 values, got {}", xs.len()),
            )),
        };
    }
    n.only_attrs(&["name", "x", "y", "z"])?;
    let get = |a: &str| n.attr(a).map_or(Ok(0.0), |v| parse_f64(&v.value, n, name));
    Ok(Vec3::new(get("x")?, get("y")?, get("z")?))
}

// Long on purpose: one arm per transform operation (translate, rotate, scale, matrix,
// lookat), each validating its attributes with located errors.
/// A `<transform>`: each child op left-multiplies (ops apply in document order).
pub fn transform_of(n: &Node) -> SceneResult<Transform> {
    n.only_attrs(&["name"])?;
    let mut t = Transform::IDENTITY;
    for op in &n.children {
        let singular = |what: &str| {
            SceneError::at(
                &op.loc,
                format!("<{}> gives a singular transform ({what})", op.tag),
            )
        };
        let m = match op.tag.as_str() {
            "translate" => Transform::translate(xyz(op, 0.0)?),
            "scale" => {
                let s = if let Some(v) = op.attr("value") {
                    op.only_attrs(&["value"])?;
                    let xs = numbers(&v.value, op, "scale")?;
                    match xs.as_slice() {
                        [a] => Vec3::splat(*a),
                        [a, b, c] => Vec3::new(*a, *b, *c),
                        _ => return Err(SceneError::at(&v.loc, "scale needs 1 or 3 values")),
                    }
                } else {
                    xyz(op, 1.0)?
                };
                Transform::scale(s).ok_or_else(|| singular("a zero scale factor"))?
            }
            "rotate" => {
                let angle = op.required("angle")?;
                let a = parse_f64(&angle.value, op, "angle")?;
                let axis = if let Some(v) = op.attr("value") {
                    op.only_attrs(&["value", "angle"])?;
                    let xs = numbers(&v.value, op, "rotation axis")?;
                    if xs.len() != 3 {
                        return Err(SceneError::at(&v.loc, "a rotation axis needs 3 values"));
                    }
                    Vec3::new(xs[0], xs[1], xs[2])
                } else {
                    op.only_attrs(&["x", "y", "z", "angle"])?;
                    let get = |k: &str| {
                        op.attr(k)
                            .map_or(Ok(0.0), |v| parse_f64(&v.value, op, "axis"))
                    };
                    Vec3::new(get("x")?, get("y")?, get("z")?)
                };
                Transform::rotate(axis, a).ok_or_else(|| singular("a zero rotation axis"))?
            }
            "matrix" => {
                op.only_attrs(&["value"])?;
                let v = op.required("value")?;
                let xs = numbers(&v.value, op, "matrix")?;
                let m = match xs.len() {
                    16 => [
                        [xs[0], xs[1], xs[2], xs[3]],
                        [xs[4], xs[5], xs[6], xs[7]],
                        [xs[8], xs[9], xs[10], xs[11]],
                        [xs[12], xs[13], xs[14], xs[15]],
                    ],
                    9 => [
                        [xs[0], xs[1], xs[2], 0.0],
                        [xs[3], xs[4], xs[5], 0.0],
                        [xs[6], xs[7], xs[8], 0.0],
                        [0.0, 0.0, 0.0, 1.0],
                    ],
                    k => {
                        return Err(SceneError::at(
                            &v.loc,
                            format!("a matrix needs 16 (or 9) values, got {k}"),
                        ))
                    }
                };
                Transform::from_matrix(m).ok_or_else(|| singular("the matrix is not invertible"))?
            }
            "lookat" => {
                op.only_attrs(&["origin", "target", "up"])?;
                let vec = |k: &str| -> SceneResult<Vec3> {
                    let a = op.required(k)?;
                    let xs = numbers(&a.value, op, k)?;
                    if xs.len() != 3 {
                        return Err(SceneError::at(&a.loc, format!("lookat {k} needs 3 values")));
                    }
                    Ok(Vec3::new(xs[0], xs[1], xs[2]))
                };
                let up = if op.attr("up").is_some() {
                    vec("up")?
                } else {
                    Vec3::new(0.0, 1.0, 0.0)
                };
                Transform::look_at(vec("origin")?, vec("target")?, up).ok_or_else(|| {
                    singular("origin equals target, or up is parallel to the view direction")
                })?
            }
            other => {
                return Err(SceneError::at(
                    &op.loc,
                    format!("unknown transform operation <{other}>"),
                )
                .hint("use translate, rotate, scale, matrix or lookat"))
            }
        };
        t = m.then_after(&t);
    }
    Ok(t)
}

fn xyz(op: &Node, default: f64) -> SceneResult<Vec3> {
    if let Some(v) = op.attr("value") {
        op.only_attrs(&["value"])?;
        let xs = numbers(&v.value, op, &op.tag)?;
        return match xs.as_slice() {
            [x, y, z] => Ok(Vec3::new(*x, *y, *z)),
            _ => Err(SceneError::at(
                &v.loc,
                format!("<{}> needs 3 values", op.tag),
            )),
        };
    }
    op.only_attrs(&["x", "y", "z"])?;
    let get = |k: &str| {
        op.attr(k)
            .map_or(Ok(default), |v| parse_f64(&v.value, op, &op.tag))
    };
    Ok(Vec3::new(get("x")?, get("y")?, get("z")?))
}
