//! How a run ends and where its output goes: the exit codes that scripts rely on, and standard
//! output written so that a reader that stops reading (`mbody codegen m.mbd | head -1`) ends the
//! output, not the process.

use std::io::{self, Write};

/// The process's exit code. Of several files, the run ends with the largest code of any.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Code {
    /// 0: done; for `check`, every file is a valid model.
    Ok = 0,
    /// 1: a model has errors, or the job failed (its output could not be written).
    Failed = 1,
    /// 2: the command line is wrong, or an input file cannot be read as model text.
    Usage = 2,
}

/// Standard output, written whole text by whole text. A closed pipe ends the output without an
/// error: the rest is dropped and the run ends with the code of its job. Rust ignores SIGPIPE,
/// so a closed pipe is an `EPIPE` error here, never a signal.
#[derive(Debug, Default)]
pub struct Stdout {
    closed: bool,
}

impl Stdout {
    /// Writes `bytes` and flushes them. Errors other than a closed pipe are returned.
    pub fn write_bytes(&mut self, bytes: &[u8]) -> io::Result<()> {
        if self.closed {
            return Ok(());
        }
        let mut out = io::stdout().lock();
        match out.write_all(bytes).and_then(|()| out.flush()) {
            Err(e) if e.kind() == io::ErrorKind::BrokenPipe => {
                self.closed = true;
                Ok(())
            }
            result => result,
        }
    }

    /// Writes `text`: [`Code::Ok`], or [`Code::Failed`] with a message on standard error where
    /// it cannot be written.
    pub fn emit(&mut self, text: &str) -> Code {
        self.emit_bytes(text.as_bytes())
    }

    /// Writes `bytes`, as [`Stdout::emit`] writes a text.
    pub fn emit_bytes(&mut self, bytes: &[u8]) -> Code {
        match self.write_bytes(bytes) {
            Ok(()) => Code::Ok,
            Err(e) => {
                error_line(&format!("mbody: cannot write to standard output: {e}"));
                Code::Failed
            }
        }
    }
}

/// Standard output as a writer, for the commands that write to any (`mbody::cli`'s): a closed
/// pipe ends the output as [`Stdout::write_bytes`] does.
impl Write for Stdout {
    fn write(&mut self, bytes: &[u8]) -> io::Result<usize> {
        self.write_bytes(bytes).map(|()| bytes.len())
    }

    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

/// Writes `text` and a line break to standard error. An error there has nowhere to be reported,
/// so it is dropped (where `eprintln!` would panic).
pub fn error_line(text: &str) {
    let _ = writeln!(io::stderr().lock(), "{text}");
}
