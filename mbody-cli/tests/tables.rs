//! The `mbody` command on a model whose force law is a table read from a CSV file next to it:
//! `check` and `linearize` read the file from the model's directory; a broken table file is a
//! located error naming the file's line; a table of the points of a straight line gives the
//! stiffness matrix of the linear spring it samples; `serve` follows edits of the table file,
//! not only of the model file.

use serde_json::Value;
use std::io::{BufRead, BufReader, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

const WAIT: Duration = Duration::from_secs(30);

/// A quarter car whose suspension spring is `table spring_curve` from `curve.csv`, or the linear
/// spring `k 2e4 [N/m]` where `law` says so.
fn quarter_car(law: &str) -> String {
    format!(
        r#"model TabledCar "quarter car on a tabulated spring"
param m_s = 300   kg   "sprung mass"
param m_u = 40    kg   "unsprung mass"
param k_t = 200e3 N/m  "tire stiffness"
param L_s = 0.3   m    "suspension free length"
param r   = 0.3   m    "tire radius"
param g   = 9.81  m/s^2 "gravity"
coord z_s = 0.55 m "body height"
coord z_u = 0.28 m "wheel centre height"
input road m "road height"
gravity g
table spring_curve [m] -> [N] "spring force against deflection" from "curve.csv"
body chassis {{
  mass m_s
  inertia m_s * r^2
  pose free(0, z_s)
  angle 0
}}
body wheel {{
  mass m_u
  inertia m_u * r^2
  pose free(0, z_u)
  angle 0
}}
spring suspension on z_s - z_u {law} rest L_s
contact tire deflection r + road - z_u
  force k_t * defl
  energy k_t * defl^2 / 2
"#
    )
}

/// The points `(x, k x)`, `x` from −0.3 to 0.3 m, as a CSV file's text.
fn straight_line(k: f64) -> String {
    let mut csv = String::from("deflection [m], force [N]\n");
    for i in -6..=6 {
        let x = 0.05 * f64::from(i);
        csv.push_str(&format!("{x}, {}\n", k * x));
    }
    csv
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mbody-cli-tables-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn mbody(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mbody"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run mbody")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// `K` of `mbody linearize FILE`, run in `dir`.
fn stiffness(file: &str, dir: &Path) -> Vec<Vec<f64>> {
    let o = mbody(&["linearize", file], dir);
    assert_eq!(o.status.code(), Some(0), "{file}: {}", stderr(&o));
    let json: Value = serde_json::from_slice(&o.stdout).unwrap();
    serde_json::from_value(json["K"]["values"].clone()).unwrap()
}

#[test]
fn check_and_linearize_read_the_table_file_next_to_the_model() {
    let dir = scratch("linearize");
    let models = dir.join("models");
    std::fs::create_dir_all(&models).unwrap();
    std::fs::write(models.join("tabled.mbd"), quarter_car("table spring_curve")).unwrap();
    std::fs::write(models.join("linear.mbd"), quarter_car("k 2e4 [N/m]")).unwrap();
    std::fs::write(models.join("curve.csv"), straight_line(2e4)).unwrap();

    // Run from the scratch directory: the table is found beside the model, not in the cwd.
    let o = mbody(&["check", "models/tabled.mbd"], &dir);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));

    let tabled = stiffness("models/tabled.mbd", &dir);
    let linear = stiffness("models/linear.mbd", &dir);
    let scale = linear.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
    for (a, b) in tabled.iter().flatten().zip(linear.iter().flatten()) {
        assert!(
            (a - b).abs() <= 1e-12 * scale,
            "K: {tabled:?} against {linear:?}"
        );
    }
}

#[test]
fn a_broken_table_file_is_a_located_error() {
    let dir = scratch("broken");
    std::fs::write(dir.join("tabled.mbd"), quarter_car("table spring_curve")).unwrap();
    std::fs::write(
        dir.join("curve.csv"),
        "deflection [m], force [N]\n0, 0\n0.1, x\n",
    )
    .unwrap();
    let o = mbody(&["check", "tabled.mbd"], &dir);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("tabled.mbd:12:"), "the model file's line: {e}");
    assert!(e.contains("curve.csv:3"), "the table file's line: {e}");

    std::fs::remove_file(dir.join("curve.csv")).unwrap();
    let o = mbody(&["check", "tabled.mbd"], &dir);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("curve.csv"), "{}", stderr(&o));
}

