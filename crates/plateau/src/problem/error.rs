//! Errors of problem files, and the translation of a TOML byte span into a 1-based line, column
//! and dotted key path.

use std::ops::Range;
use std::path::PathBuf;

use crate::curves::CurveError;
use crate::io::IoError;
use crate::shapes::ShapeError;

/// A problem file that cannot be read, parsed, validated or turned into an initial surface.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ProblemError {
    /// The file cannot be read.
    #[error("{}: {source}", .path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The file is not valid TOML, or does not fit the schema (unknown key, wrong type, missing
    /// key).
    #[error("line {line}, column {column}{}: {message}", fmt_key(.key_path))]
    Parse {
        /// 1-based line.
        line: usize,
        /// 1-based column (in characters).
        column: usize,
        /// The dotted key path at the error, e.g. `boundary[1].curve.radius`, when it can be
        /// recovered from the text.
        key_path: Option<String>,
        /// The TOML parser's message.
        message: String,
    },
    /// A value has the right type but is not allowed (out of range, unknown name, inconsistent
    /// with another key).
    #[error("{}{key_path}: {message}", fmt_line(*.line))]
    Invalid {
        /// The dotted key path, e.g. `boundary[1].curve.radius` (array indices from 0).
        key_path: String,
        /// 1-based line of the value, when known.
        line: Option<usize>,
        /// The reason.
        message: String,
    },
    /// A curve of a `[[boundary]]` table is invalid.
    #[error("{}{key_path}: {source}", fmt_line(*.line))]
    Curve {
        /// The key path of the offending curve key, e.g. `boundary[0].curve.x`.
        key_path: String,
        /// 1-based line of the curve, when known.
        line: Option<usize>,
        /// What is wrong.
        source: CurveError,
    },
    /// The generator of `[surface]` rejected its parameters.
    #[error("{key_path}: {source}")]
    Shape {
        /// `surface.params.NAME` or `surface.generator`.
        key_path: String,
        /// The generator's error.
        source: ShapeError,
    },
    /// The mesh file of `[surface]` cannot be loaded.
    #[error("surface.mesh: {source}")]
    Mesh {
        /// The loader's error.
        source: IoError,
    },
    /// The initial surface's boundary does not fit the `[[boundary]]` curves.
    #[error("boundary: {source}")]
    Boundary {
        /// Which loop failed and by how much.
        source: CurveError,
    },
}

fn fmt_key(k: &Option<String>) -> String {
    k.as_ref().map_or(String::new(), |k| format!(" (key {k})"))
}

fn fmt_line(l: Option<usize>) -> String {
    l.map_or(String::new(), |l| format!("line {l}: "))
}

/// 1-based line and column (in characters) of byte `offset` in `src`.
pub(crate) fn line_col(src: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(src.len());
    while !src.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &src[..offset];
    let line = before.matches('\n').count() + 1;
    let start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[start..].chars().count() + 1)
}

