//! The page that follows its model's files: a [`ModelSource`] gives a new model when the files
//! change, a polling thread notices the changes, and the page hears of them by server-sent
//! events.
//!
//! **Watching.** A thread reads every watched file each [`ServeOptions::poll`] and takes its
//! fingerprint: modification time, size and a hash of the contents, or the kind of error when
//! it cannot be read (a deleted file is a fingerprint too, so its coming back is a change). A
//! fingerprint that differs from the last one acted on is read again after [`SETTLE`] until two
//! readings in a row agree, so that an editor's save by rename or a file caught half written is
//! not loaded before it is whole. Then the model thread is told to reload. Polling was chosen
//! over the `notify` crate: it needs no dependency, works alike on every file system (network
//! and container mounts included, where change notifications are unreliable), and the hash sees
//! a change that keeps size and time; a model's few files of a few kilobytes cost microseconds
//! per poll.
//!
//! **Reloading.** The model thread asks the source for a model. A model replaces the current
//! one and its page (the form depends on the model's parameters) and bumps the version; a list
//! of [`Diagnostic`]s keeps the last good model and its results, and is published.
//!
//! **Events.** `GET /api/events` answers `text/event-stream`: `event: model` with
//! `{"version": N}` (sent on connect and on every new model), `event: diagnostics` with
//! `{"diagnostics": [...]}` when the files have errors, and `event: cleared` when they have
//! none any more. Each connection sends what changed between the state it sent last and the
//! newest one, so a slow client skips states, never shows a stale one. `: heartbeat` comments
//! every [`ServeOptions::heartbeat`] make a dead client's connection fail and end.
//!
//! [`ServeOptions::poll`]: super::ServeOptions::poll
//! [`ServeOptions::heartbeat`]: super::ServeOptions::heartbeat

use std::hash::{DefaultHasher, Hasher};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, mpsc};
use std::time::{Duration, SystemTime};

use mbody_core::Model;
use serde_json::json;

use super::transport::Work;

/// The pause before a changed file is read again to see that it is whole.
pub const SETTLE: Duration = Duration::from_millis(20);

/// Most readings of a changing file before it is loaded as it is.
const MAX_SETTLE_READS: usize = 50;

/// One error of a model's files, located as the compiler prints it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Diagnostic {
    /// The file as named to the user.
    pub file: String,
    /// 1-based line (0 when the error concerns the file as a whole, such as a missing file).
    pub line: usize,
    /// 1-based column, in characters (0 when the error concerns the file as a whole).
    pub column: usize,
    /// What is wrong.
    pub message: String,
    /// The compiler's text: `file:line:column: message`, the line, a caret under the offending
    /// text and a hint where there is one.
    pub rendered: String,
}

impl Diagnostic {
    /// The diagnostic as JSON for the page.
    fn to_json(&self) -> serde_json::Value {
        json!({
            "file": self.file,
            "line": self.line,
            "column": self.column,
            "message": self.message,
            "rendered": self.rendered,
        })
    }
}

/// Where a live server's model comes from.
pub trait ModelSource {
    /// The model it gives.
    type Model: Model;

    /// The model of the files as they are now, or what is wrong with them.
    fn load(&mut self) -> Result<Self::Model, Vec<Diagnostic>>;

    /// The files to watch: the model file and the data files it reads.
    fn files(&self) -> Vec<PathBuf>;
}

/// What the page is told: the model's version and the errors of its files.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct State {
    /// Bumped by every model that replaces the one before.
    pub version: u64,
    /// The errors of the files now (empty: none).
    pub diagnostics: Vec<Diagnostic>,
}

/// The event-stream frames that bring a client from `sent` (`None`: nothing yet) to `now`.
pub fn frames(sent: Option<&State>, now: &State) -> String {
    let mut out = String::new();
    if sent.is_none_or(|s| s.version != now.version) {
        out += &format!(
            "event: model\ndata: {}\n\n",
            json!({ "version": now.version })
        );
    }
    let before: &[Diagnostic] = sent.map_or(&[], |s| &s.diagnostics);
    if before != now.diagnostics.as_slice() {
        if now.diagnostics.is_empty() {
            out += "event: cleared\ndata: {}\n\n";
        } else {
            let list: Vec<_> = now.diagnostics.iter().map(Diagnostic::to_json).collect();
            out += &format!(
                "event: diagnostics\ndata: {}\n\n",
                json!({ "diagnostics": list })
            );
        }
    }
    out
}

/// A file's fingerprint: modification time, size and content hash, or why it cannot be read.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Print {
    Read(Option<SystemTime>, u64, u64),
    Failed(std::io::ErrorKind),
}

