//! `mbody`: the model files of the mbody toolkit from the command line, with no Rust to write.
//!
//! `main` reads the subcommand's name and hands the rest of the command line to its module, one
//! module per subcommand ([`check`], [`codegen`], [`report`], [`info`],
//! [`linearize`], [`sweep`], [`plot`], [`sensitivity`], [`optimize`], [`serve`]), each with its
//! options, help text and run (`sweep`, `sensitivity` and `optimize` are [`mbody::cli`]'s, which
//! the examples run too);
//! [`exit`] holds the exit codes and the output streams, [`input`] the reading of a model file,
//! [`diagnostics`] the two forms of a model's errors, [`arrays`] the named arrays that
//! [`npz`] and [`mat`] write for `linearize`.

mod args;
mod arrays;
mod check;
mod codegen;
mod diagnostics;
mod exit;
mod info;
mod input;
mod linearize;
mod mat;
mod npz;
mod optimize;
mod plot;
mod report;
mod sensitivity;
mod serve;
mod sweep;

use args::{Parsed, Usage};
use exit::{Code, Stdout};
use std::process::ExitCode;

const USAGE: &str = "mbody <SUBCOMMAND> [OPTIONS] FILE.mbd...";

/// A subcommand: its name, its line in `mbody --help`, its help text, and what reads the rest of
/// the command line and runs it.
struct Subcommand {
    name: &'static str,
    summary: &'static str,
    help: fn() -> String,
    run: fn(&mut lexopt::Parser, &mut Stdout) -> Code,
}

/// The subcommands, in the order of `mbody --help`.
const SUBCOMMANDS: &[Subcommand] = &[
    Subcommand {
        name: "check",
        summary: check::SUMMARY,
        help: || check::HELP.to_string(),
        run: |p, out| subcommand(check::Options::parse(p), check::HELP, out, check::run),
    },
    Subcommand {
        name: "codegen",
        summary: codegen::SUMMARY,
        help: || codegen::HELP.to_string(),
        run: |p, out| subcommand(codegen::Options::parse(p), codegen::HELP, out, codegen::run),
    },
    Subcommand {
        name: "report",
        summary: report::SUMMARY,
        help: || report::HELP.to_string(),
        run: |p, out| subcommand(report::Options::parse(p), report::HELP, out, report::run),
    },
    Subcommand {
        name: "info",
        summary: info::SUMMARY,
        help: || info::HELP.to_string(),
        run: |p, out| subcommand(info::Options::parse(p), info::HELP, out, info::run),
    },
    Subcommand {
        name: "linearize",
        summary: linearize::SUMMARY,
        help: || linearize::HELP.to_string(),
        run: |p, out| {
            subcommand(
                linearize::Options::parse(p),
                linearize::HELP,
                out,
                linearize::run,
            )
        },
    },
    Subcommand {
        name: "sweep",
        summary: sweep::SUMMARY,
        help: sweep::help,
        run: |p, out| subcommand(sweep::parse(p), &sweep::help(), out, sweep::run),
    },
    Subcommand {
        name: "plot",
        summary: plot::SUMMARY,
        help: || plot::HELP.to_string(),
        run: |p, out| subcommand(plot::Options::parse(p), plot::HELP, out, plot::run),
    },
    Subcommand {
        name: "sensitivity",
        summary: sensitivity::SUMMARY,
        help: sensitivity::help,
        run: |p, out| {
            subcommand(
                sensitivity::parse(p),
                &sensitivity::help(),
                out,
                sensitivity::run,
            )
        },
    },
    Subcommand {
        name: "optimize",
        summary: optimize::SUMMARY,
        help: || optimize::HELP.to_string(),
        run: |p, out| {
            subcommand(
                optimize::Options::parse(p),
                optimize::HELP,
                out,
                optimize::run,
            )
        },
    },
    Subcommand {
        name: "serve",
        summary: serve::SUMMARY,
        help: || serve::HELP.to_string(),
        run: |p, out| subcommand(serve::Options::parse(p), serve::HELP, out, serve::run),
    },
];

fn main() -> ExitCode {
    let mut out = Stdout::default();
    let code = run(&mut lexopt::Parser::from_env(), &mut out);
    ExitCode::from(code as u8)
}

