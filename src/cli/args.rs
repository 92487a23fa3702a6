//! What the design-study commands ([`super::sweep`], [`super::sensitivity`]) share with every
//! program that runs them: the `mbody` command on a model file, an example on its compiled
//! model. A command line is read from its arguments as text; a mistake is a message that says
//! what is wrong and, where it can be told, what would be right, shown with the command's usage
//! line and where its help is ([`usage_error`]).

use mbody_core::ModelInfo;
use std::io::Write;

/// Exit code 0: done.
pub const EXIT_OK: i32 = 0;
/// Exit code 1: the model has errors, or the job failed (its output could not be written).
pub const EXIT_FAILED: i32 = 1;
/// Exit code 2: the command line is wrong, or an input file cannot be read.
pub const EXIT_USAGE: i32 = 2;

/// What a command line asks for.
#[derive(Debug, PartialEq)]
pub enum Parsed<T> {
    /// Run with these options.
    Run(T),
    /// Print the command's help (`-h`, `--help`).
    Help,
}

/// Where the model of a command comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Form {
    /// A model file named on the command line (`mbody sweep FILE.mbd …`).
    File,
    /// The model compiled into the program (`mudbike sweep …`): a file argument is an error.
    Compiled,
}

/// The text of a usage error of `command` (`mbody sweep`): the message, the usage line and
/// where the help is.
pub fn usage_error(command: &str, usage: &str, message: &str) -> String {
    format!("{command}: {message}\n\nusage: {usage}\nmore: `{command} --help`")
}

/// One argument `a` as a flag and its inline value (`--out=x.csv`): the flags in `whole` keep
/// their `=`, since their values are `NAME=VALUE` themselves (`--set k=2`).
pub fn split_flag(a: &str, whole: &[&str]) -> (String, Option<String>) {
    match a.split_once('=') {
        Some((f, v)) if f.starts_with("--") && !whole.contains(&f) => {
            (f.to_string(), Some(v.to_string()))
        }
        _ => (a.to_string(), None),
    }
}

/// The `NAME=VALUE` of a `--set`, its value a finite number, or what is wrong with it.
pub fn set_pair(v: &str) -> Result<(String, f64), String> {
    let (name, x) = v
        .split_once('=')
        .ok_or_else(|| format!("--set needs NAME=VALUE, got `{v}`"))?;
    match x.trim().parse::<f64>() {
        Ok(x) if x.is_finite() => Ok((name.trim().to_string(), x)),
        _ => Err(format!("--set {name} needs a finite number, got `{x}`")),
    }
}

/// The indices of the `--pin` coordinates, in the order named, or the message for a name that
/// is no coordinate.
pub fn pins(info: &ModelInfo, names: &[String]) -> Result<Vec<usize>, String> {
    names
        .iter()
        .map(|name| {
            info.coordinate_index(name).ok_or_else(|| {
                format!(
                    "--pin: no coordinate is named `{name}`; the coordinates are {}",
                    info.coordinate_names().join(", ")
                )
            })
        })
        .collect()
}

/// Writes `text` to `out` and flushes it. A closed pipe (`… | head`) is no error: the reader
/// wanted no more, so the rest is dropped (Rust ignores SIGPIPE, so it is an `EPIPE` error here).
pub(crate) fn write_out(out: &mut dyn Write, text: &str) -> std::io::Result<()> {
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        result => result,
    }
}

/// Writes `text` to `out` ([`write_out`]): [`EXIT_OK`], or [`EXIT_FAILED`] with a message
/// headed by `command` on `err` where it cannot be written.
pub(crate) fn emit(out: &mut dyn Write, err: &mut dyn Write, command: &str, text: &str) -> i32 {
    match write_out(out, text) {
        Ok(()) => EXIT_OK,
        Err(e) => {
            let _ = writeln!(err, "{command}: cannot write to standard output: {e}");
            EXIT_FAILED
        }
    }
}

/// A file argument where the model is compiled in: what is wrong, for the usage error.
pub(crate) fn no_file(argument: &str) -> String {
    format!(
        "`{argument}`: this program's model is compiled into it, so it takes no model file \
         (the `mbody` command runs a model file: `mbody sweep FILE.mbd …`, `mbody sensitivity \
         FILE.mbd …`)"
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flags_split_where_their_values_are_no_pairs() {
        assert_eq!(
            split_flag("--out=a.csv", &["--set"]),
            ("--out".to_string(), Some("a.csv".to_string()))
        );
        assert_eq!(split_flag("--set=k=2", &["--set"]).1, None);
        assert_eq!(set_pair("k = 2").expect("a pair"), ("k".to_string(), 2.0));
        assert!(set_pair("k").is_err());
        assert!(set_pair("k=inf").is_err());
    }
}