/// The fingerprint of `path` now.
fn print(path: &Path) -> Print {
    let read = std::fs::metadata(path).and_then(|meta| {
        let bytes = std::fs::read(path)?;
        let mut hash = DefaultHasher::new();
        hash.write(&bytes);
        Ok(Print::Read(
            meta.modified().ok(),
            bytes.len() as u64,
            hash.finish(),
        ))
    });
    read.unwrap_or_else(|e| Print::Failed(e.kind()))
}

/// The fingerprints of `files` now.
pub fn fingerprints(files: &[PathBuf]) -> Vec<Print> {
    files.iter().map(|f| print(f)).collect()
}

/// The fingerprints of `files`, read until two readings in a row agree (at most
/// [`MAX_SETTLE_READS`] readings).
fn settled(files: &[PathBuf]) -> Vec<Print> {
    let mut last = fingerprints(files);
    for _ in 0..MAX_SETTLE_READS {
        std::thread::sleep(SETTLE);
        let now = fingerprints(files);
        if now == last {
            break;
        }
        last = now;
    }
    last
}

/// The watching thread's handle: it ends when dropped.
pub struct Watcher {
    running: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Watcher {
    /// Watches `files` every `poll` and sends [`Work::Reload`] to `work` when they have
    /// changed from `known` (their fingerprints when the current model was loaded) and
    /// settled. The list can be replaced while it runs.
    pub fn start(
        files: Arc<Mutex<Vec<PathBuf>>>,
        known: Vec<Print>,
        poll: Duration,
        work: mpsc::Sender<Work>,
    ) -> std::io::Result<Watcher> {
        let running = Arc::new(AtomicBool::new(true));
        let on = running.clone();
        let thread = std::thread::Builder::new()
            .name("mbody-serve-watch".into())
            .spawn(move || {
                let list = || files.lock().map(|f| f.clone()).unwrap_or_default();
                let mut watched = list();
                let mut known = known;
                while on.load(Ordering::SeqCst) {
                    let now = list();
                    if now != watched {
                        watched = now;
                        known = fingerprints(&watched);
                        continue;
                    }
                    if fingerprints(&watched) == known {
                        std::thread::sleep(poll);
                        continue;
                    }
                    known = settled(&watched);
                    if work.send(Work::Reload).is_err() {
                        break;
                    }
                }
            })?;
        Ok(Watcher {
            running,
            thread: Some(thread),
        })
    }
}

impl Drop for Watcher {
    fn drop(&mut self) {
        self.running.store(false, Ordering::SeqCst);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn diagnostic(line: usize) -> Diagnostic {
        Diagnostic {
            file: "m.mbd".into(),
            line,
            column: 3,
            message: "expected `=`".into(),
            rendered: "m.mbd:1:3: expected `=`\n  |\n1 | x 1\n  |   ^".into(),
        }
    }

    #[test]
    fn frames_say_what_changed() {
        let first = State::default();
        assert_eq!(
            frames(None, &first),
            "event: model\ndata: {\"version\":0}\n\n"
        );
        assert_eq!(frames(Some(&first), &first), "");
        let broken = State {
            version: 0,
            diagnostics: vec![diagnostic(1)],
        };
        let f = frames(Some(&first), &broken);
        assert!(f.starts_with("event: diagnostics\ndata: {"), "{f}");
        assert_eq!(
            f.matches("\n\n").count(),
            1,
            "one frame, one line of data: {f}"
        );
        let data: serde_json::Value =
            serde_json::from_str(f.lines().nth(1).unwrap().strip_prefix("data: ").unwrap())
                .unwrap();
        assert_eq!(data["diagnostics"][0]["line"], 1);
        assert_eq!(data["diagnostics"][0]["rendered"], diagnostic(1).rendered);
        let fixed = State {
            version: 1,
            diagnostics: vec![],
        };
        assert_eq!(
            frames(Some(&broken), &fixed),
            "event: model\ndata: {\"version\":1}\n\nevent: cleared\ndata: {}\n\n"
        );
    }

    #[test]
    fn a_fingerprint_sees_content_size_and_absence() {
        let dir = std::env::temp_dir().join(format!("mbody-live-print-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("m.mbd");
        std::fs::write(&path, "abc").unwrap();
        let a = print(&path);
        std::fs::write(&path, "abd").unwrap();
        let b = print(&path);
        assert_ne!(a, b, "same size, other content");
        std::fs::remove_file(&path).unwrap();
        assert_eq!(print(&path), Print::Failed(std::io::ErrorKind::NotFound));
        std::fs::remove_dir(&dir).unwrap();
    }
}
