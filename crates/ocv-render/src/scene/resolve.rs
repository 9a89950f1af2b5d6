//! Stage 2 of loading: defaults, `$name` substitution, includes, file names and id/ref
//! checks.
//!
//! The output is the same node tree with `<default>`, `<include>` and `<path>` gone, every
//! attribute value substituted, every resource file name (`<string name="filename">`)
//! made absolute as Mitsuba 3's file resolver finds it, and every `<ref id>` known to
//! point at an object with that id.
//!
//! File names follow Mitsuba 3's `FileResolver` (checked against Mitsuba 3.x on nested
//! fragments): the search path holds the main scene file's folder and the working
//! directory; a `<path value="..."/>` in the main file puts a folder (relative ones are
//! found through the search path) in front. An `<include>` is found through the search
//! path with the including file's folder in front; while the included file is read its
//! own folder (and its own `<path>` tags) are in front for the includes *it* makes, but
//! not for its meshes and textures: those are found, as Mitsuba finds them when it
//! instantiates the objects after parsing, through the main file's search path. Where
//! Mitsuba would fail, a name relative to the file that holds it is tried last (what
//! `ocv` did before).

use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};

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
    super::upgrade::parse_version(root.required("version")?)?;
    let mut root = root;
    super::upgrade::upgrade_file(&mut root)?;
    let mut params = overrides.clone();
    let mut stack = vec![canonical(&root)];
    let mut out = Node {
        children: Vec::new(),
        ..root.clone()
    };
    // Absolute, so that the names made from them do not depend on the file they sit in.
    let main_dir = root.loc.dir();
    let main_dir = std::path::absolute(main_dir).unwrap_or_else(|_| main_dir.to_path_buf());
    let mut search = vec![main_dir];
    if let Ok(cwd) = std::env::current_dir() {
        search.push(cwd);
    }
    resolve_children(
        root.children,
        &mut params,
        overrides,
        &mut stack,
        &mut out.children,
        &mut search,
    )?;
    for c in &mut out.children {
        resolve_filenames(c, &search);
    }
    check_ids(&out)?;
    super::instance::expand(&mut out)?;
    Ok(out)
}

/// The first existing `search[i]/name` (`name` itself when absolute).
fn find_in(search: &[PathBuf], name: &str) -> Option<PathBuf> {
    let p = Path::new(name);
    if p.is_absolute() {
        return p.exists().then(|| p.to_path_buf());
    }
    search.iter().map(|d| d.join(p)).find(|c| c.exists())
}

/// Every `<string name="filename">` below `n` made absolute through `search` (Mitsuba's
/// rule), else relative to the file that holds it; a name found nowhere is left
/// relative to the main file's folder, where the error about it then points.
fn resolve_filenames(n: &mut Node, search: &[PathBuf]) {
    if n.tag == "string" && n.attr("name").is_some_and(|a| a.value == "filename") {
        let dir = n.loc.dir().to_path_buf();
        if let Some(v) = n.attrs.iter_mut().find(|a| a.name == "value") {
            let found = find_in(search, &v.value)
                .or_else(|| find_in(std::slice::from_ref(&dir), &v.value))
                .unwrap_or_else(|| search[0].join(&v.value));
            v.value = found.display().to_string();
        }
    }
    for c in &mut n.children {
        resolve_filenames(c, search);
    }
}

/// The folders searched, for messages.
fn searched(search: &[PathBuf]) -> String {
    search
        .iter()
        .map(|d| d.display().to_string())
        .collect::<Vec<_>>()
        .join(", ")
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
    search: &mut Vec<PathBuf>,
) -> SceneResult<()> {
    for child in children {
        match child.tag.as_str() {
            "path" => {
                child.only_attrs(&["value"])?;
                let attr = child.required("value")?;
                let name = substitute(&attr.value, params, &attr.loc)?;
                let dir = find_in(search, &name)
                    .filter(|d| d.is_dir())
                    .ok_or_else(|| {
                        SceneError::at(&attr.loc, format!("no folder \"{name}\" to search")).hint(
                            format!("a relative <path> is looked up in {}", searched(search)),
                        )
                    })?;
                search.insert(0, std::path::absolute(&dir).unwrap_or(dir));
            }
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
                let path = find_in(search, &name).ok_or_else(|| {
                    SceneError::at(
                        &attr.loc,
                        format!("cannot include \"{name}\": no such file"),
                    )
                    .hint(format!(
                        "include paths are looked up (as by Mitsuba 3) in {}",
                        searched(search)
                    ))
                })?;
                let canon = std::fs::canonicalize(&path).map_err(|e| {
                    SceneError::at(&attr.loc, format!("cannot include {}: {e}", path.display()))
                })?;
                if stack.contains(&canon) {
                    return Err(SceneError::at(
                        &attr.loc,
                        format!("include cycle: {} includes itself", canon.display()),
                    )
                    .hint("remove the <include> that leads back to a file already being read"));
                }
                let mut included = parse_file(&path)?;
                super::upgrade::upgrade_file(&mut included)?;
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
                // The included file's folder leads its own includes' search.
                let mut inner = search.clone();
                let dir = included.loc.dir();
                inner.insert(
                    0,
                    std::path::absolute(dir).unwrap_or_else(|_| dir.to_path_buf()),
                );
                resolve_children(included.children, params, overrides, stack, out, &mut inner)?;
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
    if n.tag == "default" || n.tag == "include" || n.tag == "path" {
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
