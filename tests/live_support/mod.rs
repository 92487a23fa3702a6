//! A live page server for tests and benchmarks: a model file in a fresh directory, compiled to
//! the evaluated model at every change, served on an ephemeral loopback port in a thread, and
//! an event-stream reader.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use mbody::serve::{Diagnostic, ModelSource, Monitor, ServeOptions, Server, Stopper};
use mbody_compiler::{EvaluatedModel, line_col};

/// The model file at `path`, compiled again at every load.
pub struct FileSource(pub PathBuf);

impl ModelSource for FileSource {
    type Model = EvaluatedModel;

    fn load(&mut self) -> Result<EvaluatedModel, Vec<Diagnostic>> {
        let file = self.0.display().to_string();
        let text = std::fs::read_to_string(&self.0).map_err(|e| {
            vec![Diagnostic {
                file: file.clone(),
                line: 0,
                column: 0,
                message: format!("cannot read it: {e}"),
                rendered: format!("{file}: cannot read it: {e}"),
            }]
        })?;
        EvaluatedModel::compile(&text).map_err(|errors| {
            errors
                .iter()
                .map(|d| {
                    let (line, column) = line_col(&text, d.span.start.min(text.len()));
                    Diagnostic {
                        file: file.clone(),
                        line,
                        column,
                        message: d.message.clone(),
                        rendered: d.render(&file, &text),
                    }
                })
                .collect()
        })
    }

    fn files(&self) -> Vec<PathBuf> {
        vec![self.0.clone()]
    }
}

/// A fresh directory for one test's files.
pub fn scratch_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mbody-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("creates the scratch directory");
    dir
}

/// Writes `text` to `path` as an editor saving by rename does: a new file moved over the old.
pub fn save(path: &Path, text: &str) {
    let tmp = path.with_extension("mbd.tmp");
    std::fs::write(&tmp, text).expect("writes the new text");
    std::fs::rename(&tmp, path).expect("moves it over the model file");
}

/// A running live server.
pub struct Live {
    /// Where it listens.
    pub addr: SocketAddr,
    /// Its load.
    pub monitor: Monitor,
    stopper: Stopper,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Live {
    /// Serves the model file at `path` (which must compile) with `options` on port 0.
    pub fn start(path: &Path, mut options: ServeOptions) -> Live {
        options.port = 0;
        let source = FileSource(path.to_path_buf());
        let (tx, rx) = std::sync::mpsc::channel();
        let thread = std::thread::spawn(move || {
            let server =
                Server::live(source, options).expect("the first model compiles; binds 127.0.0.1:0");
            tx.send((
                server.local_addr().expect("address"),
                server.monitor(),
                server.stopper(),
            ))
            .expect("the caller waits");
            server.run().expect("serves");
        });
        let (addr, monitor, stopper) = rx
            .recv_timeout(Duration::from_secs(30))
            .expect("the server starts");
        Live {
            addr,
            monitor,
            stopper,
            thread: Some(thread),
        }
    }

    /// Stops the server: every event stream ends and the thread returns.
    pub fn stop(mut self) {
        self.stopper.stop();
        if let Some(t) = self.thread.take() {
            t.join().expect("the server thread ends without a panic");
        }
        assert_eq!(
            self.monitor.connections(),
            0,
            "connections open after the stop"
        );
        assert_eq!(
            self.monitor.events(),
            0,
            "event streams open after the stop"
        );
    }
}

/// An open `GET /api/events`, read as frames arrive.
pub struct Events {
    stream: TcpStream,
    /// Everything read so far.
    pub text: String,
    /// How much of `text` the frames taken so far used.
    taken: usize,
}

impl Events {
    /// Opens the stream.
    pub fn open(addr: SocketAddr) -> Events {
        let mut stream = TcpStream::connect(addr).expect("connects");
        write!(
            stream,
            "GET /api/events HTTP/1.1\r\nHost: 127.0.0.1:{}\r\n\r\n",
            addr.port()
        )
        .expect("sends the request");
        stream
            .set_read_timeout(Some(Duration::from_millis(50)))
            .expect("sets a read timeout");
        Events {
            stream,
            text: String::new(),
            taken: 0,
        }
    }

    /// Reads until `text` holds `needle` past what was taken, or `limit` is up; `false` when
    /// the connection ended.
    pub fn read_until(&mut self, needle: &str, limit: Duration) -> bool {
        let start = Instant::now();
        let mut chunk = [0u8; 4096];
        while !self.text[self.taken..].contains(needle) && start.elapsed() < limit {
            match self.stream.read(&mut chunk) {
                Ok(0) => return false,
                Ok(n) => self.text.push_str(&String::from_utf8_lossy(&chunk[..n])),
                Err(e)
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                    ) => {}
                Err(_) => return false,
            }
        }
        true
    }

    /// The next frame of kind `event` (its `data:` line, parsed), read within `limit`.
    pub fn next(&mut self, event: &str, limit: Duration) -> Option<serde_json::Value> {
        let needle = format!("event: {event}\ndata: ");
        self.read_until(&needle, limit);
        let at = self.taken + self.text[self.taken..].find(&needle)?;
        let from = at + needle.len();
        self.taken = from;
        self.read_until("\n", limit);
        let end = from + self.text[from..].find('\n')?;
        self.taken = end;
        serde_json::from_str(&self.text[from..end]).ok()
    }
}
