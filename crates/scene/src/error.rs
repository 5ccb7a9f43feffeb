//! [`SceneError`]: one diagnostic with its place, `file:line:col: message`, the
//! offending source line and a caret; and the translation of Rhai's errors into
//! such diagnostics.
//!
//! Rhai's own messages are written for embedders ("Function not found: sphree
//! (f32)"); a scene author needs the nearest valid name, the expected arguments,
//! and the limit that stopped the script. So every Rhai error is mapped here, and
//! errors raised inside a function or an imported module are reported where they
//! happened, in the file where they happened. Rejected: passing Rhai's `Display`
//! through with a prefix, which puts positions in parentheses at the end, capital
//! letters first, and internal type names (`&str | ImmutableString | String`) in
//! the middle.

use crate::engine::{STOP_CANCELLED, STOP_OPERATIONS, STOP_SECONDS};
use crate::limits::{Limit, Limits};
use crate::site::{Shown, Site};
use crate::state::ScriptFn;
use crate::table::{self, Func};
use crate::values::describe_type;
use rhai::{EvalAltResult, ParseErrorType, Position};
use std::fmt;
use std::path::{Path, PathBuf};

/// What went wrong, broadly.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorKind {
    /// The file could not be read.
    Io,
    /// The source does not parse.
    Syntax,
    /// An unknown function or variable.
    Unknown,
    /// Wrong argument types or counts.
    Arguments,
    /// A value out of its valid range (negative radius, NaN, zero scale, …).
    Value,
    /// A resource limit stopped the script: the one of [`Limits`] named, or a
    /// fixed bound (a line's length, the imports, the variables) for `None`.
    ///
    /// ```
    /// use sdfray_scene::{ErrorKind, Limit, Limits, Options, load_str};
    /// let limits = Limits { operations: 1000, ..Limits::default() };
    /// let e = load_str("spin.rhai", "loop {}", &Options { limits, ..Options::default() }).unwrap_err();
    /// assert_eq!(e.kind, ErrorKind::Limit(Some(Limit::Operations)));
    /// assert!(e.message.ends_with(&Limit::Operations.raise()));
    /// ```
    Limit(Option<Limit>),
    /// An `import` that is not allowed or not found.
    Import,
    /// Any other run-time error (a `throw`, an index out of bounds, …).
    Runtime,
    /// The caller stopped the run ([`crate::Options::cancel`]).
    Cancelled,
}

/// A diagnostic: where (file, 1-based line and column; 0 when unknown) and why.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SceneError {
    /// The file, as given (the scene file, or the imported file the error is in).
    pub file: String,
    /// Line, from 1 (0: no position).
    pub line: usize,
    /// Column, from 1 (0: no position).
    pub col: usize,
    /// The message: lowercase, no trailing period.
    pub message: String,
    /// The source line the error points at, if known.
    pub source_line: Option<String>,
    /// What kind of error.
    pub kind: ErrorKind,
    /// Every file read before the error, and an import that was missing (for
    /// `--watch`: creating it is a change).
    pub files: Vec<PathBuf>,
    /// For an error inside a script function or an imported file, the calls
    /// (and imports) that led there, innermost first.
    pub trail: Vec<Called>,
}

/// One step of a [`SceneError`]'s trail: the function (or imported file) the
/// error is in, and where it was called (imported) from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Called {
    /// The function's name (as called: `parts::ball`), a closure's parameters
    /// between bars (`|x|`: the variables it uses from outside come first), or
    /// the imported file.
    pub what: String,
    /// Whether `what` is an imported file (else a function).
    pub import: bool,
    /// The file of the call.
    pub file: String,
    /// Line of the call, from 1.
    pub line: usize,
    /// Column of the call, from 1.
    pub col: usize,
    /// How many times this call repeats, nested, in a recursion (with the
    /// calls beside it that repeat with it): 1 but for those.
    pub times: usize,
}

impl fmt::Display for Called {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let at = format!("{}:{}:{}", self.file, self.line, self.col);
        if self.import {
            write!(f, "in {}, imported at {}", visible(&self.what), visible(&at))
        } else {
            let closure = if self.what.starts_with('|') { "the closure " } else { "" };
            write!(f, "in {closure}`{}`, called at {}", visible(&self.what), visible(&at))?;
            if self.times > 1 {
                write!(f, " ({} nested calls)", self.times)?;
            }
            Ok(())
        }
    }
}

/// A call on the debugger's stack (see [`crate::locate`]).
pub(crate) struct Frame {
    /// The function called.
    pub name: String,
    /// The file Rhai names for the call.
    pub source: Option<String>,
    /// Where the call is.
    pub pos: Position,
}

/// Why a script given as a string cannot `import`.
pub(crate) const IMPORT_WITHOUT_FILE: &str = "import needs a scene file (this script was not loaded from a file)";

impl SceneError {
    pub(crate) fn new(file: &str, kind: ErrorKind, message: impl Into<String>) -> SceneError {
        SceneError {
            file: file.to_string(),
            line: 0,
            col: 0,
            message: message.into(),
            source_line: None,
            kind,
            files: Vec::new(),
            trail: Vec::new(),
        }
    }

    /// `file:line:col` (or just the file when there is no position).
    pub fn location(&self) -> String {
        self.site().location()
    }

    /// Where the error is, as a [`Site`].
    pub fn site(&self) -> Site {
        Site { file: self.file.clone(), line: self.line, col: self.col, source_line: self.source_line.clone() }
    }
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        Shown { site: &self.site(), message: &self.message }.fmt(f)?;
        // (a long trail, a chain of hundreds of imports, shows its ends: the
        // innermost steps and the outermost; `trail` holds them all)
        let n = self.trail.len();
        for (i, c) in self.trail.iter().enumerate() {
            if n > 2 * TRAIL_ENDS && (TRAIL_ENDS..n - TRAIL_ENDS).contains(&i) {
                if i == TRAIL_ENDS {
                    write!(f, "\n = … {} more", n - 2 * TRAIL_ENDS)?;
                }
                continue;
            }
            write!(f, "\n = {c}")?;
        }
        Ok(())
    }
}

impl std::error::Error for SceneError {}

/// How many steps of a long trail are shown at each end.
const TRAIL_ENDS: usize = 8;

/// `s` safe to print on a terminal: each control character other than a tab
/// becomes one visible character (its control picture, `␀` for NUL, or `�`), so
/// a caret under it still lines up; so does each bidirectional control (which
/// would reorder the rest of the line as the terminal shows it).
pub(crate) fn visible(s: &str) -> std::borrow::Cow<'_, str> {
    let shown = |c: char| match c {
        '\t' => c,
        '\0'..='\x1f' => char::from_u32(0x2400 + c as u32).unwrap_or('\u{fffd}'),
        '\x7f' => '\u{2421}',
        c if c.is_control() => '\u{fffd}',
        // (and the line and paragraph separators, which end a terminal's line)
        '\u{061c}' | '\u{200e}' | '\u{200f}' | '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}' => '\u{fffd}',
        '\u{2028}' | '\u{2029}' => '\u{fffd}',
        c => c,
    };
    if s.chars().all(|c| shown(c) == c) { s.into() } else { s.chars().map(shown).collect::<String>().into() }
}

/// The position just after the last character before `pos` that is not
/// whitespace, when that is on an earlier line (else `pos` itself).
fn after_last_token(text: &str, pos: Position) -> Position {
    let (Some(line), Some(col)) = (pos.line(), pos.position()) else { return pos };
    let lines: Vec<&str> = text.lines().collect();
    if line == 0 || line > lines.len() {
        return pos;
    }
    // only if nothing but whitespace stands before `pos` on its own line
    if !lines[line - 1].chars().take(col.saturating_sub(1)).all(char::is_whitespace) {
        return pos;
    }
    // (blank lines and comment lines are skipped)
    (0..line - 1)
        .rev()
        .find_map(|l| {
            // (a trailing `//` comment is not the statement: the `;` goes before it)
            let code = lines[l].find("//").map_or(lines[l], |i| &lines[l][..i]);
            let t = code.trim_end();
            if t.is_empty() { None } else { position(l + 1, t.chars().count() + 1) }
        })
        .unwrap_or(pos)
}

