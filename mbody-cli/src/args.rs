//! The command line: `mbody SUBCOMMAND [OPTIONS] ARGS`, read with lexopt. Each subcommand module
//! reads its own options with [`lexopt::Parser`] and owns its help text; a mistake is a [`Usage`]
//! error that says what is wrong, shows the subcommand's usage line and where the help is. What
//! the design studies share with the examples' command line (`sweep`, `sensitivity`) is
//! [`mbody::cli::args`]'s, re-exported here.

use crate::exit::{Code, error_line};
pub use mbody::cli::args::{Parsed, set_pair, split_flag};

/// A command line that cannot be run.
#[derive(Debug)]
pub struct Usage {
    /// What is wrong and, where it can be told, what would be right.
    pub message: String,
    /// The subcommand (`None`: the command line before it).
    pub subcommand: Option<&'static str>,
    /// The usage line shown under the message.
    pub usage: String,
}

impl Usage {
    /// A usage error of `subcommand`.
    pub fn new(
        subcommand: &'static str,
        usage: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        Usage {
            message: message.into(),
            subcommand: Some(subcommand),
            usage: usage.into(),
        }
    }

    /// Writes the error to standard error; the run ends with [`Code::Usage`].
    pub fn report(&self) -> Code {
        let command = match self.subcommand {
            Some(s) => format!("mbody {s}"),
            None => "mbody".to_string(),
        };
        error_line(&mbody::cli::args::usage_error(
            &command,
            &self.usage,
            &self.message,
        ));
        Code::Usage
    }
}

/// The error of lexopt as a usage error of `subcommand`.
pub fn lexopt_error(subcommand: &'static str, usage: &str, e: lexopt::Error) -> Usage {
    Usage::new(subcommand, usage, e.to_string())
}

/// The arguments after the subcommand, as text: the file first, then the study's options.
pub fn rest(
    parser: &mut lexopt::Parser,
    subcommand: &'static str,
    usage: &str,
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
