//! The command line: `mbody SUBCOMMAND [OPTIONS] ARGS`, read with lexopt. Each subcommand module
//! reads its own options with [`lexopt::Parser`] and owns its help text; a mistake is a [`Usage`]
//! error that says what is wrong, shows the subcommand's usage line and where the help is.

use crate::exit::{Code, error_line};

/// What a subcommand's command line asks for.
pub enum Parsed<T> {
    /// Run with these options.
    Run(T),
    /// Print the subcommand's help (`-h`, `--help`).
    Help,
}

/// A command line that cannot be run.
#[derive(Debug)]
pub struct Usage {
    /// What is wrong and, where it can be told, what would be right.
    pub message: String,
    /// The subcommand (`None`: the command line before it).
    pub subcommand: Option<&'static str>,
    /// The usage line shown under the message.
    pub usage: &'static str,
}

impl Usage {
    /// A usage error of `subcommand`.
    pub fn new(subcommand: &'static str, usage: &'static str, message: impl Into<String>) -> Self {
        Usage {
            message: message.into(),
            subcommand: Some(subcommand),
            usage,
        }
    }

    /// Writes the error to standard error; the run ends with [`Code::Usage`].
    pub fn report(&self) -> Code {
        let (prefix, help) = match self.subcommand {
            Some(s) => (format!("mbody {s}"), format!("mbody {s} --help")),
            None => ("mbody".to_string(), "mbody --help".to_string()),
        };
        error_line(&format!(
            "{prefix}: {}\n\nusage: {}\nmore: `{help}`",
            self.message, self.usage
        ));
        Code::Usage
    }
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

/// The error of lexopt as a usage error of `subcommand`.
pub fn lexopt_error(subcommand: &'static str, usage: &'static str, e: lexopt::Error) -> Usage {
    Usage::new(subcommand, usage, e.to_string())
}

/// The arguments after the subcommand, as text: the file first, then the study's options.
pub fn rest(
    parser: &mut lexopt::Parser,
    subcommand: &'static str,
    usage: &'static str,
) -> Result<Vec<String>, Usage> {
    let raw: Vec<std::ffi::OsString> = parser
        .raw_args()
        .map_err(|e| lexopt_error(subcommand, usage, e))?
        .collect();
    raw.into_iter()
        .map(|a| {
            a.into_string().map_err(|a| {
                Usage::new(
                    subcommand,
                    usage,
                    format!(
                        "`{}` is not UTF-8: give arguments as UTF-8 text",
                        a.to_string_lossy()
                    ),
                )
            })
        })
        .collect()
}