/// Runs the command line that `parser` holds.
fn run(parser: &mut lexopt::Parser, out: &mut Stdout) -> Code {
    use lexopt::Arg::{Long, Short, Value};
    let wrong = |message: String| Usage {
        message,
        subcommand: None,
        usage: USAGE.to_string(),
    };
    let arg = match parser.next() {
        Ok(a) => a,
        Err(e) => return wrong(e.to_string()).report(),
    };
    match arg {
        Some(Short('h') | Long("help")) => out.emit(&help()),
        Some(Short('V') | Long("version")) => {
            out.emit(&format!("mbody {}\n", env!("CARGO_PKG_VERSION")))
        }
        Some(Value(name)) => match name.to_str() {
            Some("help") => help_on(parser, out),
            Some(name) if let Some(s) = find(name) => (s.run)(parser, out),
            _ => wrong(format!(
                "no subcommand `{}`: the subcommands are {}",
                name.to_string_lossy(),
                subcommand_list()
            ))
            .report(),
        },
        Some(other) => wrong(other.unexpected().to_string()).report(),
        None => wrong(format!(
            "no subcommand given: the subcommands are {}",
            subcommand_list()
        ))
        .report(),
    }
}

/// Runs a subcommand whose options `parsed` holds, or prints its help.
fn subcommand<T>(
    parsed: Result<Parsed<T>, Usage>,
    help: &str,
    out: &mut Stdout,
    run: fn(&T, &mut Stdout) -> Code,
) -> Code {
    match parsed {
        Ok(Parsed::Run(options)) => run(&options, out),
        Ok(Parsed::Help) => out.emit(&format!("{help}\n")),
        Err(usage) => usage.report(),
    }
}

/// `mbody help [SUBCOMMAND]`.
fn help_on(parser: &mut lexopt::Parser, out: &mut Stdout) -> Code {
    const HELP_USAGE: &str = "mbody help [SUBCOMMAND]";
    let wrong = |message: String| Usage::new("help", HELP_USAGE, message);
    let mut names = Vec::new();
    loop {
        match parser.next() {
            Ok(Some(lexopt::Arg::Value(v))) => names.push(v),
            Ok(Some(other)) => return wrong(other.unexpected().to_string()).report(),
            Ok(None) => break,
            Err(e) => return wrong(e.to_string()).report(),
        }
    }
    match names.as_slice() {
        [] => out.emit(&help()),
        [name] => match name.to_str() {
            Some("help") => out.emit(&help()),
            Some(name) if let Some(s) = find(name) => out.emit(&format!("{}\n", (s.help)())),
            _ => wrong(format!(
                "no subcommand `{}`: the subcommands are {}",
                name.to_string_lossy(),
                subcommand_list()
            ))
            .report(),
        },
        _ => wrong("one subcommand at a time".to_string()).report(),
    }
}

/// The subcommand called `name`.
fn find(name: &str) -> Option<&'static Subcommand> {
    SUBCOMMANDS.iter().find(|s| s.name == name)
}

/// The subcommands' names, for messages.
fn subcommand_list() -> String {
    let names: Vec<String> = SUBCOMMANDS
        .iter()
        .map(|s| format!("`{}`", s.name))
        .collect();
    names.join(", ")
}

/// `mbody --help`.
fn help() -> String {
    let mut s = format!(
        "mbody {}: planar multibody model files (`.mbd`) from the command line.\n\n\
         usage: {USAGE}\n\nsubcommands:\n",
        env!("CARGO_PKG_VERSION")
    );
    for c in SUBCOMMANDS {
        s.push_str(&format!("  {:<11} {}\n", c.name, c.summary));
    }
    s.push_str(&format!(
        "  {:<11} {}\n",
        "help", "this text, or a subcommand's help: `mbody help check`"
    ));
    s.push_str(
        "\noptions:\n\
         \x20 -h, --help     this text; `mbody SUBCOMMAND --help`: that subcommand's\n\
         \x20 -V, --version  the version\n\
         \nexit codes:\n\
         \x20 0  done; for `check`, every file is a valid model\n\
         \x20 1  a model has errors, or the job failed (its output could not be written)\n\
         \x20 2  the command line is wrong, or an input file cannot be read as model text\n",
    );
    s
}