/// `text` up to the character at `pos` (line and column from 1), if `pos` is in it.
fn text_before(text: &str, pos: Position) -> Option<&str> {
    let (line, col) = (pos.line()?, pos.position()?);
    let start: usize = text.split_inclusive('\n').take(line.saturating_sub(1)).map(str::len).sum();
    let rest = text.get(start..)?;
    let within = rest.char_indices().nth(col.saturating_sub(1)).map_or(rest.len(), |(i, _)| i);
    text.get(..start + within)
}

/// The bracket a closing one closes.
fn opener(close: char) -> Option<char> {
    match close {
        ')' => Some('('),
        ']' => Some('['),
        '}' => Some('{'),
        _ => None,
    }
}

/// Where the innermost `open` bracket (`(`, `[` or `{`) still open at the end of
/// `text` stands, as (line, column) from 1; strings, characters and comments are
/// skipped, and a backtick string's `${ }` parts are read as code. A missing
/// closer is found at the end of the file, where the caret helps nobody: the
/// opener is where the fix goes.
fn unclosed(text: &str, open: char) -> Option<(usize, usize)> {
    open_at_end(text).0.iter().rev().find(|t| t.0 == open).map(|t| (t.1, t.2))
}

/// An open bracket, its line and column, and `true` for the `{` of a `${`.
type Bracket = (char, usize, usize, bool);

/// What is still open at the end of `text`: the brackets, innermost last; and a
/// block comment.
fn open_at_end(text: &str) -> (Vec<Bracket>, Option<(usize, usize)>) {
    // each open bracket with its position; `true` for the `{` of a `${`, whose
    // `}` goes back into its backtick string
    let mut stack: Vec<Bracket> = Vec::new();
    let mut comment = None;
    let mut cur = Cursor { chars: text.chars().peekable(), line: 1, col: 0 };
    while let Some((c, l, k)) = cur.next() {
        match c {
            // a string or character: up to its unescaped end
            '"' | '\'' => {
                while let Some((d, _, _)) = cur.next() {
                    if d == '\\' {
                        cur.next();
                    } else if d == c {
                        break;
                    }
                }
            }
            // a raw string `#"…"#`, with as many `#` at its end as at its start
            '#' if matches!(cur.chars.peek(), Some('#' | '"')) => cur.raw_string(),
            '`' => {
                if let Some((l, k)) = cur.template() {
                    stack.push(('{', l, k, true));
                }
            }
            '/' if cur.chars.peek() == Some(&'/') => {
                while cur.chars.peek().is_some_and(|&d| d != '\n') {
                    cur.next();
                }
            }
            '/' if cur.chars.peek() == Some(&'*') => {
                cur.next();
                if !skip_block_comment(|| cur.next().map(|t| t.0)) {
                    comment = Some((l, k));
                }
            }
            '(' | '[' | '{' => stack.push((c, l, k, false)),
            ')' | ']' | '}' if stack.last().is_some_and(|t| Some(t.0) == opener(c)) => {
                // the end of a `${ }` goes on with the rest of its string
                if stack.pop().is_some_and(|t| t.3)
                    && let Some((l, k)) = cur.template()
                {
                    stack.push(('{', l, k, true));
                }
            }
            _ => {}
        }
    }
    (stack, comment)
}

/// Read past the rest of a block comment, after its `/*` (`next` gives the
/// characters): block comments nest, as in Rhai. Whether it was closed.
fn skip_block_comment(mut next: impl FnMut() -> Option<char>) -> bool {
    let (mut depth, mut prev) = (1u32, ' ');
    while let Some(d) = next() {
        match (prev, d) {
            ('*', '/') => depth -= 1,
            ('/', '*') => depth += 1,
            _ => {}
        }
        if depth == 0 {
            return true;
        }
        // (a pair's second character starts no new pair)
        prev = if matches!((prev, d), ('*', '/') | ('/', '*')) { ' ' } else { d };
    }
    false
}

/// The parse error of a block comment never closed, at its `/*` (Rhai ends it
/// at the end of the file without a word, so the rest of the file is silently
/// gone).
pub(crate) fn open_comment(text: &str) -> Option<(ParseErrorType, Position)> {
    let (l, k) = open_at_end(text).1?;
    let msg = "this `/*` comment is never closed, so the rest of the file is inside it (comments nest: each `/*` needs its `*/`)";
    Some((ParseErrorType::BadInput(rhai::LexError::Runtime(msg.into())), position(l, k).unwrap_or(Position::NONE)))
}

/// Line `l` and column `c` (from 1) as Rhai's position, if its 16 bits hold them.
fn position(l: usize, c: usize) -> Option<Position> {
    Some(Position::new(u16::try_from(l).ok()?, u16::try_from(c).ok()?))
}

/// The function a data race names (`argument #1 of function 'sort'`), if any.
fn raced_function(what: &str) -> Option<&str> {
    what.split_once("function '").and_then(|(_, n)| n.strip_suffix('\''))
}

/// Characters with their line and column (from 1), for [`unclosed`].
struct Cursor<'a> {
    chars: std::iter::Peekable<std::str::Chars<'a>>,
    line: usize,
    col: usize,
}

impl Cursor<'_> {
    /// The next character, with the position advanced past it.
    fn next(&mut self) -> Option<(char, usize, usize)> {
        let c = self.chars.next()?;
        if c == '\n' {
            (self.line, self.col) = (self.line + 1, 0);
        } else {
            self.col += 1;
        }
        Some((c, self.line, self.col))
    }

    /// The rest of a backtick string (which has no escapes: a doubled backtick
    /// reads as its end and a new start): where its `${` stands if one comes
    /// before its end, `None` at its end.
    fn template(&mut self) -> Option<(usize, usize)> {
        while let Some((d, l, k)) = self.next() {
            match d {
                '`' => return None,
                '$' if self.chars.peek() == Some(&'{') => {
                    self.next();
                    return Some((l, k + 1));
                }
                _ => {}
            }
        }
        None
    }

    /// The rest of a raw string after its first `#`.
    fn raw_string(&mut self) {
        let mut hashes = 1;
        while self.chars.peek() == Some(&'#') {
            self.next();
            hashes += 1;
        }
        if self.next().is_none_or(|(c, _, _)| c != '"') {
            return;
        }
        // up to a `"` followed by as many `#`
        while let Some((d, _, _)) = self.next() {
            if d == '"' {
                let mut n = 0;
                while n < hashes && self.chars.peek() == Some(&'#') {
                    self.next();
                    n += 1;
                }
                if n == hashes {
                    return;
                }
            }
        }
    }
}

/// Edit distance with adjacent transpositions (`fgo` is one edit from `fog`).
fn distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let w = b.len() + 1;
    let mut d = vec![0usize; (a.len() + 1) * w];
    for i in 0..=a.len() {
        d[i * w] = i;
    }
    for (j, v) in d.iter_mut().enumerate().take(w) {
        *v = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut v = (d[(i - 1) * w + j] + 1).min(d[i * w + j - 1] + 1).min(d[(i - 1) * w + j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                v = v.min(d[(i - 2) * w + j - 2] + 1);
            }
            d[i * w + j] = v;
        }
    }
    d[a.len() * w + b.len()]
}

/// The candidate nearest to `name`, if it is near enough to be a likely typo.
pub(crate) fn nearest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    nearest_all(name, candidates).into_iter().next()
}

/// Every candidate as near `name` as the nearest, in name order (`box` is as
/// near `box2` as `box3`).
fn nearest_all<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Vec<&'a str> {
    // one- and two-letter names are too short to guess at
    let limit = (name.chars().count() / 3).min(3);
    let mut best: Vec<(usize, &str)> = Vec::new();
    for c in candidates {
        if c == name {
            continue;
        }
        let d = distance(&name.to_ascii_lowercase(), &c.to_ascii_lowercase());
        // a prefix typo (`spher`) or a near miss
        let ok = (limit > 0 && d <= limit) || (name.len() >= 3 && c.starts_with(name) && c.len() <= name.len() + 3);
        match best.first() {
            _ if !ok => {}
            Some(&(bd, _)) if d > bd => {}
            Some(&(bd, _)) if d == bd => best.push((d, c)),
            _ => best = vec![(d, c)],
        }
    }
    let mut names: Vec<&str> = best.into_iter().map(|(_, c)| c).collect();
    names.sort_unstable();
    names.dedup();
    names
}

