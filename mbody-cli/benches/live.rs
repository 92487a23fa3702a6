//! How long an edit of the mud bike's file takes to reach the page under `mbody serve` (the
//! built binary, as a user runs it): the file saved (a changed rider mass, written by rename
//! as editors do), until the server's event stream announces the new model (`event: model`:
//! the change seen by the watcher, which polls every 100 ms and reads until two readings
//! agree, and the file compiled), and until the page's recomputation with it is answered (the
//! POST that the page sends on that event: equilibrium, modes, step responses, drawings). The
//! goal is ≤ 300 ms end to end in release.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};

const MUDBIKE: &str = include_str!("../../models/mudbike.mbd");
const RIDER: &str = "param m_b      = 70     kg";

/// A running `mbody serve`, killed when dropped.
struct Served {
    child: Child,
    addr: String,
}

impl Drop for Served {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn serve(file: &Path) -> Served {
    let mut child = Command::new(env!("CARGO_BIN_EXE_mbody"))
        .args(["serve", "--port", "0", "--pin", "th_tF"])
        .arg(file)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .spawn()
        .expect("starts mbody serve");
    let mut line = String::new();
    BufReader::new(child.stdout.take().expect("its output"))
        .read_line(&mut line)
        .expect("the address line");
    let start = line.find("http://").expect("an address") + "http://".len();
    let end = start + line[start..].find('/').expect("the address ends with /");
    Served {
        addr: line[start..end].to_string(),
        child,
    }
}

/// An open `GET /api/events`; its first `event: model` (sent on connect) is taken before the
/// timing starts.
struct Events {
    stream: TcpStream,
    text: String,
}

impl Events {
    fn open(addr: &str) -> Events {
        let mut stream = TcpStream::connect(addr).expect("connects");
        write!(stream, "GET /api/events HTTP/1.1\r\nHost: {addr}\r\n\r\n").expect("sends");
        stream
            .set_read_timeout(Some(Duration::from_millis(5)))
            .expect("a read timeout");
        Events {
            stream,
            text: String::new(),
        }
    }

    /// Waits for the next `event: model` frame; what came before it is dropped.
    fn next_model(&mut self) {
        let deadline = Instant::now() + Duration::from_secs(10);
        let mut chunk = [0u8; 4096];
        while !self.text.contains("event: model\n") {
            assert!(Instant::now() < deadline, "no model event: {}", self.text);
            match self.stream.read(&mut chunk) {
                Ok(0) => panic!("the event stream ended: {}", self.text),
                Ok(n) => self.text.push_str(&String::from_utf8_lossy(&chunk[..n])),
                Err(e)
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                    ) => {}
                Err(e) => panic!("the event stream: {e}"),
            }
        }
        self.text.clear();
    }
}

/// The page's recomputation with the file's defaults.
fn compute(addr: &str) {
    let body = r#"{"parameters": {}}"#;
    let mut s = TcpStream::connect(addr).expect("connects");
    write!(
        s,
        "POST /api/compute HTTP/1.1\r\nHost: {addr}\r\nContent-Type: application/json\r\n\
         Content-Length: {}\r\n\r\n{body}",
        body.len()
    )
    .expect("sent");
    let mut answer = Vec::new();
    s.read_to_end(&mut answer).expect("read");
    assert!(
        answer.starts_with(b"HTTP/1.1 200"),
        "{}",
        String::from_utf8_lossy(&answer)
    );
}

fn save(path: &Path, text: &str) {
    let tmp = path.with_extension("mbd.tmp");
    std::fs::write(&tmp, text).expect("writes");
    std::fs::rename(&tmp, path).expect("renames");
}

fn live(c: &mut Criterion) {
    assert!(MUDBIKE.contains(RIDER), "the rider's line");
    let dir = std::env::temp_dir().join(format!("mbody-bench-live-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a scratch directory");
    let file = dir.join("mudbike.mbd");
    std::fs::write(&file, MUDBIKE).expect("the model file");
    let served = serve(&file);
    let mut events = Events::open(&served.addr);
    events.next_model();
    let mut mass = 70;
    let mut edit = |file: &Path| {
        mass = if mass == 70 { 71 } else { 70 };
        let line = format!("param m_b      = {mass}     kg");
        save(file, &MUDBIKE.replace(RIDER, &line));
    };
    let mut g = c.benchmark_group("live");
    g.sample_size(20);
    g.bench_function("mudbike edit -> model event (process)", |b| {
        b.iter(|| {
            edit(&file);
            events.next_model();
        })
    });
    g.bench_function("mudbike edit -> recomputed page (process)", |b| {
        b.iter(|| {
            edit(&file);
            events.next_model();
            compute(&served.addr);
        })
    });
    g.finish();
    drop(served);
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, live);
criterion_main!(benches);
