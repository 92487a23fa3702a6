//! `mbody-compiler-probe INPUTS [START]`: compiles each model text of the file `INPUTS` (each a
//! decimal byte length, a line break, then the text) from number `START` on, each on a thread
//! with a [`STACK`]-byte stack, and reports on stdout, per input, `@@ start`, then a line
//! `@@ diag LINE COLUMN MESSAGE` per diagnostic and `@@ end MICROSECONDS OUTCOME` (`compiled`,
//! `errors`, `unlocated MESSAGE` for a span outside the text, or `panic MESSAGE`). A stack
//! overflow or a hang ends the process, so whoever runs it learns which input did it: the
//! harness of the hostile-input tests (`tests/hostile.rs`) and of longer runs.

use std::io::Write;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::Instant;

use mbody_compiler::{Source, compile, line_col};

/// The stack of the thread that compiles each input: an eighth of the 8 MiB that rustc gives
/// the thread that runs proc-macros, so that an input that passes here has a wide margin there.
const STACK: usize = 1 << 20;
/// Marks the report lines.
const TAG: &str = "@@";

fn main() {
    let mut args = std::env::args().skip(1);
    let Some(path) = args.next() else {
        eprintln!("usage: mbody-compiler-probe INPUTS [START]");
        std::process::exit(2);
    };
    let start: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(0);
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