/// ` (did you mean `x`?)` (or `x` or `y`, for names as near), or nothing.
pub(crate) fn suggest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> String {
    let names = nearest_all(name, candidates);
    if names.is_empty() {
        return String::new();
    }
    let shown: Vec<String> = names.iter().take(3).map(|c| format!("`{c}`")).collect();
    format!(" (did you mean {}?)", shown.join(" or "))
}

/// Rhai's own functions, for suggestions.
const RHAI_FUNCTIONS: [&str; 42] = [
    "to_radians",
    "to_degrees",
    "print",
    "debug",
    "len",
    "push",
    "pop",
    "insert",
    "remove",
    "contains",
    "keys",
    "values",
    "range",
    "sin",
    "cos",
    "tan",
    "asin",
    "acos",
    "atan",
    "sqrt",
    "exp",
    "ln",
    "log",
    "abs",
    "floor",
    "ceiling",
    "round",
    "min",
    "max",
    "to_float",
    "to_int",
    "to_string",
    "sign",
    "PI",
    "E",
    "type_of",
    "parse_int",
    "parse_float",
    "map",
    "filter",
    "reduce",
    "for_each",
];

/// What the error mapping needs to know about the run.
pub(crate) struct ErrCtx<'a> {
    /// The name of the main file.
    pub main: &'a str,
    /// The source of every file read: (name, text).
    pub sources: &'a [(String, String)],
    /// Functions defined by the scripts.
    pub script_fns: &'a [ScriptFn],
    /// The limits in force.
    pub limits: &'a Limits,
    /// Every file read.
    pub files: &'a [PathBuf],
}