/// A running `mbody serve`, killed when dropped.
struct Served(Child);

impl Drop for Served {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Reads event frames from `stream` until one named `event`, or panics after [`WAIT`].
fn next_event(stream: &mut BufReader<TcpStream>, event: &str) {
    let deadline = Instant::now() + WAIT;
    let mut line = String::new();
    while Instant::now() < deadline {
        line.clear();
        match stream.read_line(&mut line) {
            Ok(0) => panic!("the server closed the event stream"),
            Ok(_) if line.trim_end() == format!("event: {event}") => return,
            Ok(_) => {}
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {}
            Err(e) if e.kind() == std::io::ErrorKind::TimedOut => {}
            Err(e) => panic!("reading events: {e}"),
        }
    }
    panic!("no `event: {event}` within {WAIT:?}");
}

#[test]
fn serve_follows_edits_of_the_table_file() {
    let dir = scratch("serve");
    let model = dir.join("tabled.mbd");
    std::fs::write(&model, quarter_car("table spring_curve")).unwrap();
    std::fs::write(dir.join("curve.csv"), straight_line(2e4)).unwrap();

    let mut child = Command::new(env!("CARGO_BIN_EXE_mbody"))
        .args(["serve", "--port", "0"])
        .arg(&model)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("starts mbody serve");
    let stdout = child.stdout.take().expect("its standard output");
    let _served = Served(child);
    let mut first = String::new();
    BufReader::new(stdout).read_line(&mut first).unwrap();
    let start = first.find("http://127.0.0.1:").expect("an address") + "http://".len();
    let end = start + first[start..].find('/').expect("the address ends with `/`");
    let address = &first[start..end];

    let mut stream = TcpStream::connect(address).expect("connects");
    stream
        .set_read_timeout(Some(Duration::from_millis(500)))
        .unwrap();
    write!(
        stream,
        "GET /api/events HTTP/1.1\r\nHost: {address}\r\nConnection: close\r\n\r\n"
    )
    .unwrap();
    let mut events = BufReader::new(stream);
    next_event(&mut events, "model");

    // A table file that is not one: the page is told of the error.
    std::fs::write(dir.join("curve.csv"), "deflection, force\n0, 0\n").unwrap();
    next_event(&mut events, "diagnostics");
    // Fixed with a stiffer spring: a new model.
    std::fs::write(dir.join("curve.csv"), straight_line(3e4)).unwrap();
    next_event(&mut events, "model");
}

/// `mbody info` on the elastomer car says what the linear analyses take for its asymmetric
/// damper table: the mean of the compression and rebound slopes at v = 0, (1800 + 3000)/2 =
/// 2400 N s/m, and `mbody linearize` damps the body with that coefficient.
#[test]
fn info_states_the_linear_damping_of_an_asymmetric_damper_table() {
    let models = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/models");
    let o = mbody(&["info", "elastomer_car.mbd"], &models);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    let line = text
        .lines()
        .find(|l| l.contains("D shock:"))
        .unwrap_or_else(|| panic!("no damper term in\n{text}"));
    assert!(
        line.contains(
            "linear analyses: c = shock_curve'(0) = 2400 N s/m, the mean of the slopes below \
             and above v = 0 (1800 and 3000), their harmonic-balance equivalent"
        ),
        "{line}"
    );
    let o = mbody(&["linearize", "elastomer_car.mbd"], &models);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let json: Value = serde_json::from_slice(&o.stdout).unwrap();
    let c: Vec<Vec<f64>> = serde_json::from_value(json["C"]["values"].clone()).unwrap();
    assert!((c[0][0] - 2400.0).abs() < 1e-9, "{c:?}");
}