/// The dotted key path at the byte span `span` of `src`: the enclosing `[table]` or
/// `[[array]]` header (array tables numbered from 0), the keys of enclosing inline tables and
/// arrays, and the key itself (the span's text when the span is a key, else the key whose value
/// the span is in).
pub(crate) fn key_path_at(src: &str, span: &Range<usize>) -> Option<String> {
    let start = span.start.min(src.len());
    if !src.is_char_boundary(start) {
        return None;
    }
    let mut header: Vec<String> = Vec::new();
    let mut arrays: Vec<(String, usize)> = Vec::new();
    // Keys of the enclosing inline tables and arrays; `pending` is the key whose value is open.
    let mut stack: Vec<Option<String>> = Vec::new();
    let mut pending: Option<String> = None;
    let mut word = String::new();
    let mut line_start = true;
    let mut chars = src[..start].chars().peekable();
    while let Some(c) = chars.next() {
        if line_start && stack.is_empty() && c == '[' {
            // A table header: `[name]` or `[[name]]`, up to the end of the line.
            let mut text = String::new();
            for d in chars.by_ref() {
                if d == '\n' {
                    break;
                }
                text.push(d);
            }
            let text = text.split('#').next().unwrap_or("").trim().to_string();
            if let Some(name) = text.strip_prefix('[') {
                let name = name.trim_end_matches(']').trim().to_string();
                let n = match arrays.iter_mut().find(|(k, _)| *k == name) {
                    Some((_, n)) => {
                        *n += 1;
                        *n
                    }
                    None => {
                        arrays.push((name.clone(), 0));
                        0
                    }
                };
                header = vec![format!("{name}[{n}]")];
            } else {
                header = vec![text.trim_end_matches(']').trim().to_string()];
            }
            pending = None;
            word.clear();
            line_start = true;
            continue;
        }
        if !c.is_whitespace() {
            line_start = false;
        }
        match c {
            '#' => {
                for d in chars.by_ref() {
                    if d == '\n' {
                        break;
                    }
                }
                if stack.is_empty() {
                    pending = None;
                }
                word.clear();
                line_start = true;
            }
            '"' | '\'' => {
                let mut s = String::new();
                let mut escaped = false;
                for d in chars.by_ref() {
                    if c == '"' && d == '\\' && !escaped {
                        escaped = true;
                        continue;
                    }
                    if d == c && !escaped {
                        break;
                    }
                    escaped = false;
                    s.push(d);
                }
                word = s;
            }
            '=' => pending = Some(std::mem::take(&mut word)),
            '{' | '[' => {
                stack.push(pending.take());
                word.clear();
            }
            '}' | ']' => {
                pending = stack.pop().flatten();
                word.clear();
            }
            ',' => {
                pending = None;
                word.clear();
            }
            '\n' => {
                if stack.is_empty() {
                    pending = None;
                }
                word.clear();
                line_start = true;
            }
            c if c.is_alphanumeric() || c == '_' || c == '-' || c == '.' => {
                if word.ends_with(' ') {
                    word.clear();
                }
                word.push(c);
            }
            c if c.is_whitespace() => {
                if !word.is_empty() && !word.ends_with(' ') {
                    word.push(' ');
                }
            }
            _ => word.clear(),
        }
    }
    let end = span.end.clamp(start, src.len());
    let text = src.get(start..end).unwrap_or("").trim();
    let after = src.get(end..).unwrap_or("").trim_start();
    let is_key = !text.is_empty()
        && !text.starts_with(['{', '[', '"', '\''])
        && after.starts_with('=')
        && !after.starts_with("==");
    let key_here = if is_key {
        Some(text.trim_matches(['"', '\'']).to_string())
    } else {
        pending
    };
    let mut path: Vec<String> = header;
    path.extend(stack.into_iter().flatten());
    path.extend(key_here);
    let path: Vec<String> = path
        .into_iter()
        .map(|k| k.trim().to_string())
        .filter(|k| !k.is_empty())
        .collect();
    if path.is_empty() {
        None
    } else {
        Some(path.join("."))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn path(src: &str, needle: &str) -> Option<String> {
        let i = src.find(needle).unwrap();
        key_path_at(src, &(i..i + needle.len()))
    }

    #[test]
    fn key_paths() {
        let src = "name = \"a\"\n[surface]\ngenerator = \"x\"\nbogus = 1\n[[boundary]]\ncurve = { type = \"circle\" }\n[[boundary]]\ncurve = { type = \"circle\", radius = \"big\" }\n[output]\nformats = [\"obj\", 3]\n[[boundary]]\ncurve = { type = \"polyline\", points = [\n  [0, 0, 0],\n  [1, 0, \"q\"],\n] }\n";
        assert_eq!(path(src, "bogus").as_deref(), Some("surface.bogus"));
        assert_eq!(
            path(src, "\"big\"").as_deref(),
            Some("boundary[1].curve.radius")
        );
        assert_eq!(path(src, "3]").as_deref(), Some("output.formats"));
        assert_eq!(path(src, "\"a\"").as_deref(), Some("name"));
        assert_eq!(
            path(src, "\"q\"").as_deref(),
            Some("boundary[2].curve.points")
        );
        assert_eq!(line_col(src, src.find("bogus").unwrap()), (4, 1));
    }
}