impl ErrCtx<'_> {
    fn text(&self, file: &str) -> Option<&str> {
        self.sources.iter().find(|(n, _)| n == file).map(|(_, t)| t.as_str())
    }

    pub(crate) fn at(&self, file: &str, pos: Position, kind: ErrorKind, message: String) -> SceneError {
        let (line, col) = crate::site::line_col(pos);
        let source_line = self.text(file).and_then(|t| crate::site::source_line(&t.lines().collect::<Vec<_>>(), line));
        let message = match &source_line {
            Some(l) => zero_hint(message, l),
            None => message,
        };
        SceneError {
            file: file.to_string(),
            line,
            col,
            message,
            source_line,
            kind,
            files: self.files.to_vec(),
            trail: Vec::new(),
        }
    }

    /// Words of a file, for suggesting variable names.
    fn words(&self, file: &str) -> Vec<&str> {
        let mut w: Vec<&str> = self
            .text(file)
            .unwrap_or("")
            .split(|c: char| !(c.is_alphanumeric() || c == '_'))
            .filter(|s| s.chars().next().is_some_and(|c| c.is_alphabetic() || c == '_'))
            .collect();
        w.sort_unstable();
        w.dedup();
        w
    }

    /// A parse error.
    pub(crate) fn parse(&self, file: &str, e: &ParseErrorType, pos: Position) -> SceneError {
        let (kind, msg) = match e {
            ParseErrorType::VariableUndefined(name) => {
                let words = self.words(file);
                // a variable spelled like a function is usually a call without parentheses
                let text = self.text(file).unwrap_or("");
                let declared = |kw: &str| {
                    text.match_indices(&format!("{kw} {name}"))
                        .any(|(i, m)| !text[i + m.len()..].starts_with(|c: char| c.is_alphanumeric() || c == '_'))
                };
                let function = table::all().any(|f| f.name == name.as_str()) || RHAI_FUNCTIONS.contains(&name.as_str());
                // (a script's own constant or variable first: `const PI = 3.0` shadows the function's name)
                // (Rhai's names are ASCII: `sphére` reads as `sph` and then a stray `é`)
                let cut = pos
                    .line()
                    .and_then(|l| text.lines().nth(l - 1))
                    .and_then(|l| l.chars().nth(pos.position()?.saturating_sub(1) + name.chars().count()));
                let hint = if let Some(c) = cut.filter(|c| !c.is_ascii() && c.is_alphanumeric()) {
                    format!(" (`{c}` cannot be part of a name: names are ASCII letters, digits and `_`)")
                } else if declared("const") {
                    format!(" (a function sees only its parameters: write `global::{name}` for the constant)")
                } else if declared("let") {
                    " (a function sees only its parameters: pass it in, or make it a `const` and write `global::NAME`)"
                        .replace("NAME", name)
                } else if function {
                    let args = if matches!(name.as_str(), "PI" | "E") { "" } else { "..." };
                    format!(" (`{name}` is a function: call it as `{name}({args})`)")
                } else {
                    // (the script's own words first; else a function's name, misspelt
                    // and called without its parentheses)
                    let own = suggest(name, words.iter().copied().filter(|w| *w != name.as_str()));
                    let functions = table::all().map(|f| f.name).chain(RHAI_FUNCTIONS);
                    match nearest(name, functions).filter(|_| own.is_empty()) {
                        Some(f) => format!(" (did you mean the function `{f}`? call it as `{f}(...)`)"),
                        None => own,
                    }
                };
                (ErrorKind::Unknown, format!("unknown variable `{name}`{hint}"))
            }
            ParseErrorType::ModuleUndefined(m) => {
                (ErrorKind::Unknown, format!("unknown module `{m}` (import it first: import \"{m}.rhai\" as {m};)"))
            }
            ParseErrorType::ExprTooDeep => {
                (ErrorKind::Limit(Some(Limit::ExprDepth)), self.limits.exceeded(Limit::ExprDepth))
            }
            ParseErrorType::LiteralTooLarge(what, _) if what.contains("tring") => {
                (ErrorKind::Limit(Some(Limit::StringSize)), self.limits.exceeded(Limit::StringSize))
            }
            ParseErrorType::LiteralTooLarge(what, _) if what.contains("rray") => {
                (ErrorKind::Limit(Some(Limit::ArraySize)), self.limits.exceeded(Limit::ArraySize))
            }
            ParseErrorType::LiteralTooLarge(what, _) if what.contains("map") => {
                (ErrorKind::Limit(Some(Limit::MapSize)), self.limits.exceeded(Limit::MapSize))
            }
            ParseErrorType::Reserved(s) if s == "eval" => {
                (ErrorKind::Syntax, "`eval` is disabled in scene scripts: write the code directly".into())
            }
            ParseErrorType::Reserved(s) | ParseErrorType::UnknownOperator(s) if s == "#" => {
                (ErrorKind::Syntax, hash(self.text(file).unwrap_or(""), pos))
            }
            ParseErrorType::Reserved(s) => (ErrorKind::Syntax, format!("`{s}` is a reserved word")),
            ParseErrorType::UnexpectedEOF => (ErrorKind::Syntax, "unexpected end of file".into()),
            ParseErrorType::BadInput(rhai::LexError::ImproperSymbol(sym, why)) => {
                (ErrorKind::Syntax, improper_symbol(sym, why))
            }
            ParseErrorType::BadInput(rhai::LexError::UnexpectedInput(s)) if invisible(s).is_some() => {
                (ErrorKind::Syntax, invisible(s).unwrap_or_default())
            }
            other => (ErrorKind::Syntax, tidy(&other.to_string())),
        };
        // a missing `;` is found at the next token, often on the next line: it
        // belongs at the end of the statement before
        let (pos, msg) = match e {
            ParseErrorType::MissingToken(t, _) if t == ";" => {
                (self.text(file).map_or(pos, |text| after_last_token(text, pos)), msg)
            }
            // a call left open at the end of a line: Rhai stops at the next
            // line's first token, expecting a `,`; the `)` belongs after the
            // last argument, on the line before
            ParseErrorType::MissingToken(t, what) if t == "," && what.contains("function call '") => {
                let text = self.text(file).unwrap_or("");
                let end = after_last_token(text, pos);
                let name = what.rsplit_once(" '").and_then(|(_, n)| n.strip_suffix('\''));
                let before = text_before(text, pos);
                let open = before.and_then(|p| open_at_end(p).0.into_iter().rev().find(|b| b.0 == '('));
                // (arguments over several lines may only miss a `,`: unless the
                // next line starts a statement, that is Rhai's message)
                let next: String = before
                    .and_then(|b| text.get(b.len()..))
                    .map(|rest| rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect())
                    .unwrap_or_default();
                let statement = matches!(
                    next.as_str(),
                    "let" | "const" | "fn" | "import" | "export" | "if" | "for" | "while" | "loop" | "return" | "scene"
                );
                match (name, open) {
                    (Some(n), Some((_, l, c, _))) if end != pos && (end.line() == Some(l) || statement) => (
                        end,
                        format!(
                            "expecting `)` to close the call to `{n}` opened at {l}:{c} (or `,` before more arguments)"
                        ),
                    ),
                    _ => (pos, msg),
                }
            }
            // a bracket left open to the end of the file: point at it
            ParseErrorType::MissingToken(t, _) => {
                let text = self.text(file).unwrap_or("");
                let at_end = pos.line().is_some_and(|l| l >= text.lines().count());
                let mut cs = t.chars();
                let open = match (cs.next(), cs.next()) {
                    (Some(c), None) if at_end => opener(c),
                    _ => None,
                };
                match open
                    .and_then(|o| Some((o, unclosed(text, o)?)))
                    .and_then(|(o, (l, c))| Some((o, position(l, c)?)))
                {
                    Some((o, p)) => (p, format!("{msg}: this `{o}` is never closed")),
                    _ => (pos, msg),
                }
            }
            _ => (pos, msg),
        };
        self.at(file, pos, kind, msg)
    }

    /// A run-time error, located where it happened.
    pub(crate) fn eval(&self, e: &EvalAltResult) -> SceneError {
        let mut trail = Vec::new();
        let (inner, file, mut pos) = innermost(e, self.main, self.script_fns, &mut trail);
        trail.reverse();
        let trail = collapse(trail);
        let (kind, msg) = self.message(inner, &file);
        if let EvalAltResult::ErrorParsing(p, ppos) = inner {
            // (a syntax error in an imported file: the import that led there too)
            return SceneError { trail, ..self.parse(&file, p, *ppos) };
        }
        // Rhai places no data race of a call's arguments: where the file calls
        // that function once (or once on a value its arguments name), that call
        // is the place
        if let EvalAltResult::ErrorDataRace(what, _) = inner
            && pos.is_none()
            && let Some(name) = raced_function(what)
        {
            pos = self.text(&file).and_then(|t| raced_call(t, name)).unwrap_or(pos);
        }
        SceneError { trail, ..self.at(&file, pos, kind, msg) }
    }

    /// A limit's error `e`, placed where a second run under the debugger found
    /// it: at the statement that was running, in the function that runs it
    /// (the file that defines it), with the calls that led there, innermost
    /// first, then the imports that led to the first of them (those of `first`,
    /// the first run's error, placed at that call); a recursion's calls are
    /// one step each (see [`collapse`]).
    pub(crate) fn stopped(
        &self,
        e: &EvalAltResult,
        stopped: &crate::locate::Stopped,
        first: &SceneError,
    ) -> SceneError {
        // each call is in the function of the frame before it; the first at the
        // top level of the scene file, or of the file being imported (the
        // innermost import of the first run's trail: no import was made inside a
        // call, see `locate::import_in_call`)
        let mut caller = first.trail.iter().find(|c| c.import).map_or(self.main, |c| c.what.as_str()).to_string();
        let mut trail: Vec<Called> = Vec::new();
        let mut outer = Position::NONE;
        for f in &stopped.frames {
            // (a closure a native function calls may have no place of its own: it
            // is called where that function was)
            let pos = if f.pos.is_none() { outer } else { f.pos };
            outer = pos;
            let (line, col) = crate::site::line_col(pos);
            let defines = defining_file(&f.name, f.source.as_deref().unwrap_or(&caller), self.script_fns);
            let file = std::mem::replace(&mut caller, defines);
            if line > 0 {
                trail.push(Called {
                    what: shown_fn(&f.name, self.script_fns),
                    import: false,
                    file,
                    line,
                    col,
                    times: 1,
                });
            }
        }
        trail.reverse();
        let mut trail = collapse(trail);
        trail.extend(first.trail.iter().filter(|c| c.import).cloned());
        let (src, pos) = &stopped.at;
        let file = match stopped.frames.last() {
            Some(f) => defining_file(&f.name, src.as_deref().unwrap_or(&caller), self.script_fns),
            None => first.file.clone(),
        };
        let (kind, msg) = self.message(e, &file);
        SceneError { trail, ..self.at(&file, *pos, kind, msg) }
    }

    /// What went wrong, for an error raised in `file`.
    fn message(&self, e: &EvalAltResult, file: &str) -> (ErrorKind, String) {
        use EvalAltResult as E;
        match e {
            E::ErrorRuntime(d, _) => match d.read_lock::<Fault>() {
                Some(f) => (f.kind, f.message.clone()),
                None => (ErrorKind::Runtime, thrown(d)),
            },
            E::ErrorFunctionNotFound(sig, _) => fn_not_found(sig, file, self.script_fns, self.sources),
            E::ErrorVariableNotFound(name, _) => {
                (ErrorKind::Unknown, var_not_found(name, self.script_fns, self.sources))
            }
            // (a path of names, `global::x`, is a module the script never imported, not a file)
            E::ErrorModuleNotFound(m, _) if m.contains("::") => {
                let last = m.rsplit("::").next().unwrap_or(m);
                (
                    ErrorKind::Unknown,
                    format!(
                        "unknown module `{m}` (import it first, under a name of its own: import \"{last}.rhai\" as {last};)"
                    ),
                )
            }
            E::ErrorModuleNotFound(m, _) => (ErrorKind::Import, format!("cannot import \"{m}\": no such file")),
            E::ErrorTooManyOperations(_) => {
                (ErrorKind::Limit(Some(Limit::Operations)), self.limits.exceeded(Limit::Operations))
            }
            E::ErrorStackOverflow(_) => {
                (ErrorKind::Limit(Some(Limit::CallLevels)), self.limits.exceeded(Limit::CallLevels))
            }
            // (the progress check's token says why it stopped the script)
            E::ErrorTerminated(why, _) => match why.clone().into_string().as_deref() {
                Ok(STOP_SECONDS) => (ErrorKind::Limit(Some(Limit::Seconds)), self.limits.exceeded(Limit::Seconds)),
                Ok(STOP_CANCELLED) => (ErrorKind::Cancelled, "the script was cancelled".to_string()),
                Ok(STOP_OPERATIONS) => {
                    (ErrorKind::Limit(Some(Limit::Operations)), self.limits.exceeded(Limit::Operations))
                }
                _ => (ErrorKind::Limit(Some(Limit::Memory)), self.limits.exceeded(Limit::Memory)),
            },
            E::ErrorDataTooLarge(what, _) => {
                let l = if what.contains("rray") {
                    Limit::ArraySize
                } else if what.contains("map") {
                    Limit::MapSize
                } else {
                    Limit::StringSize
                };
                (ErrorKind::Limit(Some(l)), self.limits.exceeded(l))
            }
            E::ErrorMismatchDataType(want, got, _) | E::ErrorMismatchOutputType(want, got, _) => {
                let (want, got) = (describe_type(want), describe_type(got));
                // `a || b` on shapes: a union is `|`
                let hint =
                    if want == "a bool" && got == "a shape" { " (shapes combine with `|`, `&` and `-`)" } else { "" };
                (ErrorKind::Arguments, format!("expected {want}, got {got}{hint}"))
            }
            E::ErrorIndexingType(t, _) => {
                // (Rhai names the index's type after the value's: `shape [i64]`)
                let t = t.split(" [").next().unwrap_or(t);
                (
                    ErrorKind::Arguments,
                    format!("cannot index into {} (`[..]` is for arrays, maps and strings)", describe_type(t)),
                )
            }
            E::ErrorArrayBounds(len, idx, _) => {
                (ErrorKind::Runtime, format!("index {idx} is out of bounds for an array of {len}"))
            }
            E::ErrorStringBounds(len, idx, _) => {
                (ErrorKind::Runtime, format!("index {idx} is out of bounds for a string of {len} characters"))
            }
            E::ErrorFor(_) => (ErrorKind::Arguments, "`for` needs an array, a range or a string to loop over".into()),
            E::ErrorPropertyNotFound(p, _) => (ErrorKind::Unknown, format!("no property `{p}`")),
            E::ErrorAssignmentToConstant(v, _) => (ErrorKind::Runtime, format!("cannot change the constant `{v}`")),
            E::ErrorDotExpr(s, _) if s.is_empty() => (ErrorKind::Syntax, "malformed dot expression".into()),
            E::ErrorDotExpr(s, _) if s.contains("is not registered for type") => property(s),
            E::ErrorArithmetic(s, _) => (ErrorKind::Value, tidy(s)),
            // (a closure that changes what the call it is given to is working on:
            // a sort's function pushing to the array it sorts)
            E::ErrorDataRace(what, _) => {
                let what = match raced_function(what) {
                    Some(name) => format!("`{name}` was given a value that is in use"),
                    None if what.is_empty() => "a value was changed while in use".to_string(),
                    None => format!("{what} was changed while in use"),
                };
                (
                    ErrorKind::Runtime,
                    format!("{what}: a function it calls may not use the variable that the call is working on"),
                )
            }
            E::ErrorTooManyModules(_) => (ErrorKind::Limit(None), "too many imports".into()),
            E::ErrorTooManyVariables(_) => (ErrorKind::Limit(None), "too many variables".into()),
            E::ErrorSystem(s, err) => (ErrorKind::Io, tidy(&format!("{s}: {err}"))),
            other => {
                let text = other.to_string();
                // Rhai appends " (line L, position C)"; the diagnostic has its own
                let text = match text.rfind(" (line ") {
                    Some(i) if text.ends_with(')') => &text[..i],
                    _ => &text,
                };
                (ErrorKind::Runtime, tidy(text))
            }
        }
    }
}

