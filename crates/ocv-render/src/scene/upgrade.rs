//! Stage 1b of loading: scenes written for Mitsuba 0.x (`version` below 2.0), upgraded as
//! Mitsuba 3's parser does (`transform_upgrade`), file by file — an included file is
//! upgraded according to its own `version`.
//!
//! - Every property and nested-object name goes from camelCase to snake_case
//!   (`intIOR` → `int_ior`, `toWorld` → `to_world`, `sampleCount` → `sample_count`: an
//!   underscore before an upper-case letter that follows a lower-case one, and the run
//!   of upper-case letters lowered).
//! - A `diffuse` BSDF's `diffuse_reflectance` becomes `reflectance`.
//! - `uoffset`, `voffset`, `uscale`, `vscale` of a texture become its `to_uv`: the offset,
//!   then the scale.

use super::source::{SceneError, SceneResult};
use super::xml::{Attr, Node};

/// The `(major, minor, patch)` of a `version` attribute such as `"0.6.0"` or `"3.0"`.
pub fn parse_version(a: &Attr) -> SceneResult<(u32, u32, u32)> {
    let parts: Vec<&str> = a.value.trim().split('.').collect();
    let num = |i: usize| -> Option<u32> {
        match parts.get(i) {
            None => Some(0),
            Some(p) => p.parse().ok(),
        }
    };
    match (parts.len(), num(0), num(1), num(2)) {
        (1..=3, Some(a0), Some(a1), Some(a2)) => Ok((a0, a1, a2)),
        _ => Err(
            SceneError::at(&a.loc, format!("\"{}\" is not a version number", a.value))
                .hint("write it as major.minor.patch, e.g. version=\"3.0.0\""),
        ),
    }
}

/// Mitsuba's `camel_to_underscore_case`.
pub fn camel_to_snake(s: &str) -> String {
    let c: Vec<char> = s.chars().collect();
    let mut out = String::with_capacity(s.len() + 4);
    let mut i = 0;
    while i < c.len() {
        if i > 0 && c[i - 1].is_ascii_lowercase() && c[i].is_ascii_uppercase() {
            out.push('_');
            out.push(c[i].to_ascii_lowercase());
            while i + 1 < c.len() && c[i + 1].is_ascii_uppercase() {
                i += 1;
                out.push(c[i].to_ascii_lowercase());
            }
        } else {
            out.push(c[i]);
        }
        i += 1;
    }
    out
}

fn name_of(n: &Node) -> Option<&str> {
    n.attr("name").map(|a| a.value.as_str())
}

fn rename(n: &mut Node, to: String) {
    if let Some(a) = n.attrs.iter_mut().find(|a| a.name == "name") {
        a.value = to;
    }
}

/// Upgrades one plugin element and, recursively, what it holds.
fn upgrade_node(n: &mut Node) {
    for c in &mut n.children {
        // A `<default>` names a scene parameter that `$name` refers to, not a property.
        if c.tag == "default" {
            continue;
        }
        if let Some(name) = name_of(c) {
            let snake = camel_to_snake(name);
            if snake != name {
                rename(c, snake);
            }
        }
        upgrade_node(c);
    }
    let plugin = n.attr("type").map(|a| a.value.clone());
    if n.tag == "bsdf" && plugin.as_deref() == Some("diffuse") {
        for c in &mut n.children {
            if name_of(c) == Some("diffuse_reflectance") {
                rename(c, "reflectance".into());
            }
        }
    }
    let uv_names = ["uoffset", "voffset", "uscale", "vscale"];
    if plugin.is_some()
        && n.children
            .iter()
            .any(|c| name_of(c).is_some_and(|m| uv_names.contains(&m)))
    {
        let value = |n: &Node, key: &str, default: &str| {
            n.children
                .iter()
                .find(|c| name_of(c) == Some(key))
                .and_then(|c| c.attr("value"))
                .map_or_else(|| default.to_string(), |a| a.value.clone())
        };
        let (uo, vo) = (value(n, "uoffset", "0"), value(n, "voffset", "0"));
        let (us, vs) = (value(n, "uscale", "1"), value(n, "vscale", "1"));
        let loc = n
            .children
            .iter()
            .find(|c| name_of(c).is_some_and(|m| uv_names.contains(&m)))
            .map_or_else(|| n.loc.clone(), |c| c.loc.clone());
        n.children
            .retain(|c| !name_of(c).is_some_and(|m| uv_names.contains(&m)));
        let attr = |name: &str, value: String| Attr {
            name: name.into(),
            value,
            loc: loc.clone(),
        };
        let op = |tag: &str, x: String, y: String| Node {
            tag: tag.into(),
            attrs: vec![attr("x", x), attr("y", y)],
            children: Vec::new(),
            loc: loc.clone(),
        };
        n.children.push(Node {
            tag: "transform".into(),
            attrs: vec![attr("name", "to_uv".into())],
            children: vec![op("translate", uo, vo), op("scale", us, vs)],
            loc: loc.clone(),
        });
    }
}

/// Upgrades the parsed file `root` (a `<scene>`) when its version is below 2.0.
pub fn upgrade_file(root: &mut Node) -> SceneResult<()> {
    let Some(v) = root.attr("version") else {
        return Ok(());
    };
    if parse_version(v)? < (2, 0, 0) {
        upgrade_node(root);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec3;

    #[test]
    fn properties_are_renamed_but_parameters_are_not() {
        let text = r#"<scene version="0.6.0">
            <default name="sampleCount" value="8"/>
            <sensor type="perspective"><float name="fov" value="40"/>
                <sampler type="independent"><integer name="sampleCount" value="$sampleCount"/></sampler>
            </sensor>
            <shape type="sphere"><bsdf type="diffuse"><rgb name="diffuseReflectance" value="0.3"/></bsdf></shape>
        </scene>"#;
        let s = crate::scene::load_str(
            std::path::Path::new("legacy.xml"),
            text,
            &crate::scene::LoadOptions::default(),
        )
        .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(s.sampler.sample_count, 8);
        assert_eq!(
            s.bsdfs[0].diffuse_reflectance(
                &crate::bsdf::ShadingPoint::flat([0.0; 2]),
                Vec3::new(0.0, 0.0, 1.0)
            ),
            crate::math::Color::splat(0.3)
        );
    }

    #[test]
    fn names_go_from_camel_case_to_snake_case_as_in_mitsuba() {
        for (a, b) in [
            ("intIOR", "int_ior"),
            ("toWorld", "to_world"),
            ("sampleCount", "sample_count"),
            ("diffuseReflectance", "diffuse_reflectance"),
            ("fovAxis", "fov_axis"),
            ("alpha", "alpha"),
            ("maxDepth", "max_depth"),
            ("IOR", "IOR"),
        ] {
            assert_eq!(camel_to_snake(a), b, "{a}");
        }
    }
}
