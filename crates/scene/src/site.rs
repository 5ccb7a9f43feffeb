//! [`Site`]: a place in a scene's source (file, line, column and the line's
//! text), shown as errors are (`file:line:col: message`, the line, a caret);
//! and [`Sites`]: where the script gave the parts of what it built, so that
//! what is found wrong later with the built scene as a whole (a camera inside a
//! shape, a material no part shows) can point at the call that set it.
//!
//! Rejected: a site on every node of the field, which would carry a file name
//! through every shape the script builds (and every tape) for the few warnings
//! that are about one call. The calls that set a scene's camera and settings
//! are kept on the scene value; a `.material(..)` call's, and that of every
//! call that returns a new part steeper than
//! [`STEEP_PART`](sdfray_field::STEEP_PART), by the identity of the part, in
//! the run's state (a small entry per such call: 200 000 calls on a steep part
//! hold about 20 MB); only the ones the built scene holds become [`Site`]s,
//! when the script has run.

use crate::error::visible;
use rhai::Position;
use std::collections::BTreeMap;
use std::fmt;

/// Where a binding was called: the file as Rhai names it (`None`: the scene
/// file), Rhai's position and the binding's name. It becomes a [`Site`], with
/// the line's text, once the script has run.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct CallSite {
    pub file: Option<String>,
    pub pos: Position,
    pub name: &'static str,
}

/// Whether a call of `name` stands at column `col` (from 1) of `line`, where
/// Rhai places it: the name, then its `(` (so not a mention in a comment).
pub(crate) fn names_at(line: &str, col: usize, name: &str) -> bool {
    from_col(line, col)
        .and_then(|rest| rest.strip_prefix(name))
        .is_some_and(|after| after.trim_start().starts_with('('))
}

/// `line` from column `col` (from 1, in characters, as Rhai counts), if it has one.
pub(crate) fn from_col(line: &str, col: usize) -> Option<&str> {
    col.checked_sub(1).and_then(|k| line.char_indices().nth(k)).map(|(i, _)| &line[i..])
}

/// A place in a scene file (or a file it imports).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Site {
    /// The file, as given (the scene file, or the imported file the place is in).
    pub file: String,
    /// Line, from 1 (0: no position).
    pub line: usize,
    /// Column, from 1 (0: no position).
    pub col: usize,
    /// The source line, if known.
    pub source_line: Option<String>,
}

impl Site {
    /// `file:line:col` (or just the file when there is no position).
    pub fn location(&self) -> String {
        if self.line > 0 { format!("{}:{}:{}", self.file, self.line, self.col) } else { self.file.clone() }
    }

    /// `message` placed here: `file:line:col: message`, then the source line
    /// with a caret under the column, as [`SceneError`](crate::SceneError)s print.
    pub fn show(&self, message: &str) -> String {
        Shown { site: self, message }.to_string()
    }
}

/// Where the script gave the parts of what it built. What it never set (the
/// march settings, where no `.settings(..)` set them) has no site.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Sites {
    /// The `scene(..)` or `figure(..)` call that made it, or the end of the
    /// script for a bare shape.
    pub made: Option<Site>,
    /// The last `.camera(..)` call on it (a figure's: its last `.view(..)`);
    /// for the default camera or view, where the scene or figure was made.
    pub camera: Option<Site>,
    /// The last `.settings(..)` call on it that set `march`.
    pub march: Option<Site>,
    /// The call that made the part that makes the field steep (its
    /// [`Sdf::steep_part`](sdfray_field::Sdf::steep_part) above
    /// [`STEEP_PART`](sdfray_field::STEEP_PART)), if it is.
    pub steep: Option<Site>,
    /// Each material tag that a part of the built field carries: the
    /// `.material(..)` call that made the first such part (leftmost in the
    /// field). A tag set with `scene.material(tag, ..)` is placed where a shape
    /// took it, not there.
    pub tags: BTreeMap<u32, Site>,
    /// Each tag given a material with `scene.material(tag, ..)` that no part of
    /// the built field carries (the material shows nowhere): the first such call.
    pub unused: BTreeMap<u32, Site>,
}

/// Rhai's position as a line and column from 1 (a line without a column: its
/// first; no position: 0 and 0).
pub(crate) fn line_col(pos: Position) -> (usize, usize) {
    match (pos.line(), pos.position()) {
        (Some(l), Some(c)) => (l, c),
        (Some(l), None) => (l, 1),
        _ => (0, 0),
    }
}

/// Line `line` (from 1) of a file of `lines`, as a message shows it. A position
/// just past a final newline is the empty line at the end of the file, where a
/// parse error at the end of the text points.
pub(crate) fn source_line(lines: &[&str], line: usize) -> Option<String> {
    match line.checked_sub(1).map(|i| lines.get(i)) {
        Some(Some(l)) => Some(l.trim_end().to_string()),
        Some(None) if line == lines.len() + 1 => Some(String::new()),
        _ => None,
    }
}

/// The most characters of the source line a message shows.
const EXCERPT: usize = 120;

/// A message at a site, as shown.
pub(crate) struct Shown<'a> {
    pub site: &'a Site,
    pub message: &'a str,
}

impl fmt::Display for Shown<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = self.site;
        write!(f, "{}: {}", visible(&s.location()), visible(self.message))?;
        if let Some(src) = &s.source_line {
            let src = &visible(src);
            let num = s.line.to_string();
            let pad = " ".repeat(num.len());
            // a long line is cut to a window around the caret, marked by ellipses
            let chars: Vec<char> = src.chars().collect();
            let at = s.col.saturating_sub(1).min(chars.len());
            let from = at.saturating_sub(EXCERPT / 2);
            let to = (from + EXCERPT).min(chars.len());
            let (open, close) = (if from > 0 { "…" } else { "" }, if to < chars.len() { "…" } else { "" });
            let shown: String = chars[from..to].iter().collect();
            // keep tabs so that the caret lines up under the same characters, and
            // pad each other one by the columns a terminal gives it (two for 日,
            // none for a combining accent)
            let lead: String = open
                .chars()
                .chain(chars[from..at].iter().copied())
                .map(|c| match c {
                    '\t' => "\t".to_string(),
                    c => " ".repeat(unicode_width::UnicodeWidthChar::width(c).unwrap_or(1)),
                })
                .collect();
            write!(f, "\n {num} | {open}{shown}{close}\n {pad} | {lead}^")?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_call_is_its_name_and_its_parenthesis() {
        use super::names_at;
        assert!(names_at("s.material(4)", 3, "material"));
        assert!(names_at("s.material (4)", 3, "material"));
        assert!(names_at("日本 s.material(4)", 6, "material"));
        assert!(!names_at("// material 4", 4, "material"));
        assert!(!names_at("s.materials(4)", 3, "material"));
        assert!(!names_at("s.mat", 3, "material"));
        assert!(!names_at("s", 9, "material"));
        assert!(!names_at("s.material(4)", 0, "material"));
    }
}
