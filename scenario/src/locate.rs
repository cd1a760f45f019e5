//! Map field paths (`cell_types.epithelial.stiffness`, `energy[1].name`) to
//! line:column positions in RON text that has already parsed successfully.
//!
//! A small tolerant tokenizer walks the text and records where every struct
//! field, map key and sequence element starts. Enum variants and `Some(..)`
//! are transparent, matching the field paths used in validation messages.

use std::collections::BTreeMap;

/// A 1-based line and column (columns count characters).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct Position {
    /// Line, from 1.
    pub line: usize,
    /// Column, from 1.
    pub col: usize,
}

/// Whether `s` is a plain RON identifier.
pub fn is_identifier(s: &str) -> bool {
    let mut c = s.chars();
    matches!(c.next(), Some(f) if f.is_ascii_alphabetic() || f == '_')
        && c.all(|ch| ch.is_ascii_alphanumeric() || ch == '_')
}

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Ident(String),
    Str(String),
    Other,
    Punct(char),
}

fn tokenize(text: &str) -> Vec<(Tok, Position)> {
    let chars: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let (mut i, mut line, mut col) = (0usize, 1usize, 1usize);
    let n = chars.len();
    macro_rules! bump {
        () => {{
            if chars[i] == '\n' {
                line += 1;
                col = 1;
            } else {
                col += 1;
            }
            i += 1;
        }};
    }
    while i < n {
        let c = chars[i];
        let pos = Position { line, col };
        if c.is_whitespace() {
            bump!();
        } else if c == '/' && i + 1 < n && chars[i + 1] == '/' {
            while i < n && chars[i] != '\n' {
                bump!();
            }
        } else if c == '/' && i + 1 < n && chars[i + 1] == '*' {
            let mut depth = 0usize;
            while i < n {
                if chars[i] == '/' && i + 1 < n && chars[i + 1] == '*' {
                    depth += 1;
                    bump!();
                    bump!();
                } else if chars[i] == '*' && i + 1 < n && chars[i + 1] == '/' {
                    depth -= 1;
                    bump!();
                    bump!();
                    if depth == 0 {
                        break;
                    }
                } else {
                    bump!();
                }
            }
        } else if c == '"' {
            bump!();
            let mut s = String::new();
            while i < n && chars[i] != '"' {
                if chars[i] == '\\' && i + 1 < n {
                    bump!();
                }
                s.push(chars[i]);
                bump!();
            }
            if i < n {
                bump!();
            }
            out.push((Tok::Str(s), pos));
        } else if c == 'r' && i + 1 < n && (chars[i + 1] == '#' || chars[i + 1] == '"') {
            // Raw string r#"..."#.
            bump!();
            let mut hashes = 0;
            while i < n && chars[i] == '#' {
                hashes += 1;
                bump!();
            }
            if i < n {
                bump!();
            }
            let mut s = String::new();
            while i < n {
                if chars[i] == '"' && (1..=hashes).all(|k| i + k < n && chars[i + k] == '#') {
                    bump!();
                    for _ in 0..hashes {
                        bump!();
                    }
                    break;
                }
                s.push(chars[i]);
                bump!();
            }
            out.push((Tok::Str(s), pos));
        } else if c.is_alphabetic() || c == '_' {
            let mut s = String::new();
            while i < n && (chars[i].is_alphanumeric() || chars[i] == '_' || chars[i] == '#') {
                s.push(chars[i]);
                bump!();
            }
            out.push((Tok::Ident(s.trim_start_matches("r#").to_string()), pos));
        } else if "()[]{},:".contains(c) {
            bump!();
            out.push((Tok::Punct(c), pos));
        } else {
            // Numbers, chars, anything else: one opaque token per run.
            while i < n && !chars[i].is_whitespace() && !"()[]{},:\"".contains(chars[i]) {
                bump!();
            }
            out.push((Tok::Other, pos));
        }
    }
    out
}

#[derive(Debug)]
enum Kind {
    Struct,
    Seq,
    Map,
    Transparent,
}

#[derive(Debug)]
struct Frame {
    kind: Kind,
    prefix: String,
    index: usize,
    key: Option<String>,
}

/// Positions of every field path in a RON document.
#[derive(Clone, Debug, Default)]
pub struct Locator {
    paths: BTreeMap<String, Position>,
}

fn join(prefix: &str, key: &str) -> String {
    if prefix.is_empty() {
        key.to_string()
    } else {
        format!("{prefix}.{key}")
    }
}