/// The innermost error, the file it is in and its position (errors inside a
/// function or module are wrapped; an inner error without a position belongs to
/// the call that raised it). An error inside a function is in the file that
/// defines it (`fns`): Rhai names the caller's file for a closure written in
/// one file and called from a function of another. `trail` gets the calls and
/// imports on the way in, outermost first.
fn innermost<'a>(
    e: &'a EvalAltResult,
    file: &str,
    fns: &[ScriptFn],
    trail: &mut Vec<Called>,
) -> (&'a EvalAltResult, String, Position) {
    let (inner_file, inner, outer_pos, what, import) = match e {
        EvalAltResult::ErrorInFunctionCall(name, src, inner, pos) => {
            let src = if src.is_empty() { file } else { src.as_str() };
            (defining_file(name, src, fns), inner, *pos, shown_fn(name, fns), false)
        }
        EvalAltResult::ErrorInModule(path, inner, pos) => (path.clone(), inner, *pos, path.clone(), true),
        other => return (other, file.to_string(), other.position()),
    };
    let mark = trail.len();
    let (line, col) = crate::site::line_col(outer_pos);
    if line > 0 {
        trail.push(Called { what, import, file: file.to_string(), line, col, times: 1 });
    }
    let (ie, f, p) = innermost(inner, &inner_file, fns, trail);
    if p.is_none() {
        // the error is the call's own: no step inside it
        trail.truncate(mark);
        (ie, file.to_string(), outer_pos)
    } else {
        (ie, f, p)
    }
}

/// The most calls a repetition of a trail that [`collapse`] folds may have.
const MAX_PERIOD: usize = 8;

/// A trail with each repetition folded: where a run of calls (one to
/// [`MAX_PERIOD`] of them, a recursion through that many call sites, a closure
/// and the native function that calls it counted apart) repeats back to back,
/// it is shown once, each call with the number of times it repeats (a part of
/// one more turn, the recursion's outermost calls, counted with it).
fn collapse(trail: Vec<Called>) -> Vec<Called> {
    let same = |x: &Called, y: &Called| {
        (&x.what, x.import, &x.file, x.line, x.col) == (&y.what, y.import, &y.file, y.line, y.col)
    };
    let mut out: Vec<Called> = Vec::with_capacity(trail.len());
    let mut i = 0;
    while i < trail.len() {
        // how many times the `k` calls from `i` repeat back to back
        let repeats = |k: usize| {
            (1..)
                .take_while(|r| {
                    i + (r + 1) * k <= trail.len() && (0..k).all(|j| same(&trail[i + j], &trail[i + r * k + j]))
                })
                .count()
                + 1
        };
        // the period whose repeats cover the most of the trail (the shorter of two that cover as much)
        let (k, times) = (1..=MAX_PERIOD)
            .filter(|k| i + k <= trail.len())
            .map(|k| (k, repeats(k)))
            .filter(|&(_, times)| times > 1)
            .max_by_key(|&(k, times)| (k * times, std::cmp::Reverse(k)))
            .unwrap_or((1, 1));
        let start = out.len();
        out.extend(trail[i..i + k].iter().map(|c| Called { times: c.times * times, ..c.clone() }));
        i += k * times;
        if times > 1 {
            let mut j = 0;
            while j < k && i < trail.len() && same(&trail[i], &out[start + j]) {
                out[start + j].times += trail[i].times;
                (i, j) = (i + 1, j + 1);
            }
        }
    }
    out
}

/// How a trail shows the function `name`: a closure (Rhai names it `anon$` and
/// a hash) by its parameters between bars.
fn shown_fn(name: &str, fns: &[ScriptFn]) -> String {
    match fns.iter().find(|f| f.name == name) {
        // (the parameters it declares, not the variables it captured)
        Some(f) if name.starts_with("anon$") => format!("|{}|", f.params[f.captured..].join(", ")),
        _ => name.to_string(),
    }
}

/// The file that defines the script function `name`, which Rhai says is `src`:
/// `src` if it defines one of that name, else the one file that does (if only
/// one does), else `src`.
fn defining_file(name: &str, src: &str, fns: &[ScriptFn]) -> String {
    let mut files = fns.iter().filter(|f| f.name == name).map(|f| f.file.as_str());
    if fns.iter().any(|f| f.name == name && f.file == src) {
        return src.to_string();
    }
    match (files.next(), files.next()) {
        (Some(only), None) => only.to_string(),
        _ => src.to_string(),
    }
}

/// A message that shows a 0 where the line has a literal too small for a 32-bit
/// float (`1e-46`: script numbers are f32, and that reads as 0) gets why.
fn zero_hint(mut msg: String, line: &str) -> String {
    // (a value shown, not a word: `got 0`, `got -0`, then no more digits)
    let shown = ["got 0", "got -0"].iter().any(|w| {
        msg.match_indices(w).any(|(i, _)| !msg[i + w.len()..].starts_with(|c: char| c.is_alphanumeric() || c == '.'))
    });
    if shown && tiny_literal(line) {
        msg.push_str(" (numbers are 32-bit floats: a literal below 1.4e-45 reads as 0)");
    }
    msg
}

/// Whether `line` holds a number literal that is not 0 but is 0 as an f32.
fn tiny_literal(line: &str) -> bool {
    let b = line.as_bytes();
    let mut i = 0;
    while i < b.len() {
        // a literal starts at a digit that does not continue a name
        if b[i].is_ascii_digit()
            && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_' || b[i - 1] == b'.'))
        {
            let start = i;
            while i < b.len() && (b[i].is_ascii_digit() || b[i] == b'.' || b[i] == b'_') {
                i += 1;
            }
            if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
                i += 1;
                if i < b.len() && (b[i] == b'-' || b[i] == b'+') {
                    i += 1;
                }
                while i < b.len() && b[i].is_ascii_digit() {
                    i += 1;
                }
            }
            let text: String = line[start..i].chars().filter(|c| *c != '_').collect();
            if let Ok(v) = text.parse::<f64>()
                && v != 0.0
                && v as f32 == 0.0
            {
                return true;
            }
        } else {
            i += 1;
        }
    }
    false
}

