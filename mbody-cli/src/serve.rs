//! `mbody serve FILE.mbd`: the model's page on `http://127.0.0.1:PORT/`, following the file. The
//! model is the compiler's evaluated model of the file; the server is the facade's live server
//! ([`mbody::serve::Server::live`]), whose source here reads and compiles the file again when it
//! changes: a file that compiles replaces the model and the page's form, one that does not (or
//! that cannot be read, or is gone) gives the page its diagnostics as `mbody check` prints them,
//! and the last good model stays.
//!
//! The study is the one every model file gets (steps of [`STEP_HEIGHT`] at [`SPEEDS`], the
//! step responses of the study's page hook, no comfort point), with the coordinates that
//! `--pin` names held in the equilibrium search. This parsing of study options is local to this
//! subcommand for now.

use std::path::PathBuf;

use mbody::serve::{Diagnostic, ModelSource, ServeError, ServeOptions, Server};
use mbody::study::StudyOptions;
use mbody_compiler::{EvaluatedModel, line_col};
use mbody_core::Model;

use crate::args::{Parsed, Usage, lexopt_error};
use crate::diagnostics;
use crate::exit::{Code, Stdout, error_line};
use crate::input;

/// The subcommand's line in `mbody --help`.
pub const SUMMARY: &str = "serve a page for a model file that follows its edits";

const USAGE: &str = "mbody serve [--port N] [--pin COORDINATE]... FILE.mbd";

/// The step speeds of the page's form at start, m/s.
pub const SPEEDS: [f64; 3] = [1.0, 5.0, 10.0];

/// The step height of the page's form at start, m.
pub const STEP_HEIGHT: f64 = 0.1;

/// `mbody serve --help`.
pub const HELP: &str = "\
Serves a page to explore a model file at http://127.0.0.1:PORT/ (only this machine can reach
it): parameters in; equilibrium, stability, modes (animated) and step responses out. The page
follows the file: save an edit and the page reloads its form and recomputes; a file with errors
shows them on the page (file:line:column, the line, a caret, the message) and keeps the last
good results; a fixed file clears them.

usage: mbody serve [--port N] [--pin COORDINATE]... FILE.mbd

