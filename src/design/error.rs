//! A design that cannot be used: [`DesignError`] with the file, line, column and key,
//! and the parser's messages in a designer's words.

use super::file::Num;
use super::keys::limits_of;
use std::fmt;
use toml::Spanned;

// ---------------------------------------------------------------------------------------
// Errors.
// ---------------------------------------------------------------------------------------

/// A design that cannot be used, with the place in the file that makes it so.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignError {
    /// The file (or the name given for the source text).
    pub file: String,
    /// 1-based line, when the place is known.
    pub line: Option<usize>,
    /// 1-based column, when the place is known.
    pub column: Option<usize>,
    /// The dotted key, when one is to blame (`segments.toe`).
    pub key: Option<String>,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for DesignError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if let (Some(l), Some(c)) = (self.line, self.column) {
            write!(f, ":{l}:{c}")?;
        }
        write!(f, ": ")?;
        if let Some(k) = &self.key {
            write!(f, "key `{k}`: ")?;
        }
        write!(f, "{}", self.message)
    }
}

impl std::error::Error for DesignError {}

/// Turns byte offsets into line and column for error messages.
pub(super) struct Source<'a> {
    pub(super) file: &'a str,
    pub(super) text: &'a str,
}

impl Source<'_> {
    pub(super) fn line_col(&self, offset: usize) -> (usize, usize) {
        let offset = floor_boundary(self.text, offset);
        let before = &self.text[..offset];
        let line = before.matches('\n').count() + 1;
        let col = before.rfind('\n').map_or(offset, |i| offset - i - 1) + 1;
        (line, col)
    }

    pub(super) fn error_at(&self, span: std::ops::Range<usize>, key: &str, message: String) -> DesignError {
        let (l, c) = self.line_col(span.start);
        DesignError {
            file: self.file.to_string(),
            line: Some(l),
            column: Some(c),
            key: Some(key.to_string()),
            message,
        }
    }

    pub(super) fn error_for<T>(&self, v: &Spanned<T>, key: &str, message: impl Into<String>) -> DesignError {
        self.error_at(v.span(), key, message.into())
    }

    /// A finite number, inside the key's range of [`LIMITS`] if it has one.
    pub(super) fn finite(&self, v: &Num, key: &str) -> Result<f64, DesignError> {
        let x = *v.get_ref();
        if !x.is_finite() {
            return Err(self.error_for(v, key, format!("must be a finite number, not {}", short(x))));
        }
        if let Some((lo, hi, unit)) = limits_of(key)
            && !(x >= lo && x <= hi)
        {
            let unit = match unit {
                "" => String::new(),
                "°" => "°".to_string(),
                u => format!(" {u}"),
            };
            return Err(self.error_for(
                v,
                key,
                format!("{} is out of range: give a value from {lo} to {hi}{unit}", short(x)),
            ));
        }
        Ok(x)
    }

    /// A positive finite number.
    pub(super) fn positive(&self, v: &Num, key: &str) -> Result<f64, DesignError> {
        let x = *v.get_ref();
        if x.is_finite() && x <= 0.0 {
            let range = limits_of(key).map_or(String::new(), |(lo, hi, unit)| {
                let unit =
                    if unit.is_empty() || unit == "°" { unit.to_string() } else { format!(" {unit}") };
                format!(": give a value from {lo} to {hi}{unit}")
            });
            return Err(self.error_for(v, key, format!("must be positive, not {}{range}", short(x))));
        }
        self.finite(v, key)
    }

    pub(super) fn nonnegative(&self, v: &Num, key: &str) -> Result<f64, DesignError> {
        let x = *v.get_ref();
        if x.is_finite() && x < 0.0 {
            let range = limits_of(key).map_or(String::new(), |(lo, hi, unit)| {
                let unit =
                    if unit.is_empty() || unit == "°" { unit.to_string() } else { format!(" {unit}") };
                format!(": give a value from {lo} to {hi}{unit}")
            });
            return Err(self.error_for(v, key, format!("must not be negative, not {}{range}", short(x))));
        }
        self.finite(v, key)
    }
}

/// `x` rounded up to `p` decimals (what was computed as 6.000000000000001 is 6).
pub(super) fn rounded_up(x: f64, p: i32) -> f64 {
    let k = 10f64.powi(p);
    (x * k - 1e-6).ceil() / k
}

/// A number for a message with at most `p` decimals, trailing zeros dropped.
pub fn decimals(x: f64, p: usize) -> String {
    if x != 0.0 && (x.abs() >= 1e6 || x.abs() < 10f64.powi(-(p as i32))) {
        return short(x);
    }
    let t = format!("{x:.p$}");
    let t = if t.contains('.') { t.trim_end_matches('0').trim_end_matches('.').to_string() } else { t };
    if t == "-0" { "0".into() } else { t }
}