/// Where `text` calls `name` (`name(` or `.name(`) in the way a data race needs:
/// its only call, or else its only method call whose arguments name the value it
/// is called on (`a.sort(|x, y| { a.push(1); x - y })`).
fn raced_call(text: &str, name: &str) -> Option<Position> {
    let pattern = format!("{name}(");
    let word = |c: char| c.is_alphanumeric() || c == '_';
    let calls: Vec<usize> =
        text.match_indices(&pattern).map(|(i, _)| i).filter(|i| !text[..*i].ends_with(word)).collect();
    let at = match calls[..] {
        [i] => i,
        _ => {
            // (the receiver's name before the dot, the arguments up to the closing bracket)
            let names_its_receiver = |i: usize| {
                let Some(before) = text[..i].strip_suffix('.') else { return false };
                let receiver = &before[before.trim_end_matches(word).len()..];
                let open = i + pattern.len();
                let mut depth = 1usize;
                let close = text[open..].char_indices().find_map(|(k, c)| {
                    match c {
                        '(' => depth += 1,
                        ')' => depth -= 1,
                        _ => {}
                    }
                    (depth == 0).then_some(open + k)
                });
                let args = &text[open..close.unwrap_or(text.len())];
                !receiver.is_empty()
                    && args
                        .match_indices(receiver)
                        .any(|(k, m)| !args[..k].ends_with(word) && !args[k + m.len()..].starts_with(word))
            };
            let mut raced = calls.iter().copied().filter(|&i| names_its_receiver(i));
            match (raced.next(), raced.next()) {
                (Some(i), None) => i,
                _ => return None,
            }
        }
    };
    let line = text[..at].matches('\n').count() + 1;
    let col = text[..at].rsplit('\n').next().unwrap_or("").chars().count() + 1;
    position(line, col)
}

/// A message in the tool's style: the first letter lowercased (Rhai's messages
/// and the system's are sentences), no trailing period, no "(os error N)"
/// (acronyms and code keep their case).
pub fn tidy(s: &str) -> String {
    let s = s.trim().trim_end_matches('.');
    // (the system's error number says nothing the words do not)
    let s = match s.rfind(" (os error ") {
        Some(i) if s.ends_with(')') => &s[..i],
        _ => s,
    };
    let mut c = s.chars();
    match c.next() {
        // keep acronyms and code (`AST`, `'x'`) as they are
        Some(f) if f.is_uppercase() && c.clone().next().is_some_and(|n| n.is_lowercase()) => {
            f.to_lowercase().chain(c).collect()
        }
        _ => s.to_string(),
    }
}

/// An error raised by a binding: a message and its kind.
#[derive(Clone, Debug)]
pub(crate) struct Fault {
    pub kind: ErrorKind,
    pub message: String,
}

/// Rhai's "unknown property 'p' - a getter is not registered for type 't'" (or
/// "no writable property … a setter"), in the language's words: the values
/// have methods, not properties, so the nearest method of that type is named.
fn property(text: &str) -> (ErrorKind, String) {
    let quoted: Vec<&str> = text.split('\'').skip(1).step_by(2).collect();
    let (Some(name), Some(ty)) = (quoted.first(), quoted.get(1)) else {
        return (ErrorKind::Unknown, tidy(text));
    };
    let methods: Vec<&str> = table::all().filter(|f| f.recv.is_some_and(|r| r.name() == *ty)).map(|f| f.name).collect();
    let ty_text = describe_type(ty);
    // (a method's own name without its brackets; the properties there are)
    if methods.contains(name) && !text.contains("setter") {
        return (ErrorKind::Unknown, format!("`{name}` is a method of {ty_text}: call it, as `.{name}(..)`"));
    }
    // (a component given what is no number: `v.x = "a"`)
    let components: &[&str] = match *ty {
        "vec3" => &["x", "y", "z"],
        "vec2" => &["x", "y"],
        _ => &[],
    };
    if components.contains(name) && text.contains("setter") {
        return (ErrorKind::Arguments, format!("`{name}` of {ty_text} takes a number"));
    }
    let has = match *ty {
        "vec3" => Some("its properties are x, y and z"),
        "vec2" => Some("its properties are x and y"),
        "array" | "string" | "map" => Some("its length is `len`"),
        _ => None,
    };
    if let Some(has) = has {
        return (ErrorKind::Unknown, format!("{ty_text} has no property `{name}` ({has})"));
    }
    let methods = methods.into_iter();
    if text.contains("setter") {
        return (
            ErrorKind::Unknown,
            format!("{ty_text} has no property `{name}` to set (its values are made by functions and methods)"),
        );
    }
    let near = match nearest(name, methods) {
        Some(m) => format!(": did you mean the method `{m}(..)`?"),
        None => String::new(),
    };
    (ErrorKind::Unknown, format!("{ty_text} has no property `{name}` (its values are read through methods{near})"))
}

/// What a script's own `throw` says: its text, or what kind of value it threw
/// (a shape or a camera would print as a Rust type).
fn thrown(d: &rhai::Dynamic) -> String {
    if d.is_unit() {
        return "the script threw an error (a `throw` with no value)".into();
    }
    if let Some(s) = d.read_lock::<rhai::ImmutableString>() {
        return format!("script threw: {}", s.as_str());
    }
    match crate::engine::type_label(d) {
        Some(_) => format!("script threw {}", crate::values::describe_type(d.type_name())),
        None => format!("script threw: {}", value_text(d)),
    }
}

/// A thrown value written out, with the language's names for its shapes,
/// cameras and the like (Rhai would write their Rust types).
fn value_text(d: &rhai::Dynamic) -> String {
    if let Some(a) = d.read_lock::<rhai::Array>() {
        return format!("[{}]", a.iter().map(value_text).collect::<Vec<_>>().join(", "));
    }
    if let Some(m) = d.read_lock::<rhai::Map>() {
        let items: Vec<String> = m.iter().map(|(k, v)| format!("{k}: {}", value_text(v))).collect();
        return format!("#{{{}}}", items.join(", "));
    }
    if let Some(f) = d.read_lock::<rhai::FnPtr>() {
        return crate::engine::fn_text(&f);
    }
    if let Some(f) = d.read_lock::<Fault>() {
        return f.message.clone();
    }
    match crate::engine::type_label(d) {
        Some(name) => name.to_string(),
        None => d.to_string(),
    }
}

/// A symbol the tokenizer refuses, in the language's words (Rhai's own say which
/// language the script is not, in sentences).
fn improper_symbol(sym: &str, why: &str) -> String {
    let alien = |hint: &str| format!("`{sym}` is not a symbol of the language{hint}");
    match sym {
        "eval" => "`eval` is disabled in scene scripts: write the code directly".into(),
        _ if why.starts_with("reserved") => format!("`{sym}` is disabled in scene scripts"),
        "===" => "`===` is not an operator: equality is `==`".into(),
        "!==" => "`!==` is not an operator: inequality is `!=`".into(),
        ":=" => "`:=` is not an assignment: assign with `=`".into(),
        "(*" | "*)" => "`(* .. *)` is not a comment: comments are `// ..` and `/* .. */`".into(),
        "<-" => alien(" (did you mean `<=`?)"),
        ":;" | "::<" => alien(" (did you mean `::`?)"),
        "# {" => MAP_HASH.into(),
        _ => alien(""),
    }
}

/// A `#` apart from its map's `{`.
const MAP_HASH: &str = "`#` is not a symbol of the language (an object map opens with `#{`, no space)";

/// What a stray `#` at `pos` of `text` was likely meant as: a map's `#{` with a
/// space in it, or a comment of another language (`# ..`, `#!`, `x # ..`).
fn hash(text: &str, pos: Position) -> String {
    let line = pos.line().and_then(|l| text.lines().nth(l.saturating_sub(1))).unwrap_or("");
    let col = pos.position().unwrap_or(1).saturating_sub(1);
    let (before, after): (String, String) = (line.chars().take(col).collect(), line.chars().skip(col + 1).collect());
    if after.trim_start().starts_with('{') {
        MAP_HASH.into()
    } else if before.trim().is_empty() || after.starts_with(['!', ' ']) {
        "`#` does not start a comment: comments are `// ..` and `/* .. */`".into()
    } else {
        "`#` is not a symbol of the language: it only opens an object map, `#{ .. }`".into()
    }
}

/// A binding's error as a Rhai error at `pos`.
pub(crate) fn fault(kind: ErrorKind, message: String, pos: Position) -> Box<EvalAltResult> {
    Box::new(EvalAltResult::ErrorRuntime(rhai::Dynamic::from(Fault { kind, message }), pos))
}

/// Split Rhai's `name (t1, t2)` signature.
fn parse_sig(sig: &str) -> (&str, Vec<&str>) {
    match sig.split_once(" (") {
        Some((name, rest)) => {
            let inner = rest.strip_suffix(')').unwrap_or(rest);
            let args = if inner.trim().is_empty() { Vec::new() } else { inner.split(", ").collect() };
            (name, args)
        }
        None => (sig, Vec::new()),
    }
}

