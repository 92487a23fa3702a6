//! Runs the compiler on inputs in a child process, each input on a thread with a small stack and
//! under a deadline, because neither a stack overflow nor a hang can be caught in-process
//! (`catch_unwind` catches panics only). The child is the crate's `mbody-compiler-probe` binary,
//! given a file of inputs and the first to run; it reports one line per input on stdout. A crash
//! or a hang ends the child: the parent records it for that input and starts a new child at the
//! next input.

use std::io::{BufRead, BufReader, Read};
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// The longest any single input may take before it counts as a hang. Not a speed goal (that is
/// the `expand` benchmark): a bound that an unoptimized test build keeps by orders of magnitude
/// on every input that the compiler handles in linear time.
pub const DEADLINE: Duration = Duration::from_secs(20);

/// Marks the child's report lines.
const TAG: &str = "@@";

/// A diagnostic as (message, line, column).
pub type Located = (String, usize, usize);

/// What became of one input.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// Compiled to Rust tokens.
    Compiled,
    /// Rejected with these errors, every one inside the text.
    Errors(Vec<Located>),
    /// Rejected with an error whose span lies outside the text.
    Unlocated(String),
    /// The compiler panicked.
    Panicked(String),
    /// The child process died (a stack overflow aborts it).
    Crashed(String),
    /// Still running after [`DEADLINE`].
    TimedOut,
}

/// The outcome of each input and the time it took.
pub fn run(inputs: &[String]) -> Vec<(Outcome, Duration)> {
    let dir = std::env::temp_dir().join(format!("mbody-hostile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temporary directory");
    let path = dir.join(format!(
        "inputs-{}",
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos())
    ));
    let mut bytes = Vec::new();
    for i in inputs {
        bytes.extend_from_slice(format!("{}\n", i.len()).as_bytes());
        bytes.extend_from_slice(i.as_bytes());
    }
    std::fs::write(&path, bytes).expect("the input file");
    let mut out: Vec<(Outcome, Duration)> = Vec::with_capacity(inputs.len());
    while out.len() < inputs.len() {
        run_child(&path, out.len(), &mut out);
    }
    let _ = std::fs::remove_file(&path);
    let _ = std::fs::remove_dir(&dir);
    out
}

/// Runs one child from input `start` until it finishes, crashes or hangs.
fn run_child(path: &std::path::Path, start: usize, out: &mut Vec<(Outcome, Duration)>) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_mbody-compiler-probe"))
        .arg(path)
        .arg(start.to_string())
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the child process");
    let stdout = child.stdout.take().expect("piped stdout");
    let mut stderr = child.stderr.take().expect("piped stderr");
    let err_reader = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = stderr.read_to_string(&mut s);
        s
    });
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines() {
            let Ok(line) = line else { break };
            if let Some(at) = line.find(TAG)
                && tx
                    .send(line[at + TAG.len()..].trim_start().to_string())
                    .is_err()
            {
                break;
            }
        }
    });
    let mut current: Option<Instant> = None;
    let mut diags: Vec<Located> = Vec::new();
    loop {
        let wait = current.map_or(DEADLINE, |t| DEADLINE.saturating_sub(t.elapsed()));
        match rx.recv_timeout(wait) {
            Ok(line) => {
                let (word, rest) = line.split_once(' ').unwrap_or((line.as_str(), ""));
                match word {
                    "start" => {
                        current = Some(Instant::now());
                        diags.clear();
                    }
                    "diag" => {
                        let mut it = rest.splitn(3, ' ');
                        let l = it.next().and_then(|s| s.parse().ok()).unwrap_or(0);
                        let c = it.next().and_then(|s| s.parse().ok()).unwrap_or(0);
                        diags.push((it.next().unwrap_or("").to_string(), l, c));
                    }
                    "end" => {
                        let mut it = rest.splitn(2, ' ');
                        let micros: u64 = it.next().and_then(|s| s.parse().ok()).unwrap_or(0);
                        let what = it.next().unwrap_or("");
                        let outcome = match what.split_once(' ').map_or(what, |w| w.0) {
                            "compiled" => Outcome::Compiled,
                            "errors" => Outcome::Errors(std::mem::take(&mut diags)),
                            "unlocated" => Outcome::Unlocated(what.to_string()),
                            _ => Outcome::Panicked(what.to_string()),
                        };
                        out.push((outcome, Duration::from_micros(micros)));
                        current = None;
                    }
                    _ => {}
                }
            }
            Err(mpsc::RecvTimeoutError::Timeout) => {
                let _ = child.kill();
                let _ = child.wait();
                let elapsed = current.map_or(DEADLINE, |t| t.elapsed());
                out.push((Outcome::TimedOut, elapsed));
                return;
            }
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                let status = child.wait().map(|s| s.to_string()).unwrap_or_default();
                let stderr = err_reader.join().unwrap_or_default();
                // A child that dies before it reports its first input died on that input.
                let died_on = current.or_else(|| (out.len() == start).then(Instant::now));
                if let Some(t) = died_on {
                    let last = stderr.lines().rev().find(|l| !l.trim().is_empty());
                    out.push((
                        Outcome::Crashed(format!("{status}: {}", last.unwrap_or(""))),
                        t.elapsed(),
                    ));
                }
                return;
            }
        }
    }
}
