//! A layout mismatch said in a line or two: abi_stable's report of the
//! differing types (hundreds of lines of layouts) reduced to where the
//! difference is and what it is, with what to do about it.

use abi_stable::abi_stability::abi_checking::{AbiInstability, AbiInstabilityErrors};
use abi_stable::library::LibraryError;
use abi_stable::type_layout::TLFieldOrFunction;

fn step(f: &TLFieldOrFunction) -> String {
    match f {
        TLFieldOrFunction::Field(f) => format!("{} ({})", f.name(), f.layout().name()),
        TLFieldOrFunction::Function(f) => format!("{} (fn)", f.name.as_str()),
    }
}

fn what(e: &AbiInstability) -> String {
    use AbiInstability as A;
    match e {
        A::FieldCountMismatch(v) => format!("{} fields expected, {} found", v.expected, v.found),
        A::UnexpectedField(v) => format!(
            "field `{}: {}` expected, `{}: {}` found",
            v.expected.name(),
            v.expected.full_type(),
            v.found.name(),
            v.found.full_type()
        ),
        A::Name(v) => format!("type `{}` expected, `{}` found", v.expected, v.found),
        A::Size(v) => format!("{} bytes expected, {} found", v.expected, v.found),
        A::Alignment(v) => format!("alignment {} expected, {} found", v.expected, v.found),
        A::MismatchedPrimitive(v) => format!("{:?} expected, {:?} found", v.expected, v.found),
        A::MismatchedPrefixSize(v) => {
            format!("prefix of {} fields expected, {} found", v.expected, v.found)
        }
        A::PackageVersion(v) => format!("tessera-abi {} expected, {} found", v.expected, v.found),
        A::Package(v) => format!("package `{}` expected, `{}` found", v.expected, v.found),
        A::TooManyVariants(v) => format!("{} variants expected, {} found", v.expected, v.found),
        A::UnexpectedVariant(v) => format!("variant `{}` expected, `{}` found", v.expected, v.found),
        _ => "the layouts differ".to_string(),
    }
}

/// `(short, full)`: where and how the interfaces differ, in a line or two,
/// and abi_stable's whole report.
pub(crate) fn summarize(e: &LibraryError) -> (String, String) {
    let full = e.to_string();
    let short = match e {
        LibraryError::AbiInstability(boxed) => match boxed.downcast_ref::<AbiInstabilityErrors>() {
            Some(errs) => {
                let mut lines: Vec<String> = Vec::new();
                for err in errs.errors.iter() {
                    let mut path = vec![errs.interface.name().to_string()];
                    path.extend(err.stack_trace.iter().map(|s| step(&s.expected)));
                    let whats: Vec<String> = err.errs.iter().map(what).collect();
                    let line = format!("{}: {}", path.join(" → "), whats.join(", "));
                    if !lines.contains(&line) {
                        lines.push(line);
                    }
                }
                if lines.is_empty() {
                    return (from_text(&full), full);
                }
                let n = lines.len();
                lines.truncate(2);
                let mut s = lines.join("; ");
                if n > 2 {
                    s.push_str(&format!(" (and {} more)", n - 2));
                }
                s
            }
            None => from_text(&full),
        },
        _ => from_text(&full),
    };
    (short, full)
}

/// The first non-blank line after line `i` of `lines`, trimmed.
fn next_value(lines: &[&str], i: usize) -> Option<String> {
    lines[i + 1..]
        .iter()
        .map(|l| l.trim())
        .find(|l| !l.is_empty())
        .map(str::to_string)
}

/// The short form read from abi_stable's text when its error is not the
/// typed list: the type whose layout differs (`Layout of expected type:` →
/// `type:`), the fields on the way to it (`field_name:` after `inside:`),
/// and each `Error:` with its `Expected:`/`Found:` values.
fn from_text(full: &str) -> String {
    let lines: Vec<&str> = full.lines().collect();
    let expected_at = lines.iter().position(|l| l.trim() == "Layout of expected type:");
    let ty = expected_at
        .and_then(|i| lines[i..].iter().find_map(|l| l.trim().strip_prefix("type:")))
        .map(str::to_string);
    let inside = lines
        .iter()
        .position(|l| l.contains("error(s)inside:") || l.contains("error(s) inside:"));
    let path: Vec<String> = match (inside, expected_at) {
        (Some(a), Some(b)) if a < b => lines[a..b]
            .iter()
            .filter_map(|l| l.trim().strip_prefix("field_name:"))
            .map(str::to_string)
            .collect(),
        _ => Vec::new(),
    };
    let mut errors: Vec<String> = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        let Some(what) = l.strip_prefix("Error:") else {
            continue;
        };
        let value = |key: &str| {
            lines[i + 1..]
                .iter()
                .take(8)
                .position(|m| m.trim() == key)
                .and_then(|k| next_value(&lines, i + 1 + k))
        };
        let e = match (value("Expected:"), value("Found:")) {
            (Some(x), Some(y)) => format!("{}: {x} expected, {y} found", what.trim()),
            _ => what.trim().to_string(),
        };
        if !errors.contains(&e) {
            errors.push(e);
        }
    }
    let mut s = match ty {
        Some(t) => format!("type `{t}`"),
        None => "the root module".to_string(),
    };
    if !path.is_empty() {
        s.push_str(&format!(" (field {})", path.join(" → ")));
    }
    if errors.is_empty() {
        s.push_str(": the layouts differ");
    } else {
        let n = errors.len();
        errors.truncate(2);
        s.push_str(&format!(": {}", errors.join("; ")));
        if n > 2 {
            s.push_str(&format!(" (and {} more)", n - 2));
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::from_text;

    /// The shape of abi_stable's report (abridged from a real one: a root
    /// module of another package), with a second error added.
    const REPORT: &str = "Compared <this>:
    --- Type Layout ---
    type:PrefixRef<'a, TesseraPlugin>

0 error(s).

1 error(s)inside:
    <other>

    field_name:0
    type:TesseraPlugin

Layout of expected type:
    --- Type Layout ---
    type:TesseraPlugin
    size:40 align:8
        fields:
            field_name:interface_version
            type:u32

Layout of found type:
    --- Type Layout ---
    type:TesseraPlugin


Error:mismatched package
Expected:
    tessera-abi
Found:
    clock_fate

Error:too many fields
Expected:
    16
Found:
    17
";

    #[test]
    fn the_report_is_said_in_one_line() {
        assert_eq!(
            from_text(REPORT),
            "type `TesseraPlugin` (field 0): mismatched package: tessera-abi expected, clock_fate found; \
             too many fields: 16 expected, 17 found"
        );
        assert_eq!(from_text("something else"), "the root module: the layouts differ");
    }
}