options:
  --port N             TCP port on 127.0.0.1 (default 8765; 0 takes any free port); the
                       address is printed on standard output
  --pin COORDINATE     hold this coordinate at its reference in the equilibrium search (a
                       rolling wheel's angle, whose direction makes the stiffness singular);
                       may be repeated
  -h, --help           this text

exit codes:
  0  the server ran until it was stopped
  1  the model file has errors at start (shown as `mbody check` shows them), or the port
     cannot be bound
  2  the command line is wrong, or the file cannot be read as model text";

/// The options of `mbody serve`.
#[derive(Debug)]
pub struct Options {
    file: PathBuf,
    port: u16,
    pinned: Vec<String>,
}

impl Options {
    /// Reads the options after `serve`.
    pub fn parse(parser: &mut lexopt::Parser) -> Result<Parsed<Options>, Usage> {
        use lexopt::Arg::{Long, Short, Value};
        let wrong = |e| lexopt_error("serve", USAGE, e);
        let mut port = mbody::serve::DEFAULT_PORT;
        let mut pinned = Vec::new();
        let mut files = Vec::new();
        while let Some(arg) = parser.next().map_err(wrong)? {
            match arg {
                Short('h') | Long("help") => return Ok(Parsed::Help),
                Long("port") => {
                    let value = parser.value().map_err(wrong)?;
                    port = value.to_str().and_then(|v| v.parse().ok()).ok_or_else(|| {
                        Usage::new(
                            "serve",
                            USAGE,
                            format!(
                                "--port needs a port number from 0 to 65535, got `{}`",
                                value.to_string_lossy()
                            ),
                        )
                    })?;
                }
                Long("pin") => {
                    let value = parser.value().map_err(wrong)?;
                    pinned.push(value.to_string_lossy().into_owned());
                }
                Value(file) => files.push(PathBuf::from(file)),
                other => return Err(wrong(other.unexpected())),
            }
        }
        match <[PathBuf; 1]>::try_from(files) {
            Ok([file]) => Ok(Parsed::Run(Options { file, port, pinned })),
            Err(files) => Err(Usage::new(
                "serve",
                USAGE,
                if files.is_empty() {
                    "no model file given: name one `.mbd` file".to_string()
                } else {
                    format!("one model file at a time: {} were given", files.len())
                },
            )),
        }
    }
}

/// The model file, read and compiled again on every change.
struct FileSource {
    path: PathBuf,
    file: String,
    /// The data files the text read at the last load names.
    data: Vec<PathBuf>,
}

impl FileSource {
    /// The source of the file at `path`, shown as `file`, with the data files its text names
    /// now, so that the fingerprints taken before the first load cover them too.
    fn new(path: PathBuf, file: String) -> FileSource {
        let data = input::read(&path)
            .ok()
            .and_then(|text| mbody_compiler::parse_in(&text, input::directory(&path)).ok())
            .map(|syntax| syntax.data_files())
            .unwrap_or_default();
        FileSource { path, file, data }
    }

    /// The evaluated model of the file's text now, or its first [`mbody_compiler::MAX_ERRORS`]
    /// errors and one more when there are more. The data files its tables name are kept for
    /// [`ModelSource::files`] (none while the text does not parse: its errors are on the page
    /// until it does).
    fn compile(&mut self, text: &str) -> Result<EvaluatedModel, Vec<Diagnostic>> {
        let syntax = mbody_compiler::parse_in(text, input::directory(&self.path));
        self.data = syntax.as_ref().map(|s| s.data_files()).unwrap_or_default();
        syntax
            .and_then(|syntax| mbody_compiler::check(text, &syntax))
            .map(|checked| checked.evaluated().with_source(&self.file))
            .map_err(|errors| {
                errors
                    .iter()
                    .take(mbody_compiler::MAX_ERRORS + 1)
                    .map(|d| {
                        let (line, column) = line_col(text, d.span.start.min(text.len()));
                        Diagnostic {
                            file: self.file.clone(),
                            line,
                            column,
                            message: d.message.clone(),
                            rendered: d.render(&self.file, text),
                        }
                    })
                    .collect()
            })
    }
}

impl ModelSource for FileSource {
    type Model = EvaluatedModel;

    fn load(&mut self) -> Result<EvaluatedModel, Vec<Diagnostic>> {
        match input::read(&self.path) {
            Ok(text) => self.compile(&text),
            Err(e) => {
                self.data.clear();
                Err(vec![Diagnostic {
                    file: self.file.clone(),
                    line: 0,
                    column: 0,
                    message: e.to_string(),
                    rendered: format!("{}: {e}; the page keeps the last good model", self.file),
                }])
            }
        }
    }

    /// The model file and the data files its text named at the last load.
    fn files(&self) -> Vec<PathBuf> {
        std::iter::once(self.path.clone())
            .chain(self.data.iter().cloned())
            .collect()
    }
}

/// The study of a model file's page.
fn study(pinned: &[String]) -> StudyOptions {
    StudyOptions {
        pinned: pinned.to_vec(),
        speeds: SPEEDS.to_vec(),
        step_height: STEP_HEIGHT,
        ..StudyOptions::default()
    }
}

/// Serves the file until the process ends.
pub fn run(options: &Options, out: &mut Stdout) -> Code {
    let file = options.file.to_string_lossy().into_owned();
    if let Err(e) = input::read(&options.file) {
        error_line(&format!("mbody serve: {e}"));
        return Code::Usage;
    }
    let mut serve = ServeOptions::new(study(&options.pinned));
    serve.port = options.port;
    let source = FileSource::new(options.file.clone(), file.clone());
    let server = match Server::live(source, serve) {
        Ok(s) => s,
        Err(ServeError::Model(errors)) => {
            error_line(&diagnostics::served(&file, &errors));
            return Code::Failed;
        }
        Err(e) => {
            error_line(&format!("mbody serve: {e}"));
            return Code::Failed;
        }
    };
    let name = server.model().info().name.clone();
    let address = match server.local_addr() {
        Ok(a) => a,
        Err(e) => {
            error_line(&format!("mbody serve: {e}"));
            return Code::Failed;
        }
    };
    let code = out.emit(&format!(
        "serving {name} at http://{address}/, following {file} (Ctrl-C stops)\n"
    ));
    if code != Code::Ok {
        return code;
    }
    match server.run() {
        Ok(()) => Code::Ok,
        Err(e) => {
            error_line(&format!("mbody serve: {e}"));
            Code::Failed
        }
    }
}