/// A mass in grams for a message, with as many decimals as tell two close masses apart.
pub(super) fn grams(g: f64) -> String {
    let mut p = 1;
    while p < 6 && format!("{g:.p$}").parse::<f64>().is_ok_and(|r| r != g) {
        p += 1;
    }
    format!("{g:.p$}")
}

/// A number for a message: short, whatever its size (`1.000e300`, not 301 digits).
pub fn short(x: f64) -> String {
    if x != 0.0 && (x.abs() >= 1e6 || x.abs() < 1e-3) { format!("{x:.3e}") } else { format!("{x}") }
}

/// Maps a TOML or serde error onto the file, line, column and key.
pub(super) fn toml_error(src: &Source, e: &toml::de::Error) -> DesignError {
    let msg = e.message().trim().to_string();
    let (line, column) = match e.span() {
        Some(s) => {
            let (l, c) = src.line_col(s.start);
            (Some(l), Some(c))
        }
        None => (None, None),
    };
    // serde names the field in backticks: "unknown field `x`, expected …", "missing field `x`".
    let key = msg.split('`').nth(1).filter(|_| msg.contains("field")).map(str::to_string);
    let key = match (&key, e.span()) {
        (Some(k), Some(s))
            if msg.starts_with("missing field")
                && src.text[floor_boundary(src.text, s.start)..].starts_with('{') =>
        {
            // An inline table `key = { … }`: the key is the inline table's own.
            key_at(src.text, s.start).map(|t| format!("{t}.{k}"))
        }
        (Some(k), Some(s)) if msg.starts_with("missing field") => {
            // The span is the table the key is missing from, starting at its header:
            // read the table name up to the end of that line.
            let start = floor_boundary(src.text, s.start);
            let end = src.text[start..].find('\n').map_or(src.text.len(), |i| start + i);
            let table = enclosing_table(src.text, end);
            Some(if table.is_empty() { k.clone() } else { format!("{table}.{k}") })
        }
        (Some(k), Some(s)) => {
            // An unknown table `[zzz]`: its span is in the header.
            let ls = src.text[..floor_boundary(src.text, s.start)].rfind('\n').map_or(0, |i| i + 1);
            if src.text[ls..].trim_start().starts_with('[') {
                key_at(src.text, s.start)
            } else {
                let table = enclosing_table(src.text, s.start);
                Some(if table.is_empty() { k.clone() } else { format!("{table}.{k}") })
            }
        }
        // Wrong types, duplicate keys and the like: the key the span's value belongs to.
        (None, Some(s)) => key_at(src.text, s.start).or_else(|| {
            let t = enclosing_table(src.text, s.start);
            (!t.is_empty()).then_some(t)
        }),
        _ => key,
    };
    // `[[x]]` makes an array of tables, which no key of a design is.
    let at_array_header = e.span().is_some_and(|s| {
        let o = floor_boundary(src.text, s.start);
        let ls = src.text[..o].rfind('\n').map_or(0, |i| i + 1);
        src.text[ls..].trim_start().starts_with("[[")
    });
    let msg = match (&key, at_array_header) {
        (Some(k), true) => format!("`[[{k}]]` makes an array of tables: write the table as `[{k}]`"),
        _ => in_designer_words(
            &msg,
            key.as_deref(),
            e.span().map(|s| &src.text[floor_boundary(src.text, s.start)..]),
        ),
    };
    DesignError { file: src.file.to_string(), line, column, key, message: msg }
}

/// The unit a key's number is read in, for messages (`mm`, `°`, `g`, …).
fn unit_of(key: &str) -> Option<&'static str> {
    limits_of(key).map(|(_, _, u)| u).filter(|u| !u.is_empty() && !u.starts_with('×'))
}