/// How to call a bound function, as the docs write it.
pub(crate) fn usage(f: &Func) -> String {
    let params: Vec<String> = f
        .params
        .iter()
        .map(|p| match p.default {
            Some(d) => format!("{} = {d}", p.name),
            None => p.name.to_string(),
        })
        .collect();
    let params = params.join(", ");
    match (f.recv, f.is_operator()) {
        (Some(r), true) if f.params.is_empty() => format!("{}{}", f.name, r.name()),
        (Some(r), true) => format!("{} {} {}", r.name(), f.name, params),
        (Some(r), false) => format!("{}.{}({params})", r.name(), f.name),
        (None, _) => format!("{}({params})", f.name),
    }
}

/// `text` with its comments and backtick strings blanked out (double-quoted
/// strings kept: an import's path is one), for [`aliased`].
fn code_only(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' => {
                out.push(c);
                while let Some(d) = chars.next() {
                    out.push(d);
                    if d == '\\' {
                        out.extend(chars.next());
                    } else if d == '"' {
                        break;
                    }
                }
            }
            '`' => {
                out.push(' ');
                for d in chars.by_ref() {
                    out.push(' ');
                    if d == '`' {
                        break;
                    }
                }
            }
            '/' if chars.peek() == Some(&'/') => {
                while chars.peek().is_some_and(|&d| d != '\n') {
                    chars.next();
                }
            }
            '/' if chars.peek() == Some(&'*') => {
                chars.next();
                let _ = skip_block_comment(|| chars.next());
                out.push(' ');
            }
            _ => out.push(c),
        }
    }
    out
}

/// Every `import "PATH" as alias` of the `sources`, as (alias, path) (the
/// statements written out; Rhai keeps no alias past the run).
fn imports(sources: &[(String, String)]) -> Vec<(String, String)> {
    let mut out = Vec::new();
    for (_, text) in sources {
        let code = code_only(text);
        let mut rest = code.as_str();
        while let Some(at) = rest.find("import") {
            let before = rest[..at].chars().next_back();
            rest = &rest[at + "import".len()..];
            if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
                continue;
            }
            // `"PATH"`, `as`, the alias, with any spaces between
            let Some(quoted) = rest.trim_start().strip_prefix('"') else { continue };
            let Some((path, after)) = quoted.split_once('"') else { continue };
            let Some(named) = after.trim_start().strip_prefix("as") else { continue };
            if !named.starts_with(char::is_whitespace) {
                continue;
            }
            let name: String = named.trim_start().chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
            out.push((name, path.to_string()));
        }
    }
    out
}

/// The paths `import "PATH" as alias` names, in any of the `sources`, each once.
fn aliased(sources: &[(String, String)], alias: &str) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for (name, path) in imports(sources) {
        if name == alias && !out.contains(&path) {
            out.push(path);
        }
    }
    out
}

/// Whether the file shown as `file` is the one an import of `path` reads (the
/// path as written, from the importing file; `.rhai` may be left out).
fn imports_file(file: &str, path: &str) -> bool {
    let p = path.trim_start_matches("./");
    [p.to_string(), format!("{p}.rhai")].iter().any(|q| Path::new(file).ends_with(q))
}

/// The one file read whose name the alias's one import path ends with, if
/// there is one.
fn module_file<'a>(sources: &'a [(String, String)], module: &str) -> Option<&'a str> {
    match aliased(sources, module).as_slice() {
        [p] => {
            let read: Vec<&str> = sources.iter().map(|(n, _)| n.as_str()).filter(|n| imports_file(n, p)).collect();
            if let [one] = read.as_slice() { Some(*one) } else { None }
        }
        _ => None,
    }
}

/// The names `code` declares at its top level with `const` or `let`, each with
/// whether it is exported: `export const`/`export let`, or a later `export NAME`
/// (or `export NAME as ALIAS`, which also names the alias).
fn declared_values(code: &str) -> Vec<(String, bool)> {
    // the words outside braces (function bodies, blocks, maps), in order
    let (mut words, mut word, mut depth) = (Vec::<String>::new(), String::new(), 0usize);
    for c in code.chars().chain([' ']) {
        if c.is_alphanumeric() || c == '_' {
            word.push(c);
            continue;
        }
        let w = std::mem::take(&mut word);
        if !w.is_empty() && depth == 0 {
            words.push(w);
        }
        match c {
            '{' => depth += 1,
            '}' => depth = depth.saturating_sub(1),
            _ => {}
        }
    }
    let word = |i: usize| words.get(i).map(String::as_str);
    let mut out: Vec<(String, bool)> = Vec::new();
    for i in 0..words.len() {
        match (word(i), word(i + 1)) {
            (Some("const" | "let"), Some(n)) => out.push((n.to_string(), i > 0 && word(i - 1) == Some("export"))),
            (Some("export"), Some(n)) if n != "const" && n != "let" => {
                // (an aliased name is no longer "not exported": it is reached by its alias)
                out.push((n.to_string(), true));
                if let (Some("as"), Some(alias)) = (word(i + 2), word(i + 3)) {
                    out.push((alias.to_string(), true));
                }
            }
            _ => {}
        }
    }
    out
}

/// Why `module::NAME` is unknown: a misspelt export (the nearest is named), a
/// constant its file does not export, or a function named without its call.
fn var_not_found(name: &str, script_fns: &[ScriptFn], sources: &[(String, String)]) -> String {
    let unknown = format!("unknown variable `{name}`");
    let Some((module, var)) = name.rsplit_once("::") else { return unknown };
    let Some(file) = module_file(sources, module) else { return unknown };
    if script_fns.iter().any(|s| s.imported && s.public && s.file == file && s.name == var) {
        return format!("{unknown} (`{name}` is a function: call it as `{name}(..)`)");
    }
    let code = sources.iter().find(|(n, _)| n == file).map(|(_, t)| code_only(t)).unwrap_or_default();
    let values = declared_values(&code);
    let exported = |name: &str| values.iter().any(|(v, e)| v == name && *e);
    if values.iter().any(|(v, _)| v == var) && !exported(var) {
        return format!("{unknown} (`{var}` is not exported: declare it `export const {var} = ..;` in {file})");
    }
    match nearest(var, values.iter().filter(|(v, e)| *e && v != var).map(|(v, _)| v.as_str())) {
        Some(c) => format!("{unknown} (did you mean `{module}::{c}`?)"),
        None => unknown,
    }
}

/// Why a function of an imported file, called by its bare name with the
/// arguments it takes, was not found: a file's functions are reached through
/// its alias, and a closure made in a file cannot be called outside it (Rhai
/// does not carry the file's functions with the closure).
fn not_here(s: &ScriptFn, sources: &[(String, String)]) -> String {
    if s.name.starts_with("anon$") {
        return format!(
            "this closure was made in {}, and a closure made in an imported file can only be called there: call it in a function of that file",
            s.file
        );
    }
    match imports(sources).into_iter().find(|(_, p)| imports_file(&s.file, p)) {
        Some((alias, _)) => {
            format!("unknown function `{}` (it is {}'s: call it as `{alias}::{}(..)`)", s.name, s.file, s.name)
        }
        None => format!("unknown function `{}` (it is {}'s)", s.name, s.file),
    }
}

