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
                let n = lines.len();
                lines.truncate(2);
                let mut s = lines.join("; ");
                if n > 2 {
                    s.push_str(&format!(" (and {} more)", n - 2));
                }
                s
            }
            None => first_line(&full),
        },
        _ => first_line(&full),
    };
    (short, full)
}

fn first_line(s: &str) -> String {
    s.lines()
        .find(|l| !l.trim().is_empty())
        .unwrap_or(s)
        .trim()
        .to_string()
}
