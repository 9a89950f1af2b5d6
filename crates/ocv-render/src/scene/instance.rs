//! Stage 2b of loading: Mitsuba 3's `shapegroup` and `instance`, flattened.
//!
//! ```xml
//! <shape type="shapegroup" id="tree"> <shape type="obj">...</shape> ... </shape>
//! <shape type="instance"><ref id="tree"/><transform name="to_world">...</transform></shape>
//! ```
//!
//! A `shapegroup` is not rendered itself; every `instance` of it (a `<ref>` to it, or a
//! shapegroup nested in the instance) becomes a copy of each of its shapes, with the
//! instance's `to_world` applied after the shape's own (a `<transform>` is a sequence of
//! operations, so the composed one is the shape's followed by the instance's). As Mitsuba,
//! a group holds shapes only — no nested groups or instances, no emitters. Flattening costs
//! memory in proportion to the instances (the BVH holds every copy), which suits scenes
//! with tens of instances, not forests of millions.

use std::collections::HashMap;

use super::source::{SceneError, SceneResult};
use super::xml::Node;

fn kind(n: &Node) -> Option<&str> {
    n.attr("type").map(|a| a.value.as_str())
}

fn is_shape_of(n: &Node, t: &str) -> bool {
    n.tag == "shape" && kind(n) == Some(t)
}

/// Checks a shapegroup's children: shapes only, none of them emitting or grouping.
fn check_group(g: &Node) -> SceneResult<()> {
    for c in &g.children {
        if c.tag != "shape" {
            return Err(SceneError::at(
                &c.loc,
                format!("a shapegroup holds shapes only, not <{}>", c.tag),
            ));
        }
        if matches!(kind(c), Some("shapegroup" | "instance")) {
            return Err(SceneError::at(
                &c.loc,
                "shapegroups and instances cannot be nested in a shapegroup (as in Mitsuba 3)",
            ));
        }
        if let Some(e) = c.children.iter().find(|e| e.tag == "emitter") {
            return Err(SceneError::at(
                &e.loc,
                "an emitting shape cannot be instanced (as in Mitsuba 3)",
            )
            .hint("move the emitting shape out of the shapegroup"));
        }
    }
    Ok(())
}

/// True when `t` scales every direction alike and does not shear (a rotation, a uniform
/// scale, a translation, a mirror).
fn is_similarity(t: &crate::math::Transform) -> bool {
    use crate::math::Vec3;
    let cols = [
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
        Vec3::new(0.0, 0.0, 1.0),
    ]
    .map(|e| t.vector(e));
    let l = cols[0].length();
    let tol = 1e-6 * l;
    cols.iter().all(|c| (c.length() - l).abs() <= tol)
        && cols[0].dot(cols[1]).abs() <= tol * l
        && cols[0].dot(cols[2]).abs() <= tol * l
        && cols[1].dot(cols[2]).abs() <= tol * l
}

/// The copies of `group`'s shapes that `instance` places.
fn instantiate(group: &Node, instance: &Node) -> SceneResult<Vec<Node>> {
    let outer = instance
        .children
        .iter()
        .find(|c| c.tag == "transform" && c.attr("name").is_some_and(|a| a.value == "to_world"));
    if let Some(outer) = outer {
        // Mitsuba intersects an instance in its own space, so a sphere under a
        // non-uniform scale is an ellipsoid there; a flattened copy cannot be one.
        if group.children.iter().any(|s| kind(s) == Some("sphere"))
            && !is_similarity(&super::props::transform_of(outer)?)
        {
            return Err(SceneError::at(
                &outer.loc,
                "this instance scales a sphere of its shapegroup non-uniformly (or shears it): Mitsuba 3 renders an ellipsoid there, which ocv's flattened instances cannot",
            )
            .hint("give that member as a mesh (e.g. an .obj sphere), or scale the instance uniformly"));
        }
    }
    Ok(group
        .children
        .iter()
        .map(|shape| {
            let mut copy = shape.clone();
            // Ids name the group's members once; the copies are anonymous.
            copy.attrs.retain(|a| a.name != "id");
            if let Some(outer) = outer {
                match copy.children.iter_mut().find(|c| {
                    c.tag == "transform" && c.attr("name").is_some_and(|a| a.value == "to_world")
                }) {
                    Some(own) => own.children.extend(outer.children.iter().cloned()),
                    None => copy.children.push(outer.clone()),
                }
            }
            copy
        })
        .collect())
}

/// Replaces the top-level instances of `root` by the shapes they place and drops the
/// shapegroups.
pub fn expand(root: &mut Node) -> SceneResult<()> {
    let mut groups: HashMap<String, Node> = HashMap::new();
    for g in root
        .children
        .iter()
        .filter(|c| is_shape_of(c, "shapegroup"))
    {
        check_group(g)?;
        if let Some(id) = g.attr("id") {
            groups.insert(id.value.clone(), g.clone());
        }
    }
    let children = std::mem::take(&mut root.children);
    for c in children {
        if is_shape_of(&c, "shapegroup") {
            continue;
        }
        if !is_shape_of(&c, "instance") {
            root.children.push(c);
            continue;
        }
        c.only_attrs(&["type", "id"])?;
        let mut group = None;
        for p in &c.children {
            let g = match p.tag.as_str() {
                "transform" if p.attr("name").is_some_and(|a| a.value == "to_world") => continue,
                "ref" => {
                    let id = p.required("id")?;
                    groups.get(&id.value).cloned().ok_or_else(|| {
                        SceneError::at(
                            &id.loc,
                            format!("\"{}\" is not a shapegroup", id.value),
                        )
                        .hint("an instance refers to a <shape type=\"shapegroup\" id=\"...\"> of the scene")
                    })?
                }
                "shape" if kind(p) == Some("shapegroup") => {
                    check_group(p)?;
                    p.clone()
                }
                _ => {
                    return Err(SceneError::at(
                        &p.loc,
                        format!("unexpected <{}> in an instance", p.tag),
                    )
                    .hint("an instance holds one <ref id=\"...\"/> to a shapegroup and a to_world <transform>"))
                }
            };
            if group.replace(g).is_some() {
                return Err(SceneError::at(
                    &p.loc,
                    "an instance refers to one shapegroup only",
                ));
            }
        }
        let group = group.ok_or_else(|| {
            SceneError::at(&c.loc, "an instance needs a shapegroup")
                .hint("add <ref id=\"...\"/> naming a <shape type=\"shapegroup\">")
        })?;
        root.children.extend(instantiate(&group, &c)?);
    }
    Ok(())
}
