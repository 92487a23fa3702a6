//! Runs the compiler on inputs in a child process, each input on a thread with a small stack and
//! under a deadline, because neither a stack overflow nor a hang can be caught in-process
//! (`catch_unwind` catches panics only). The child is this test binary itself, re-executed with
//! [`CHILD_ENV`] naming a file of inputs; it runs its `#[ignore]`d entry test [`child_main`] and
//! reports one line per input on stdout. A crash or a hang ends the child: the parent records
//! it for that input and starts a new child at the next input.

use mbody_compiler::{Source, compile, line_col};
use std::io::{BufRead, BufReader, Read, Write};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// The stack of the thread that compiles each input: an eighth of the 8 MiB that rustc gives
/// the thread that runs proc-macros, so that an input that passes here has a wide margin there.
pub const STACK: usize = 1 << 20;

/// The longest any single input may take before it counts as a hang. Not a speed goal (that is
/// the `expand` benchmark): a bound that an unoptimized test build keeps by orders of magnitude
/// on every input that the compiler handles in linear time.
pub const DEADLINE: Duration = Duration::from_secs(20);

/// Names the file of inputs in the child.
pub const CHILD_ENV: &str = "MBODY_HOSTILE_INPUTS";
/// The first input the child runs.
const START_ENV: &str = "MBODY_HOSTILE_START";
/// Marks the child's report lines among libtest's own output.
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
    let exe = std::env::current_exe().expect("the test binary");
    let mut child = Command::new(exe)
        .args([
            "--ignored",
            "--exact",
            "child_main",
            "--nocapture",
            "--test-threads=1",
        ])
        .env(CHILD_ENV, path)
        .env(START_ENV, start.to_string())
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
            // libtest may print its own words before ours on the same line.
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

/// The child's side: compiles each input from the file named by [`CHILD_ENV`], from the index
/// given by `MBODY_HOSTILE_START`, each on a thread with a [`STACK`]-byte stack.
pub fn child_main() {
    let Ok(path) = std::env::var(CHILD_ENV) else {
        return;
    };
    let start: usize = std::env::var(START_ENV)
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    let bytes = std::fs::read(&path).expect("the input file");
    let mut inputs = Vec::new();
    let mut at = 0;
    while at < bytes.len() {
        let nl = at
            + bytes[at..]
                .iter()
                .position(|&b| b == b'\n')
                .expect("a length");
        let len: usize = std::str::from_utf8(&bytes[at..nl])
            .expect("a length")
            .parse()
            .expect("a length");
        inputs.push(String::from_utf8(bytes[nl + 1..nl + 1 + len].to_vec()).expect("text"));
        at = nl + 1 + len;
    }
    // Panics are reported as outcomes; their messages would only clutter the output.
    std::panic::set_hook(Box::new(|_| {}));
    let mut stdout = std::io::stdout();
    for text in inputs.into_iter().skip(start) {
        let _ = writeln!(stdout, "{TAG} start");
        let _ = stdout.flush();
        let report = std::thread::Builder::new()
            .stack_size(STACK)
            .spawn(move || {
                let t = Instant::now();
                let source = Source {
                    name: "input.mbd",
                    path: None,
                };
                let result = catch_unwind(AssertUnwindSafe(|| {
                    compile(&text, &source).map(|_| ()).map_err(|errors| {
                        errors
                            .iter()
                            .map(|e| {
                                let inside = e.span.start <= text.len()
                                    && e.span.end <= text.len()
                                    && e.span.start <= e.span.end;
                                let (l, c) = line_col(&text, e.span.start);
                                (inside, l, c, e.message.replace('\n', " "))
                            })
                            .collect::<Vec<_>>()
                    })
                }));
                let micros = t.elapsed().as_micros();
                let mut lines = Vec::new();
                let what = match result {
                    Ok(Ok(())) => "compiled".to_string(),
                    Ok(Err(diags)) => {
                        let mut unlocated = None;
                        for (inside, l, c, m) in diags {
                            if !inside {
                                unlocated = Some(m.clone());
                            }
                            lines.push(format!("{TAG} diag {l} {c} {m}"));
                        }
                        match unlocated {
                            Some(m) => format!("unlocated {m}"),
                            None => "errors".to_string(),
                        }
                    }
                    Err(p) => {
                        let msg = p
                            .downcast_ref::<String>()
                            .cloned()
                            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                            .unwrap_or_default();
                        format!("panic {}", msg.replace('\n', " "))
                    }
                };
                lines.push(format!("{TAG} end {micros} {what}"));
                lines
            })
            .expect("a compiler thread")
            .join()
            .expect("the compiler thread reports, it does not unwind");
        for l in report {
            let _ = writeln!(stdout, "{l}");
        }
        let _ = stdout.flush();
    }
}