/// A parser's message in a designer's words: what the file should say, in its units.
/// `rest`: the text from where the error is.
fn in_designer_words(msg: &str, key: Option<&str>, rest: Option<&str>) -> String {
    let number = match key.and_then(unit_of) {
        Some(u) => format!("a number ({u})"),
        None => "a number".to_string(),
    };
    if msg.starts_with("string values must be quoted") {
        // `shin = 102mm`: a number with its unit written after it.
        let word: String =
            rest.unwrap_or("").chars().take_while(|c| !c.is_whitespace() && *c != '#').collect();
        let digits = word
            .trim_start_matches(['-', '+'])
            .chars()
            .take_while(|c| c.is_ascii_digit() || *c == '.')
            .count();
        if digits > 0 && digits < word.trim_start_matches(['-', '+']).len() {
            let unit = key.and_then(unit_of).unwrap_or("the file's units");
            return format!("`{word}`: give a bare number in {unit}, without its unit");
        }
        return format!("`{word}` is not a value: give {number}, or text in quotes");
    }
    if let Some(got) = msg.strip_prefix("invalid type: ") {
        let got = got.split(", expected").next().unwrap_or(got);
        let want = msg.split(", expected ").nth(1).unwrap_or("");
        let want = match want {
            "f64" | "i64" | "a number" => number,
            "struct PostureFile" => {
                "a table like { hip = …, knee = …, ankle = …, tmt = … } (degrees)".to_string()
            }
            "struct RatiosFile" => "a table like { knee = …, ankle = …, tmt = … }".to_string(),
            "a boolean" | "bool" => "true or false".to_string(),
            w if w.starts_with("struct ") => "a table".to_string(),
            w => w.to_string(),
        };
        return format!("{got} is not what this key takes: give {want}");
    }
    if let Some(rest) = msg.strip_prefix("missing field `") {
        let field = rest.split('`').next().unwrap_or(rest);
        return format!("missing: give `{field}`");
    }
    msg.to_string()
}

/// The `[table]` header in force at a byte offset, plus the keys of the inline tables
/// (`key = { … }`, on this line or opened on an earlier one) the offset sits inside.
fn enclosing_table(text: &str, offset: usize) -> String {
    let offset = floor_boundary(text, offset);
    let before = &text[..offset];
    let mut table = String::new();
    let mut header_end = 0;
    let mut pos = 0;
    for line in before.split_inclusive('\n') {
        let t = line.trim();
        if t.starts_with('[')
            && !t.starts_with("[[")
            && let Some(end) = t.find(']')
        {
            table = t[1..end].trim().to_string();
            header_end = pos + line.len();
        }
        pos += line.len();
    }
    // Unclosed `{` between the header and the offset, each after its `key =`.
    let body = &before[header_end.min(before.len())..];
    let mut stack: Vec<String> = Vec::new();
    let mut in_str = false;
    for (i, ch) in body.char_indices() {
        match ch {
            '"' => in_str = !in_str,
            '{' if !in_str => {
                let head = &body[..i];
                let k = head.rfind('=').map(|e| {
                    let k = head[..e].trim_end();
                    let from = key_start(k);
                    k[from..].to_string()
                });
                stack.push(k.unwrap_or_default());
            }
            '}' if !in_str => {
                stack.pop();
            }
            _ => {}
        }
    }
    let mut path: Vec<String> = Vec::new();
    if !table.is_empty() {
        path.push(table);
    }
    path.extend(stack.into_iter().filter(|k| !k.is_empty()));
    path.join(".")
}

/// Where the bare key that ends a text starts (the text may hold any characters).
fn key_start(k: &str) -> usize {
    k.char_indices()
        .rev()
        .find(|(_, c)| !(c.is_ascii_alphanumeric() || *c == '_' || *c == '-' || *c == '.'))
        .map_or(0, |(j, c)| j + c.len_utf8())
}

/// The largest char boundary of a text at or below an offset.
fn floor_boundary(text: &str, offset: usize) -> usize {
    let mut o = offset.min(text.len());
    while !text.is_char_boundary(o) {
        o -= 1;
    }
    o
}

/// The dotted key of the value at a byte offset: the key before `=` that the offset
/// follows (on its line, or inside an inline table), in its table.
fn key_at(text: &str, offset: usize) -> Option<String> {
    let offset = floor_boundary(text, offset);
    let line_start = text[..offset].rfind('\n').map_or(0, |i| i + 1);
    let line = &text[line_start..];
    // An unknown table: its header is the key.
    let t = line.trim_start();
    if let Some(rest) = t.strip_prefix("[[") {
        return rest.find("]]").map(|e| rest[..e].trim().to_string());
    }
    if t.starts_with('[') && !t.starts_with("[[") {
        return t.find(']').map(|e| t[1..e].trim().to_string());
    }
    let head = &text[line_start..offset];
    let Some(eq) = head.rfind('=') else {
        // At the key itself (a duplicate): the key is what follows, up to its `=`.
        let rest = &text[offset..];
        let e = rest.find('=')?;
        let k = rest[..e].trim();
        let table = enclosing_table(text, offset);
        return (!k.is_empty())
            .then(|| if table.is_empty() { k.to_string() } else { format!("{table}.{k}") });
    };
    let k = head[..eq].trim_end();
    let from = key_start(k);
    let k = &k[from..];
    if k.is_empty() {
        return None;
    }
    let table = enclosing_table(text, offset);
    Some(if table.is_empty() { k.to_string() } else { format!("{table}.{k}") })
}

// ---------------------------------------------------------------------------------------
// The validated design, SI units.
