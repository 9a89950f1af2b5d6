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

/// Reads and parses `path`.
pub fn parse_file(path: &Path) -> SceneResult<Node> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        SceneError::new(format!("cannot read scene file {}: {e}", path.display()))
            .hint("check the path; relative paths are relative to the current directory")
    })?;
    parse_str(path, text)
}

/// Parses `text` as the contents of `path`.
pub fn parse_str(path: &Path, text: String) -> SceneResult<Node> {
    let source = Arc::new(Source {
        path: path.to_path_buf(),
        text,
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
    convert(doc.root_element(), &source)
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

fn convert(n: roxmltree::Node<'_, '_>, source: &Arc<Source>) -> SceneResult<Node> {
    let loc = |offset| Loc {
        source: source.clone(),
        offset,
    };
    let mut children = Vec::new();
    for c in n.children() {
        if c.is_element() {
            children.push(convert(c, source)?);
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
