//! Stage 2 of loading: defaults, `$name` substitution, includes and id/ref checks.
//!
//! The output is the same node tree with `<default>` and `<include>` gone, every attribute
//! value substituted, and every `<ref id>` known to point at an object with that id.

use std::collections::{HashMap, HashSet};
use std::path::PathBuf;

use super::source::{SceneError, SceneResult};
use super::xml::{parse_file, Node};

/// Scene parameters (`-D name=value` and `<default>`s).
pub type Params = HashMap<String, String>;

/// Resolves the root `<scene>` of a parsed file.
pub fn resolve(root: Node, overrides: &Params) -> SceneResult<Node> {
    if root.tag != "scene" {
        return Err(SceneError::at(
            &root.loc,
            format!("the root element is <{}>, not <scene>", root.tag),
        )
        .hint("a Mitsuba 3 scene file starts with <scene version=\"3.0.0\">"));
    }
    root.only_attrs(&["version"])?;
    let version = root.required("version")?;
    if !version.value.starts_with('3') && !version.value.starts_with('2') {
        return Err(SceneError::at(
            &version.loc,
            format!("unsupported scene version {}", version.value),
        )
        .hint("this loader reads the Mitsuba 3 (and 2) format, version=\"3.0.0\""));
    }
    let mut params = overrides.clone();
    let mut stack = vec![canonical(&root)];
    let mut out = Node {
        children: Vec::new(),
        ..root.clone()
    };
    resolve_children(
        root.children,
        &mut params,
        overrides,
        &mut stack,
        &mut out.children,
    )?;
    check_ids(&out)?;
    Ok(out)
}

fn canonical(n: &Node) -> PathBuf {
    std::fs::canonicalize(&n.loc.source.path).unwrap_or_else(|_| n.loc.source.path.clone())
}

fn resolve_children(
    children: Vec<Node>,
    params: &mut Params,
    overrides: &Params,
    stack: &mut Vec<PathBuf>,
    out: &mut Vec<Node>,
) -> SceneResult<()> {
    for child in children {
        match child.tag.as_str() {
            "default" => {
                child.only_attrs(&["name", "value"])?;
                let name = child.required("name")?;
                let value = child.required("value")?;
                if !overrides.contains_key(&name.value) {
                    let v = substitute(&value.value, params, &value.loc)?;
                    params.insert(name.value.clone(), v);
                }
            }
            "include" => {
                child.only_attrs(&["filename"])?;
                let attr = child.required("filename")?;
                let name = substitute(&attr.value, params, &attr.loc)?;
                let path = child.loc.dir().join(&name);
                let canon = std::fs::canonicalize(&path).map_err(|e| {
                    SceneError::at(&attr.loc, format!("cannot include {}: {e}", path.display()))
                        .hint("include paths are relative to the including file")
                })?;
                if stack.contains(&canon) {
                    return Err(SceneError::at(
                        &attr.loc,
                        format!("include cycle: {} includes itself", canon.display()),
                    )
                    .hint("remove the <include> that leads back to a file already being read"));
                }
                let included = parse_file(&path)?;
                if included.tag != "scene" {
                    return Err(SceneError::at(
                        &included.loc,
                        format!(
                            "an included file must have <scene> as its root, not <{}>",
                            included.tag
                        ),
                    ));
                }
                stack.push(canon);
                resolve_children(included.children, params, overrides, stack, out)?;
                stack.pop();
            }
            _ => out.push(substitute_node(child, params)?),
        }
    }
    Ok(())
}

fn substitute_node(mut n: Node, params: &Params) -> SceneResult<Node> {
    for a in &mut n.attrs {
        a.value = substitute(&a.value, params, &a.loc)?;
    }
    if n.tag == "default" || n.tag == "include" {
        return Err(SceneError::at(
            &n.loc,
            format!("<{}> is only allowed directly inside <scene>", n.tag),
        ));
    }
    n.children = n
        .children
        .into_iter()
        .map(|c| substitute_node(c, params))
        .collect::<SceneResult<_>>()?;
    Ok(n)
}

/// Replaces every `$name` in `value` by its parameter.
fn substitute(value: &str, params: &Params, loc: &super::source::Loc) -> SceneResult<String> {
    if !value.contains('$') {
        return Ok(value.to_string());
    }
    let mut out = String::with_capacity(value.len());
    let mut rest = value;
    while let Some(i) = rest.find('$') {
        out.push_str(&rest[..i]);
        let after = &rest[i + 1..];
        let len = after
            .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .unwrap_or(after.len());
        let name = &after[..len];
        if name.is_empty() {
            out.push('$');
        } else {
            match params.get(name) {
                Some(v) => out.push_str(v),
                None => {
                    return Err(
                        SceneError::at(loc, format!("undefined parameter ${name}")).hint(format!(
                    "define it with -D {name}=VALUE or <default name=\"{name}\" value=\"...\"/>"
                )),
                    )
                }
            }
        }
        rest = &after[len..];
    }
    out.push_str(rest);
    Ok(out)
}

/// Ids are unique, and every `<ref id>` names one of them.
fn check_ids(root: &Node) -> SceneResult<()> {
    let mut ids: HashMap<&str, &Node> = HashMap::new();
    let mut refs = Vec::new();
    fn walk<'a>(
        n: &'a Node,
        ids: &mut HashMap<&'a str, &'a Node>,
        refs: &mut Vec<&'a Node>,
    ) -> SceneResult<()> {
        if n.tag == "ref" {
            refs.push(n);
        } else if let Some(id) = n.attr("id") {
            if let Some(prev) = ids.insert(&id.value, n) {
                let (line, col) = prev.loc.line_col();
                return Err(
                    SceneError::at(&id.loc, format!("duplicate id \"{}\"", id.value)).hint(
                        format!(
                            "it was first used at {}:{line}:{col}; ids must be unique",
                            prev.loc.source.path.display()
                        ),
                    ),
                );
            }
        }
        n.children.iter().try_for_each(|c| walk(c, ids, refs))
    }
    walk(root, &mut ids, &mut refs)?;
    let known: HashSet<&str> = ids.keys().copied().collect();
    for r in refs {
        r.only_attrs(&["id", "name"])?;
        let id = r.required("id")?;
        if !known.contains(id.value.as_str()) {
            let mut names: Vec<&str> = known.iter().copied().collect();
            names.sort_unstable();
            return Err(
                SceneError::at(&id.loc, format!("<ref> to unknown id \"{}\"", id.value)).hint(
                    if names.is_empty() {
                        "no object in this scene has an id".to_string()
                    } else {
                        format!("known ids: {}", names.join(", "))
                    },
                ),
            );
        }
    }
    Ok(())
}
