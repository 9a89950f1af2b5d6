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
use super::xml::{parse_included, Node};

/// Scene parameters (`-D name=value` and `<default>`s).
pub type Params = HashMap<String, String>;

/// Resolves the root `<scene>` of a parsed file; with `strict`, a parameter of
/// `overrides` that no `$name` uses is an error.
pub fn resolve(root: Node, overrides: &Params, strict: bool) -> SceneResult<Node> {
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
    let mut walk = Walk {
        params: overrides.clone(),
        overrides,
        stack: vec![canonical(&root)],
        includes: 0,
        used: HashSet::new(),
    };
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
    walk.children(root.children, &mut out.children, &mut search)?;
    // A -D that no $name uses is most likely misspelt (Mitsuba would ignore it silently).
    let mut unused: Vec<&String> = overrides
        .keys()
        .filter(|k| !walk.used.contains(*k))
        .collect();
    unused.sort();
    if let Some(k) = unused.first().filter(|_| strict) {
        let mut known: Vec<&String> = walk.used.iter().collect();
        known.sort();
        return Err(SceneError::at(
            &root.loc,
            format!("-D {k}=... is not used: no ${k} in the scene"),
        )
        .hint(if known.is_empty() {
            "this scene uses no $parameters".to_string()
        } else {
            format!(
                "the scene uses: {}",
                known
                    .iter()
                    .map(|k| format!("${k}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        }));
    }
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

/// The state of one resolution: parameters so far, the files being read, the includes
/// read.
struct Walk<'o> {
    params: Params,
    overrides: &'o Params,
    /// Canonical paths of the files being read, outermost first (for cycles).
    stack: Vec<PathBuf>,
    /// Files read through `<include>` so far.
    includes: u64,
    /// The parameters some `$name` used.
    used: HashSet<String>,
}

impl Walk<'_> {
    fn children(
        &mut self,
        children: Vec<Node>,
        out: &mut Vec<Node>,
        search: &mut Vec<PathBuf>,
    ) -> SceneResult<()> {
        for child in children {
            match child.tag.as_str() {
                "path" => {
                    child.only_attrs(&["value"])?;
                    let attr = child.required("value")?;
                    let name = self.substitute(&attr.value, &attr.loc)?;
                    let dir = find_in(search, &name)
                        .filter(|d| d.is_dir())
                        .ok_or_else(|| {
                            SceneError::at(&attr.loc, format!("no folder \"{name}\" to search"))
                                .hint(format!(
                                    "a relative <path> is looked up in {}",
                                    searched(search)
                                ))
                        })?;
                    search.insert(0, std::path::absolute(&dir).unwrap_or(dir));
                }
                "default" => {
                    child.only_attrs(&["name", "value"])?;
                    if let Some(c) = child.children.first() {
                        return Err(SceneError::at(
                            &c.loc,
                            format!("<{}> inside <default>, which holds no elements", c.tag),
                        )
                        .hint("write <default name=\"...\" value=\"...\"/> and put the element after it"));
                    }
                    let name = child.required("name")?;
                    let value = child.required("value")?;
                    if !self.overrides.contains_key(&name.value) {
                        let v = self.substitute(&value.value, &value.loc)?;
                        self.params.insert(name.value.clone(), v);
                    }
                }
                "include" => self.include(&child, out, search)?,
                _ => out.push(self.substitute_node(child)?),
            }
        }
        Ok(())
    }

    fn include(
        &mut self,
        child: &Node,
        out: &mut Vec<Node>,
        search: &[PathBuf],
    ) -> SceneResult<()> {
        child.only_attrs(&["filename"])?;
        if let Some(c) = child.children.first() {
            return Err(SceneError::at(
                &c.loc,
                format!("<{}> inside <include>, which holds no elements", c.tag),
            ));
        }
        let attr = child.required("filename")?;
        let name = self.substitute(&attr.value, &attr.loc)?;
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
        if self.stack.contains(&canon) {
            return Err(SceneError::at(
                &attr.loc,
                format!("include cycle: {} includes itself", canon.display()),
            )
            .hint("remove the <include> that leads back to a file already being read"));
        }
        self.includes += 1;
        super::limits::check("includes", self.includes)
            .map_err(|e| SceneError::limit(Some(&attr.loc), "too many files included", &e))?;
        // An error in the included file (or in reading it) says which <include> led there.
        // (A located error names the chain itself: its file records its <include>.)
        let from = |e: SceneError| {
            match e.loc {
            Some(_) => e,
            None => SceneError {
                loc: Some(attr.loc.clone()),
                message: format!("cannot include \"{name}\": {}", e.message),
                ..e
            }
            .hint("include paths are relative to the including file's folder (then as Mitsuba 3 looks them up)"),
        }
        };
        let mut included = parse_included(&path, Some(attr.loc.clone())).map_err(from)?;
        super::upgrade::upgrade_file(&mut included).map_err(from)?;
        if included.tag != "scene" {
            return Err(from(SceneError::at(
                &included.loc,
                format!(
                    "an included file must have <scene> as its root, not <{}>",
                    included.tag
                ),
            )));
        }
        self.stack.push(canon);
        // The included file's folder leads its own includes' search.
        let mut inner = search.to_vec();
        let dir = included.loc.dir();
        inner.insert(
            0,
            std::path::absolute(dir).unwrap_or_else(|_| dir.to_path_buf()),
        );
        self.children(included.children, out, &mut inner)
            .map_err(from)?;
        self.stack.pop();
        Ok(())
    }
}

impl Walk<'_> {
    fn substitute_node(&mut self, mut n: Node) -> SceneResult<Node> {
        for a in &mut n.attrs {
            a.value = self.substitute(&a.value, &a.loc)?;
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
            .map(|c| self.substitute_node(c))
            .collect::<SceneResult<_>>()?;
        Ok(n)
    }

    /// Replaces every `$name` in `value` by its parameter.
    fn substitute(&mut self, value: &str, loc: &super::source::Loc) -> SceneResult<String> {
        if !value.contains('$') {
            return Ok(value.to_string());
        }
        let max = super::limits::current().value_bytes;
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
                match self.params.get(name) {
                    Some(v) => {
                        self.used.insert(name.to_string());
                        let len = (out.len() + v.len()) as u64;
                        if len > max {
                            let e = super::limits::Exceeded {
                                name: "value-bytes",
                                limit: max,
                                amount: Some(len),
                            };
                            return Err(SceneError::limit(
                                Some(loc),
                                "the value grows too long by $name substitution",
                                &e,
                            ));
                        }
                        out.push_str(v);
                    }
                    None => {
                        return Err(SceneError::at(loc, format!("undefined parameter ${name}"))
                            .hint(format!(
                        "define it with -D {name}=VALUE or <default name=\"{name}\" value=\"...\"/>"
                    )))
                    }
                }
            }
            rest = &after[len..];
        }
        out.push_str(rest);
        Ok(out)
    }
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