impl Locator {
    /// Index `text`.
    pub fn new(text: &str) -> Locator {
        let toks = tokenize(text);
        let mut paths = BTreeMap::new();
        let mut stack: Vec<Frame> = Vec::new();
        let peek = |k: usize| toks.get(k).map(|t| &t.0);
        let mut k = 0;
        // Path of the value that starts at the current token.
        fn value_path(stack: &[Frame]) -> String {
            match stack.last() {
                None => String::new(),
                Some(f) => match f.kind {
                    Kind::Struct | Kind::Map => match &f.key {
                        Some(key) => join(&f.prefix, key),
                        None => f.prefix.clone(),
                    },
                    Kind::Seq => format!("{}[{}]", f.prefix, f.index),
                    Kind::Transparent => f.prefix.clone(),
                },
            }
        }
        while k < toks.len() {
            let (tok, pos) = &toks[k];
            // Keys: `ident :` in a struct, `"str" :` / `ident :` in a map.
            if let Some(Tok::Punct(':')) = peek(k + 1) {
                if let Some(f) = stack.last_mut() {
                    if matches!(f.kind, Kind::Struct | Kind::Map) {
                        let key = match tok {
                            Tok::Ident(s) | Tok::Str(s) => Some(s.clone()),
                            _ => None,
                        };
                        if let Some(key) = key {
                            paths.entry(join(&f.prefix, &key)).or_insert(*pos);
                            f.key = Some(key);
                        }
                        k += 2;
                        continue;
                    }
                }
            }
            match tok {
                Tok::Punct(',') => {
                    if let Some(f) = stack.last_mut() {
                        f.index += 1;
                        f.key = None;
                    }
                    k += 1;
                }
                Tok::Punct(')') | Tok::Punct(']') | Tok::Punct('}') => {
                    stack.pop();
                    k += 1;
                }
                _ => {
                    let path = value_path(&stack);
                    if !path.is_empty() {
                        paths.entry(path.clone()).or_insert(*pos);
                    }
                    match tok {
                        Tok::Ident(_) if peek(k + 1) == Some(&Tok::Punct('(')) => {
                            // Named struct or enum variant: `Name(` — transparent name,
                            // then the parenthesis opens the real frame.
                            if let Tok::Ident(name) = tok {
                                if name == "Some" {
                                    stack.push(Frame {
                                        kind: Kind::Transparent,
                                        prefix: path,
                                        index: 0,
                                        key: None,
                                    });
                                    k += 2;
                                    continue;
                                }
                            }
                            k += 1;
                            let is_struct = matches!(peek(k + 1), Some(Tok::Ident(_)))
                                && peek(k + 2) == Some(&Tok::Punct(':'));
                            stack.push(Frame {
                                kind: if is_struct { Kind::Struct } else { Kind::Seq },
                                prefix: path,
                                index: 0,
                                key: None,
                            });
                            k += 1;
                        }
                        Tok::Punct('(') => {
                            let is_struct = matches!(peek(k + 1), Some(Tok::Ident(_)))
                                && peek(k + 2) == Some(&Tok::Punct(':'));
                            stack.push(Frame {
                                kind: if is_struct { Kind::Struct } else { Kind::Seq },
                                prefix: path,
                                index: 0,
                                key: None,
                            });
                            k += 1;
                        }
                        Tok::Punct('[') => {
                            stack.push(Frame {
                                kind: Kind::Seq,
                                prefix: path,
                                index: 0,
                                key: None,
                            });
                            k += 1;
                        }
                        Tok::Punct('{') => {
                            stack.push(Frame {
                                kind: Kind::Map,
                                prefix: path,
                                index: 0,
                                key: None,
                            });
                            k += 1;
                        }
                        _ => k += 1,
                    }
                }
            }
        }
        Locator { paths }
    }

    /// Position of `field`, or of its closest located ancestor.
    pub fn find(&self, field: &str) -> Option<Position> {
        let mut f = field.to_string();
        loop {
            if let Some(p) = self.paths.get(&f) {
                return Some(*p);
            }
            let cut = f.rfind(['.', '['])?;
            f.truncate(cut);
            if f.is_empty() {
                return None;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_nested_fields() {
        let text = "Scenario(\n  name: \"x\", // c\n  cell_types: { \"epi\": (stiffness: -1.0) },\n  energy: [(name: \"a\"), (name: \"b\")],\n  stop: (convergence: Some((window: 0))),\n  initial: Random(count: 0),\n)";
        let l = Locator::new(text);
        assert_eq!(
            l.find("cell_types.epi.stiffness"),
            Some(Position { line: 3, col: 25 })
        );
        assert_eq!(l.find("energy[1].name"), Some(Position { line: 4, col: 26 }));
        assert_eq!(
            l.find("energy[1].params.width"),
            Some(Position { line: 4, col: 25 })
        );
        assert_eq!(
            l.find("stop.convergence.window"),
            Some(Position { line: 5, col: 29 })
        );
        assert_eq!(l.find("initial.count"), Some(Position { line: 6, col: 19 }));
        assert_eq!(l.find("nothing"), None);
    }
}