/// What a call Rhai found no function for (in `file`) meant.
fn fn_not_found(sig: &str, file: &str, script_fns: &[ScriptFn], sources: &[(String, String)]) -> (ErrorKind, String) {
    let (name, args) = parse_sig(sig);
    let entries: Vec<&Func> = table::all().filter(|f| f.name == name).collect();
    let types: Vec<String> = args.iter().map(|a| describe_type(a)).collect();
    let wrong_count = |params: &[String]| {
        // (a closure's name is Rhai's own, `anon$` and a hash: it is shown by its parameters)
        let msg = if name.starts_with("anon$") {
            // (the variables a closure uses from outside it are its first
            // parameters, passed for the caller)
            let captured =
                if params.len() > 1 { " (counting the variables it uses from outside, which come first)" } else { "" };
            format!(
                "wrong number of arguments for a closure: got {}, expected |{}|{captured}",
                args.len(),
                params.join(", ")
            )
        } else {
            format!(
                "wrong number of arguments for `{name}`: got {}, expected {name}({})",
                args.len(),
                params.join(", ")
            )
        };
        (ErrorKind::Arguments, msg)
    };
    // Rhai's sorts (replaced, see `builtins`) with what they do not take
    if matches!(name, "sort" | "sort_desc" | "sort_by") && args.first().is_some_and(|a| describe_type(a) == "an array")
    {
        return (
            ErrorKind::Arguments,
            format!(
                "`{name}` takes {}, got {}",
                match name {
                    "sort" => "nothing, or a function that compares two elements (`a.sort(|x, y| x - y)`)",
                    "sort_by" => "a function that compares two elements (`a.sort_by(|x, y| x - y)`)",
                    _ => "nothing (for another order, give sort a function: `a.sort(|x, y| y - x)`)",
                },
                match types.len() {
                    1 => "nothing".to_string(),
                    _ => types[1..].join(" and "),
                }
            ),
        );
    }
    // an imported module's function: `n::part`, among the public functions of
    // the file `n` names (of every imported file, where that is not one file)
    if let Some((module, f)) = name.rsplit_once("::") {
        // (the path as written, from the importing file; `.rhai` may be left out)
        // (its functions, maybe none; else every imported file's)
        let file = module_file(sources, module);
        let pool: Vec<&ScriptFn> =
            script_fns.iter().filter(|s| s.imported && file.is_none_or(|f| s.file == f)).collect();
        let exported = || pool.iter().copied().filter(|s| s.public);
        if let Some(s) = exported().find(|s| s.name == f) {
            return wrong_count(&s.params);
        }
        let private = pool.iter().any(|s| !s.public && s.name == f);
        let near = match nearest(f, exported().map(|s| s.name.as_str())) {
            _ if private => format!(" (`{f}` is private to its file)"),
            Some(c) => format!(" (did you mean `{module}::{c}`?)"),
            None => String::new(),
        };
        return (ErrorKind::Unknown, format!("unknown function `{name}`{near}"));
    }
    // the scene's own functions first (a call inside an imported file may mean its own)
    let own = script_fns.iter().find(|s| s.name == name && !s.imported);
    if let Some(s) = own.or_else(|| script_fns.iter().find(|s| s.name == name)) {
        // (another file's function, by its bare name; or its closure, with the
        // arguments it takes: neither is reachable from here)
        let closure = s.name.starts_with("anon$");
        if s.imported && s.file != file && (!closure || s.params.len() == args.len()) {
            return (ErrorKind::Unknown, not_here(s, sources));
        }
        return wrong_count(&s.params);
    }
    // (no argument list at all: `Fn("...")` was given something that is no name)
    if !sig.contains(" (") && !name.starts_with(|c: char| c.is_alphabetic() || c == '_') {
        return (ErrorKind::Arguments, format!("`{name}` is not a function's name (Fn takes the name of a function)"));
    }
    if entries.is_empty() {
        if !name.starts_with(|c: char| c.is_alphabetic() || c == '_') {
            let what = match types.len() {
                1 => format!("`{name}` cannot be applied to {}", types[0]),
                _ => operands(name, &types),
            };
            return (ErrorKind::Arguments, what);
        }
        if RHAI_FUNCTIONS.contains(&name) {
            return (ErrorKind::Arguments, format!("`{name}` cannot take ({})", types.join(", ")));
        }
        // (a shader's helpers, which Rhai's math does not have; a script's own
        // function of that name was found above)
        let shader = match name {
            "clamp" => Some("`min(max(x, lo), hi)`"),
            "mix" | "lerp" => Some("`a + (b - a) * t`"),
            "saturate" => Some("`min(max(x, 0.0), 1.0)`"),
            "radians" => Some("`to_radians(x)`"),
            "degrees" => Some("`to_degrees(x)`"),
            "pow" => Some("`x ** y`"),
            _ => None,
        };
        if let Some(write) = shader {
            return (ErrorKind::Unknown, format!("unknown function `{name}` (write {write})"));
        }
        let names =
            table::all().map(|f| f.name).chain(RHAI_FUNCTIONS).chain(script_fns.iter().map(|s| s.name.as_str()));
        return (ErrorKind::Unknown, format!("unknown function `{name}`{}", suggest(name, names)));
    }
    // a method called on the wrong kind of value
    let recvs: Vec<&str> = entries.iter().filter_map(|f| f.recv.map(|r| r.name())).collect();
    let first = args.first().copied().unwrap_or("()");
    let first_short = first.rsplit("::").next().unwrap_or(first);
    let is_method = !recvs.is_empty() && entries.iter().all(|f| f.recv.is_some());
    let forms: Vec<String> = entries.iter().map(|f| usage(f)).collect();
    // an operator the table has only between two values, given one: `-sphere(1.0)`
    if args.len() == 1 && !name.starts_with(|c: char| c.is_alphabetic() || c == '_') {
        let got = types.first().cloned().unwrap_or_default();
        return (
            ErrorKind::Arguments,
            format!("`{name}` cannot be applied to {got} alone: it goes between two, as {}", forms.join(" or ")),
        );
    }
    // an operator between two values the table's forms do not take: `1.0 - sphere(1.0)`
    if args.len() == 2 && !name.starts_with(|c: char| c.is_alphabetic() || c == '_') {
        return (ErrorKind::Arguments, operands(name, &types));
    }
    if is_method && !recvs.contains(&first_short) {
        let mut rs = recvs.clone();
        rs.dedup();
        let on: Vec<String> = rs.iter().map(|r| describe_type(r)).collect();
        let got = types.first().cloned().unwrap_or_else(|| "nothing".into());
        return (ErrorKind::Arguments, format!("`{name}` works on {}, got {got}", on.join(" or ")));
    }
    let n = if is_method { args.len().saturating_sub(1) } else { args.len() };
    let noun = if n == 1 { "argument" } else { "arguments" };
    (ErrorKind::Arguments, format!("`{name}` got {n} {noun}, expected {}", forms.join(" or ")))
}

/// An operator's message for two operands it cannot combine (`types`, as
/// messages describe them), with the likely slip: arithmetic on shapes (they
/// combine with `| & -`) or on arrays (which do none).
fn operands(name: &str, types: &[String]) -> String {
    let what = format!("`{name}` cannot combine {}", types.join(" and "));
    let shapes = types.iter().all(|t| t == "a shape");
    let number = |t: &String| t.contains("vec") || t == "a number" || t == "an integer";
    let array = types.iter().any(|t| t == "an array") && types.iter().any(number);
    match name {
        "+" if shapes => format!("{what} (a union is `a | b`)"),
        "*" if shapes => format!("{what} (an intersection is `a & b`)"),
        "+" | "-" | "*" | "/" if array => {
            let vec = match (types.iter().any(|t| t == "a vec2"), types.iter().any(|t| t == "a vec3")) {
                (true, _) => "a `vec2(x, y)`",
                (_, true) => "a `vec3(x, y, z)`",
                _ => "a `vec3(x, y, z)` or a `vec2(x, y)`",
            };
            format!("{what} (arrays do no arithmetic: make it {vec})")
        }
        _ => what,
    }
}

/// The message for an unexpected character that does not show, or shows as a
/// space (a no-break space pasted from a web page, a zero-width space, a
/// direction mark): named by its code point, since quoted it looks like
/// nothing or like a plain space. `None` for any other input.
fn invisible(input: &str) -> Option<String> {
    let mut chars = input.chars();
    let (Some(c), None) = (chars.next(), chars.next()) else { return None };
    let name = match c {
        '\u{a0}' => "no-break space",
        '\u{ad}' => "soft hyphen",
        '\u{200b}' => "zero-width space",
        '\u{200c}' => "zero-width non-joiner",
        '\u{200d}' => "zero-width joiner",
        '\u{200e}' | '\u{200f}' => "direction mark",
        '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}' => "direction control",
        '\u{2028}' => "line separator",
        '\u{2029}' => "paragraph separator",
        '\u{2060}' => "word joiner",
        '\u{feff}' => "byte-order mark",
        c if !c.is_ascii() && (c.is_whitespace() || c.is_control()) => "a space or control character",
        _ => return None,
    };
    Some(format!(
        "unexpected U+{:04X} ({name}), a character that does not show: delete it, or type a plain space (often pasted from a web page)",
        c as u32
    ))
}
