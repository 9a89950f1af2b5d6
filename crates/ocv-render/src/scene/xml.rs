//! Stage 1 of loading: XML text → a tree of located nodes.
//!
//! Every element and attribute keeps its byte offset, so every later stage can point at the
//! exact text an error is about. Comments and whitespace are dropped; stray text is an error.

use std::path::Path;
use std::sync::Arc;

use super::source::{Loc, SceneError, SceneResult, Source};

/// An attribute with the location of its value.
#[derive(Debug, Clone)]
pub struct Attr {
    /// Name.
    pub name: String,
    /// Value.
    pub value: String,
    /// Where the value starts.
    pub loc: Loc,
}

/// An element.
#[derive(Debug, Clone)]
pub struct Node {
    /// Tag name.
    pub tag: String,
    /// Attributes in document order.
    pub attrs: Vec<Attr>,
    /// Child elements.
    pub children: Vec<Node>,
    /// Where the element starts.
    pub loc: Loc,
}

impl Node {
    /// The attribute called `name`.
    pub fn attr(&self, name: &str) -> Option<&Attr> {
        self.attrs.iter().find(|a| a.name == name)
    }

    /// The value of attribute `name`, or an error saying it is missing.
    pub fn required(&self, name: &str) -> SceneResult<&Attr> {
        self.attr(name).ok_or_else(|| {
            SceneError::at(
                &self.loc,
                format!("<{}> needs a \"{name}\" attribute", self.tag),
            )
        })
    }

    /// Errors on attributes other than `allowed`.
    pub fn only_attrs(&self, allowed: &[&str]) -> SceneResult<()> {
        match self
            .attrs
            .iter()
            .find(|a| !allowed.contains(&a.name.as_str()))
        {
            Some(a) => Err(SceneError::at(
                &a.loc,
                format!("unexpected attribute \"{}\" on <{}>", a.name, self.tag),
            )
            .hint(format!("<{}> takes: {}", self.tag, allowed.join(", ")))),
            None => Ok(()),
        }
    }
}

/// Reads and parses `path`. Errors have no location (the caller knows what named the
/// file), except for text that is not UTF-8, which is located at its first bad byte.
pub fn parse_file(path: &Path) -> SceneResult<Node> {
    parse_included(path, None)
}

/// [`parse_file`] for a file read by the `<include>` at `from` (which error messages then
/// name).
pub fn parse_included(path: &Path, from: Option<Loc>) -> SceneResult<Node> {
    let bytes = read_regular_file(path, Some("xml-bytes"), "scene file")?;
    let text = String::from_utf8(bytes).map_err(|e| {
        let good = e.utf8_error().valid_up_to();
        let lossy = String::from_utf8_lossy(e.as_bytes()).into_owned();
        let source = Arc::new(Source {
            path: path.to_path_buf(),
            text: lossy,
            included_from: from.clone(),
        });
        SceneError::at(
            &Loc {
                source,
                offset: good,
            },
            format!("the scene file is not UTF-8 text (bad byte at offset {good})"),
        )
        .hint("save the file as UTF-8 (Mitsuba 3 reads scene files as UTF-8)")
    })?;
    parse_source(path, text, from)
}

/// The size of `path`, which must be a regular file: a folder, a pipe or a device (which
/// would hang or never end) is an error naming `what` the file was meant to be.
pub fn regular_file_len(path: &Path, what: &str) -> Result<u64, String> {
    let meta = std::fs::metadata(path)
        .map_err(|e| format!("cannot read {what} {}: {e}", path.display()))?;
    if meta.is_dir() {
        return Err(format!("{} is a folder, not a {what}", path.display()));
    }
    if !meta.is_file() {
        return Err(format!(
            "{} is not a regular file (a pipe or a device?); ocv reads a {what} only from a file",
            path.display()
        ));
    }
    Ok(meta.len())
}

/// The bytes of `path`, which must be a regular file (not a folder, a FIFO or a device,
/// which would hang or never end), of at most the limit `limit` (if any) bytes. `what`
/// names the file in messages.
pub fn read_regular_file(
    path: &Path,
    limit: Option<&'static str>,
    what: &str,
) -> SceneResult<Vec<u8>> {
    let len = regular_file_len(path, what).map_err(SceneError::new)?;
    if let Some(limit) = limit {
        super::limits::check(limit, len).map_err(|e| {
            SceneError::limit(None, &format!("{} has too many bytes", path.display()), &e)
        })?;
    }
    std::fs::read(path)
        .map_err(|e| SceneError::new(format!("cannot read {what} {}: {e}", path.display())))
}

/// Parses `text` as the contents of `path`.
pub fn parse_str(path: &Path, text: String) -> SceneResult<Node> {
    parse_source(path, text, None)
}

fn parse_source(path: &Path, text: String, from: Option<Loc>) -> SceneResult<Node> {
    let source = Arc::new(Source {
        path: path.to_path_buf(),
        text,
        included_from: from,
    });
    let doc = roxmltree::Document::parse(&source.text).map_err(|e| {
        let pos = e.pos();
        let offset = offset_of(&source.text, pos.row as usize, pos.col as usize);
        SceneError::at(
            &Loc {
                source: source.clone(),
                offset,
            },
            format!("malformed XML: {e}"),
        )
    })?;
    let max_depth = super::limits::current().xml_depth;
    convert(doc.root_element(), &source, 1, max_depth)
}

fn offset_of(text: &str, row: usize, col: usize) -> usize {
    let mut offset = 0;
    for (i, line) in text.split_inclusive('\n').enumerate() {
        if i + 1 == row {
            return offset
                + line
                    .char_indices()
                    .nth(col.saturating_sub(1))
                    .map_or(line.len(), |(b, _)| b);
        }
        offset += line.len();
    }
    text.len()
}

fn convert(
    n: roxmltree::Node<'_, '_>,
    source: &Arc<Source>,
    depth: u64,
    max_depth: u64,
) -> SceneResult<Node> {
    let loc = |offset| Loc {
        source: source.clone(),
        offset,
    };
    if depth > max_depth {
        let e = super::limits::Exceeded {
            name: "xml-depth",
            limit: max_depth,
            amount: None,
        };
        return Err(SceneError::limit(
            Some(&loc(n.range().start)),
            "elements nested too deeply",
            &e,
        ));
    }
    let mut children = Vec::new();
    for c in n.children() {
        if c.is_element() {
            children.push(convert(c, source, depth + 1, max_depth)?);
        } else if c.is_text() && c.text().is_some_and(|t| !t.trim().is_empty()) {
            return Err(
                SceneError::at(&loc(c.range().start), "unexpected text in a scene file")
                    .hint("scene values go in attributes, e.g. <float name=\"fov\" value=\"45\"/>"),
            );
        }
    }
    Ok(Node {
        tag: n.tag_name().name().to_string(),
        attrs: n
            .attributes()
            .map(|a| Attr {
                name: a.name().to_string(),
                value: a.value().to_string(),
                loc: loc(a.range_value().start),
            })
            .collect(),
        children,
        loc: loc(n.range().start),
    })
}
