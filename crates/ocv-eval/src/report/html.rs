//! The report page: templates (files under `templates/`, compiled in) rendered with
//! minijinja from serialisable views; HTML escaping is the engine's (auto-escape).

use minijinja::Environment;
use serde::Serialize;

/// A table: a header row and data rows of text cells.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Table {
    /// Column titles.
    pub header: Vec<String>,
    /// Cells, row by row.
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// The table of a Markdown pipe table (the tables this crate writes; the second line
    /// is the alignment row).
    pub fn from_markdown(md: &str) -> Self {
        let mut lines = md.lines().filter(|l| l.starts_with('|'));
        let cells = |line: &str| -> Vec<String> {
            line.trim_matches('|')
                .split('|')
                .map(|c| c.trim().to_string())
                .collect()
        };
        let header = lines.next().map(cells).unwrap_or_default();
        Self {
            header,
            rows: lines.skip(1).map(cells).collect(),
        }
    }
}

/// An image with its caption.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Figure {
    /// Path relative to `index.html`.
    pub src: String,
    /// Caption (also the alt text).
    pub caption: String,
    /// CSS class: `img`, `crop` or `plot`.
    pub class: &'static str,
}

/// One block of the page's introduction.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct IntroBlock {
    /// A table, or
    pub table: Option<Table>,
    /// a paragraph.
    pub text: String,
}

/// The introduction: Markdown paragraphs separated by blank lines, pipe tables allowed.
pub fn intro_blocks(md: &str) -> Vec<IntroBlock> {
    md.split("\n\n")
        .filter(|p| !p.trim().is_empty())
        .map(|p| {
            if p.trim_start().starts_with('|') {
                IntroBlock {
                    table: Some(Table::from_markdown(p)),
                    text: String::new(),
                }
            } else {
                IntroBlock {
                    table: None,
                    text: p.trim().to_string(),
                }
            }
        })
        .collect()
}

const TEMPLATES: &[(&str, &str)] = &[
    ("index.html", include_str!("templates/index.html")),
    ("scene.html", include_str!("templates/scene.html")),
    ("macros.html", include_str!("templates/macros.html")),
];
/// The page's style sheet.
pub const STYLE: &str = include_str!("templates/style.css");

/// Renders `index.html` from its view (which carries `style`, [`STYLE`]).
pub fn render_index(view: &impl Serialize) -> Result<String, String> {
    let mut env = Environment::new();
    // HTML escaping of & < > " ' only (the engine's default also escapes '/', which makes
    // every image path in the page read `a&#x2f;b.png`).
    env.set_formatter(|out, state, value| {
        let plain = value.is_safe()
            || value.is_none()
            || value.is_undefined()
            || !matches!(state.auto_escape(), minijinja::AutoEscape::Html);
        if plain {
            return minijinja::escape_formatter(out, state, value);
        }
        let text = value.to_string();
        let mut escaped = String::with_capacity(text.len());
        for c in text.chars() {
            match c {
                '&' => escaped.push_str("&amp;"),
                '<' => escaped.push_str("&lt;"),
                '>' => escaped.push_str("&gt;"),
                '"' => escaped.push_str("&quot;"),
                '\'' => escaped.push_str("&#39;"),
                c => escaped.push(c),
            }
        }
        out.write_str(&escaped)
            .map_err(|e| minijinja::Error::new(minijinja::ErrorKind::WriteFailure, e.to_string()))
    });
    for (name, text) in TEMPLATES {
        env.add_template(name, text)
            .map_err(|e| format!("report template {name}: {e}"))?;
    }
    let tmpl = env
        .get_template("index.html")
        .map_err(|e| format!("report template: {e}"))?;
    tmpl.render(minijinja::value::Serde(view))
        .map_err(|e| format!("cannot render the report page: {e}"))
}
