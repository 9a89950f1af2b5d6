//! Source files, locations in them, and scene errors that point at the offending text.

use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A loaded text file.
#[derive(Debug)]
pub struct Source {
    /// Path as given (for messages).
    pub path: PathBuf,
    /// Its text.
    pub text: String,
    /// The `<include>` that read it (`None` for the main file).
    pub included_from: Option<Loc>,
}

/// A byte offset in a source file.
#[derive(Debug, Clone)]
pub struct Loc {
    /// The file.
    pub source: Arc<Source>,
    /// Byte offset.
    pub offset: usize,
}

impl Loc {
    /// `file:line:col`.
    pub fn position(&self) -> String {
        let (line, col) = self.line_col();
        format!("{}:{line}:{col}", self.source.path.display())
    }

    /// 1-based line and column (in characters).
    pub fn line_col(&self) -> (usize, usize) {
        let text = &self.source.text;
        let off = self.offset.min(text.len());
        let before = &text[..floor_char_boundary(text, off)];
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        let col = before[line_start..].chars().count() + 1;
        (line, col)
    }

    /// The text of the line holding this location.
    pub fn line_text(&self) -> &str {
        let text = &self.source.text;
        let off = floor_char_boundary(text, self.offset.min(text.len()));
        let start = text[..off].rfind('\n').map_or(0, |i| i + 1);
        let end = text[off..].find('\n').map_or(text.len(), |i| off + i);
        text[start..end].trim_end_matches('\r')
    }

    /// The directory of the file (for relative paths inside it).
    pub fn dir(&self) -> &Path {
        self.source.path.parent().unwrap_or_else(|| Path::new(""))
    }
}

fn floor_char_boundary(s: &str, mut i: usize) -> usize {
    while i > 0 && !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// An error in a scene description: what, where (file:line:col with an excerpt), and how
/// to fix it.
#[derive(Debug, Clone)]
pub struct SceneError {
    /// What is wrong.
    pub message: String,
    /// Where, when known.
    pub loc: Option<Loc>,
    /// How to fix it.
    pub hint: Option<String>,
    /// Context, innermost first (e.g. the `<include>`s that led to the file).
    pub notes: Vec<String>,
}

impl SceneError {
    /// An error at `loc`.
    pub fn at(loc: &Loc, message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
            loc: Some(loc.clone()),
            hint: None,
            notes: Vec::new(),
        }
    }
    /// An error with no location (e.g. a file that cannot be read).
    pub fn new(message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
            loc: None,
            hint: None,
            notes: Vec::new(),
        }
    }
    /// Adds a hint.
    pub fn hint(mut self, hint: impl Into<String>) -> Self {
        self.hint = Some(hint.into());
        self
    }

    /// Adds a note of context (printed after the hint, in the order added).
    pub fn note(mut self, note: impl Into<String>) -> Self {
        self.notes.push(note.into());
        self
    }

    /// An amount over one of the [`super::limits`] at `loc`: `what` says what was counted.
    pub fn limit(loc: Option<&Loc>, what: &str, e: &super::limits::Exceeded) -> Self {
        let message = format!("{what}: {e}");
        match loc {
            Some(loc) => Self::at(loc, message),
            None => Self::new(message),
        }
        .hint(e.hint())
    }
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.loc {
            Some(loc) => {
                let (line, col) = loc.line_col();
                writeln!(
                    f,
                    "{}:{line}:{col}: {}",
                    loc.source.path.display(),
                    self.message
                )?;
                let text = loc.line_text();
                let gutter = line.to_string().len();
                writeln!(f, "{:gutter$} |", "")?;
                writeln!(f, "{line} | {text}")?;
                let pad: String = text
                    .chars()
                    .take(col.saturating_sub(1))
                    .map(|c| if c == '\t' { '\t' } else { ' ' })
                    .collect();
                write!(f, "{:gutter$} | {pad}^", "")?;
            }
            None => write!(f, "{}", self.message)?,
        }
        if let Some(h) = &self.hint {
            write!(f, "\n  hint: {h}")?;
        }
        for n in &self.notes {
            write!(f, "\n  note: {n}")?;
        }
        // The chain of <include>s that led to the file.
        let mut from = self
            .loc
            .as_ref()
            .and_then(|l| l.source.included_from.clone());
        while let Some(l) = from {
            write!(f, "\n  note: in the file included at {}", l.position())?;
            from = l.source.included_from.clone();
        }
        Ok(())
    }
}

impl std::error::Error for SceneError {}

/// Result of scene loading.
pub type SceneResult<T> = Result<T, SceneError>;
