//! A small scanner for the top level of a RON struct, `Name?(key: value, …)`:
//! the fields as written, each value as its text. It only splits; the values
//! are read by `ron` itself. Strings, characters, comments and nesting of
//! `()`, `[]` and `{}` are skipped over.

/// One `key: value` pair of the top level, as written.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Field {
    pub(crate) key: String,
    pub(crate) value: String,
}

/// Skip a string, char literal or comment starting at `i`; the index after it.
fn skip_atom(s: &[char], i: usize) -> usize {
    let n = s.len();
    match s[i] {
        '"' => {
            let mut j = i + 1;
            while j < n && s[j] != '"' {
                j += if s[j] == '\\' { 2 } else { 1 };
            }
            (j + 1).min(n)
        }
        '\'' => {
            let mut j = i + 1;
            while j < n && s[j] != '\'' {
                j += if s[j] == '\\' { 2 } else { 1 };
            }
            (j + 1).min(n)
        }
        '/' if i + 1 < n && s[i + 1] == '/' => {
            let mut j = i;
            while j < n && s[j] != '\n' {
                j += 1;
            }
            j
        }
        '/' if i + 1 < n && s[i + 1] == '*' => {
            let mut j = i + 2;
            while j + 1 < n && !(s[j] == '*' && s[j + 1] == '/') {
                j += 1;
            }
            (j + 2).min(n)
        }
        _ => i + 1,
    }
}

fn is_atom_start(s: &[char], i: usize) -> bool {
    matches!(s[i], '"' | '\'') || (s[i] == '/' && i + 1 < s.len() && matches!(s[i + 1], '/' | '*'))
}

/// Skip whitespace and comments.
fn skip_blank(s: &[char], mut i: usize) -> usize {
    while i < s.len() {
        if s[i].is_whitespace() {
            i += 1;
        } else if s[i] == '/' && i + 1 < s.len() && matches!(s[i + 1], '/' | '*') {
            i = skip_atom(s, i);
        } else {
            break;
        }
    }
    i
}

/// The fields of a struct-like RON text, or `None` if it is not one
/// (`()` and empty text have no fields).
pub(crate) fn struct_fields(text: &str) -> Option<Vec<Field>> {
    let s: Vec<char> = text.chars().collect();
    let n = s.len();
    let mut i = skip_blank(&s, 0);
    if i == n {
        return Some(Vec::new());
    }
    // An optional struct name.
    while i < n && (s[i].is_alphanumeric() || s[i] == '_') {
        i += 1;
    }
    i = skip_blank(&s, i);
    if i >= n || s[i] != '(' {
        return None;
    }
    i += 1;
    let mut fields = Vec::new();
    loop {
        i = skip_blank(&s, i);
        if i >= n {
            return None;
        }
        if s[i] == ')' {
            i += 1;
            break;
        }
        let k0 = i;
        while i < n && (s[i].is_alphanumeric() || s[i] == '_') {
            i += 1;
        }
        if i == k0 {
            return None;
        }
        let key: String = s[k0..i].iter().collect();
        i = skip_blank(&s, i);
        if i >= n || s[i] != ':' {
            return None;
        }
        i = skip_blank(&s, i + 1);
        let v0 = i;
        let mut depth = 0usize;
        while i < n {
            if is_atom_start(&s, i) {
                i = skip_atom(&s, i);
                continue;
            }
            match s[i] {
                '(' | '[' | '{' => depth += 1,
                ')' | ']' | '}' if depth == 0 => break,
                ')' | ']' | '}' => depth -= 1,
                ',' if depth == 0 => break,
                _ => {}
            }
            i += 1;
        }
        if i >= n || depth != 0 {
            return None;
        }
        let value: String = s[v0..i].iter().collect::<String>().trim_end().to_string();
        if value.is_empty() {
            return None;
        }
        fields.push(Field { key, value });
        if s[i] == ',' {
            i += 1;
        }
    }
    (skip_blank(&s, i) == n).then_some(fields)
}

/// `(a: 1, b: 2)`.
pub(crate) fn join(fields: &[Field]) -> String {
    let body: Vec<String> = fields.iter().map(|f| format!("{}: {}", f.key, f.value)).collect();
    format!("({})", body.join(", "))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn keys(text: &str) -> Option<Vec<(String, String)>> {
        struct_fields(text).map(|v| v.into_iter().map(|f| (f.key, f.value)).collect())
    }

    #[test]
    fn splits_the_top_level() {
        let got =
            keys(r#"Cfg( a: 1, b: [1, (2, 3)], c: "x, ) y", /* c */ d: Some(2.5) , e: 'x', )"#).unwrap();
        let want = [
            ("a", "1"),
            ("b", "[1, (2, 3)]"),
            ("c", "\"x, ) y\""),
            ("d", "Some(2.5)"),
            ("e", "'x'"),
        ];
        assert_eq!(got.len(), want.len());
        for ((k, v), (wk, wv)) in got.iter().zip(want) {
            assert_eq!((k.as_str(), v.as_str()), (wk, wv));
        }
        assert_eq!(keys("()"), Some(vec![]));
        assert_eq!(keys("  "), Some(vec![]));
        assert_eq!(keys("(a: 1 // why\n, b: 2)").unwrap().len(), 2);
        for bad in ["[1, 2]", "5", "(a 1)", "(a: 1", "(a: 1) x", "(: 1)", "(a: )"] {
            assert_eq!(keys(bad), None, "{bad}");
        }
    }
}
