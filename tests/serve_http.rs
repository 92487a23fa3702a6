//! The page server over plain HTTP: the page and the compute API for any model, results against
//! the study, errors by field and by result, malformed requests answered with 4xx and a message
//! (never a crash: the server keeps answering), limits, loopback-only hosts, and the time of one
//! recomputation of the mud bike.

mod serve_support;

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::time::Duration;

use mbody::core::{Model, RoadClass, SampleGrid, Weighting};
use mbody::serve::{ServeOptions, WITHOUT_NONLINEAR};
use mbody::study::{ComfortStudy, StepOptions, Study, StudyError, StudyOptions, run, steps};
use serde_json::Value;
use serve_support::start;

mbody::model!("models/mudbike.mbd");

mbody::model!("models/two_mass_chain.mbd");

fn mudbike_study() -> StudyOptions {
    StudyOptions {
        pinned: vec!["th_tF".into()],
        wheelbase_points: Some(("front_tire".into(), "rear_tire".into())),
        speeds: vec![1.0, 5.0, 10.0],
        step_height: 0.1,
        comfort: Some(ComfortStudy::new(
            "rider",
            &[RoadClass::A, RoadClass::B, RoadClass::C, RoadClass::D],
            Weighting::Wk,
        )),
        ..StudyOptions::default()
    }
}

/// Sends `bytes` as they are and reads the whole answer: (status, headers, body).
fn raw(addr: SocketAddr, bytes: &[u8]) -> (u16, String, String) {
    let mut s = TcpStream::connect(addr).expect("connects");
    s.set_read_timeout(Some(Duration::from_secs(30)))
        .expect("timeout");
    s.write_all(bytes).expect("request sent");
    let mut answer = Vec::new();
    s.read_to_end(&mut answer).expect("answer read");
    let text = String::from_utf8(answer).expect("UTF-8 answer");
    let (head, body) = text.split_once("\r\n\r\n").expect("a head and a body");
    let status = head
        .split(' ')
        .nth(1)
        .and_then(|c| c.parse().ok())
        .unwrap_or_else(|| panic!("no status in `{head}`"));
    (status, head.to_string(), body.to_string())
}

fn get(addr: SocketAddr, path: &str) -> (u16, String, String) {
    raw(
        addr,
        format!("GET {path} HTTP/1.1\r\nHost: {addr}\r\n\r\n").as_bytes(),
    )
}

fn post(addr: SocketAddr, body: &str) -> (u16, Value) {
    let (status, _, text) = raw(
        addr,
        format!(
            "POST /api/compute HTTP/1.1\r\nHost: {addr}\r\nContent-Type: application/json\r\n\
             Content-Length: {}\r\n\r\n{body}",
            body.len()
        )
        .as_bytes(),
    );
    let v = serde_json::from_str(&text).unwrap_or_else(|e| panic!("not JSON ({e}): {text}"));
    (status, v)
}

/// Equal but for the last bits that JSON text may round.
fn close(a: f64, b: f64) {
    assert!((a - b).abs() <= 1e-14 * b.abs().max(1e-300), "{a} vs {b}");
}

#[test]
fn page_and_results_of_the_mud_bike() {
    let server = start(&MudBike, ServeOptions::new(mudbike_study()), None);
    let addr = server.addr;
    let (status, head, page) = get(addr, "/");
    assert_eq!(status, 200);
    assert!(head.contains("Content-Security-Policy"), "{head}");
    for p in &MudBike.info().params {
        assert!(page.contains(&format!("id=\"f-{}\"", p.name)), "{}", p.name);
        let doc = mbody::report::svg::escape(&p.doc);
        assert!(page.contains(&doc), "{} doc", p.name);
    }
    for group in ["Masses and inertias", "Stiffnesses", "Damping", "Step case"] {
        assert!(page.contains(group), "{group}");
    }
    assert_eq!(get(addr, "/page.js").0, 200);
    assert_eq!(get(addr, "/page.css").0, 200);
    assert!(page.contains("id=\"comfort\""), "a ride-comfort section");

    // The results are the study's.
    let (status, r) = post(
        addr,
        r#"{"parameters": {"k_sus": "2e5"}, "speeds": "2, 4"}"#,
    );
    assert_eq!(status, 200, "{r}");
    let mut p = MudBikeParams::default();
    mbody::core::Parameters::set(&mut p, "k_sus", 2e5).expect("k_sus");
    let mut options = mudbike_study();
    options.speeds = vec![2.0, 4.0];
    let study = run(&MudBike, &p, &options).expect("study");
    let modes = r["modes"].as_array().expect("modes");
    assert_eq!(modes.len(), study.modes.modes.len());
    for (m, s) in modes.iter().zip(&study.modes.modes) {
        close(m["frequency_hz"].as_f64().expect("f"), s.frequency_hz);
        match s.damping_ratio {
            Some(z) => close(m["modal_zeta"].as_f64().expect("zeta"), z),
            None => assert!(m["modal_zeta"].is_null()),
        }
    }
    let q: Vec<f64> = r["equilibrium"]["coordinates"]
        .as_array()
        .expect("coordinates")
        .iter()
        .map(|c| c["value"].as_f64().expect("value"))
        .collect();
    q.iter()
        .zip(&study.equilibrium.q)
        .for_each(|(a, b)| close(*a, *b));
    assert_eq!(r["stability"]["stable"], true);
    // Every elastic mode has an exact pole and an animation; the pole has a damping ratio
    // when it is complex, none when it is real (an overdamped mode).
    for m in modes.iter().filter(|m| m["kind"] == "elastic") {
        let complex = m["exact"]["im"].as_f64().expect("an exact pole") != 0.0;
        assert_eq!(m["exact"]["zeta"].as_f64().is_some(), complex, "{m}");
        let kind = if complex { "oscillatory" } else { "real" };
        assert_eq!(m["exact"]["kind"], kind, "{m}");
    }
    let animations = r["animations"].as_array().expect("animations");
    assert_eq!(animations.len(), modes.len());
    assert!(
        animations[1]
            .as_str()
            .is_some_and(|s| s.contains("data-points"))
    );
    // The ride comfort at the request's speeds, the study's numbers, as a table.
    let c = &r["comfort"];
    assert_eq!(c["table"]["header"][1], "class A");
    assert_eq!(c["table"]["rows"].as_array().map(Vec::len), Some(2));
    let expected = study.comfort.as_ref().expect("comfort");
    for (k, case) in expected.cases.iter().enumerate() {
        let key = case.speed.to_string();
        for (road, x) in &case.results {
            let name = mbody::study::comfort::class_name(*road);
            close(
                c["by_speed"][key.as_str()][name]["weighted_rms"]
                    .as_f64()
                    .expect("a_w"),
                x.weighted_rms,
            );
        }
        assert_eq!(c["table"]["rows"][k][0], mbody::report::sig(case.speed, 4));
    }
    // The study's step responses, linear only: no tire radius is named, so there is no
    // enveloped step, and every case says so.
    let cases = r["steps"]["cases"].as_array().expect("cases");
    assert_eq!(cases.len(), 2);
    for c in cases {
        assert_eq!(c["computed"], true, "{c}");
        assert!(
            c["plot"].as_str().is_some_and(|p| p.contains("<svg")),
            "{c}"
        );
        assert!(
            c["notes"][0]
                .as_str()
                .is_some_and(|n| n.contains("no tire radius")),
            "{c}"
        );
    }

    // Every answer says how long it took on the server (the speed itself is measured by
    // `cargo bench --bench page`).
    let (_, r) = post(addr, r#"{"parameters": {"k_sus": "1.5e5"}}"#);
    let ms = r["server_ms"].as_f64().expect("server_ms");
    assert!(ms.is_finite() && ms > 0.0, "{ms}");
    server.stop();
}

#[test]
fn real_step_responses_on_the_page() {
    // The study's own step responses with the nonlinear run, on a short grid for the
    // unoptimized test build.
    let mut study = mudbike_study();
    study.step = StepOptions {
        grid: SampleGrid {
            t_end: 0.4,
            dt: 1e-3,
        },
        settling_horizon: 1.0,
        tire_radius: Some("r_tire".into()),
        ..StepOptions::default()
    };
    let mut with_nonlinear = ServeOptions::new(study.clone());
    with_nonlinear.nonlinear = true;
    let server = start(&MudBike, with_nonlinear, None);
    let addr = server.addr;
    let (status, r) = post(addr, r#"{"speeds": "5", "signal": "y_tF"}"#);
    assert_eq!(status, 200, "{r}");
    let s = &r["steps"];
    assert_eq!(s["signal"], "y_tF");
    assert_eq!(s["signals"].as_array().map(Vec::len), Some(11));
    let case = &s["cases"][0];
    assert_eq!(case["computed"], true);
    let plot = case["plot"].as_str().expect("plot");
    // Three histories overlaid, lift-off shaded.
    for label in [
        steps::IDEAL,
        steps::ENVELOPED,
        steps::NONLINEAR,
        "front_ground off",
    ] {
        assert!(plot.contains(label), "plot lacks `{label}`");
    }
    let warnings = case["warnings"].as_array().expect("warnings");
    assert!(
        warnings[0]
            .as_str()
            .is_some_and(|w| w.contains("OUTSIDE its range of validity")),
        "{warnings:?}"
    );
    assert!(!s["comparison"].as_array().expect("comparison").is_empty());
    // The same numbers as the study's own computation.
    let p = MudBikeParams::default();
    let mut options = study.clone();
    options.speeds = vec![5.0];
    let expected = run(&MudBike, &p, &options).expect("study");
    let a = &expected.steps[0].analysis;
    assert!(a.nonlinear.as_ref().is_some_and(|n| !n.lift_off.is_empty()));
    server.stop();
    // The page leaves the nonlinear run out by default and says so; without a tire radius
    // there is no enveloped step either.
    for (radius, histories, why) in [
        (Some("r_tire"), 2, WITHOUT_NONLINEAR),
        (None, 1, "no tire radius"),
    ] {
        let mut options = study.clone();
        options.step.tire_radius = radius.map(String::from);
        let server = start(&MudBike, ServeOptions::new(options), None);
        let (status, r) = post(server.addr, r#"{"speeds": "5"}"#);
        assert_eq!(status, 200, "{r}");
        let case = &r["steps"]["cases"][0];
        assert_eq!(case["computed"], true);
        let plot = case["plot"].as_str().expect("plot");
        assert_eq!(plot.matches("<polyline").count(), histories, "{radius:?}");
        assert!(
            case["notes"][0]
                .as_str()
                .is_some_and(|n| n.contains("Not computed") && n.contains(why)),
            "{case}"
        );
        server.stop();
    }
}

#[test]
fn wrong_values_are_reported_by_field_and_by_result() {
    let server = start(&MudBike, ServeOptions::new(mudbike_study()), None);
    let addr = server.addr;
    let (status, r) = post(
        addr,
        r#"{"parameters": {"m_b": "-70", "k_sus": "abc", "c_sus": "", "g": "inf"},
            "speeds": "5, -1", "step_height": "high"}"#,
    );
    assert_eq!(status, 422, "{r}");
    let f = &r["field_errors"];
    let says = |field: &str, text: &str| {
        assert!(
            f[field].as_str().is_some_and(|m| m.contains(text)),
            "{field}: {}",
            f[field]
        );
    };
    says("m_b", "mass must be positive");
    says("k_sus", "`abc` is not a number");
    says("c_sus", "a value is needed");
    says("g", "not a finite number");
    says("speeds", "a speed must be positive");
    says("step_height", "not a number");
    // No ground contact: the equilibrium does not converge, reported at the equilibrium.
    let (status, r) = post(addr, r#"{"parameters": {"k_cont0": "0", "k_cont2": "0"}}"#);
    assert_eq!(status, 422, "{r}");
    assert!(
        r["result_errors"]["equilibrium"]
            .as_str()
            .is_some_and(|m| m.contains("equilibrium not found")),
        "{r}"
    );
    // And the server goes on computing.
    assert_eq!(post(addr, "{}").0, 200);
    server.stop();
}

#[test]
fn malformed_requests_get_4xx_with_a_message() {
    let mut options = ServeOptions::new(mudbike_study());
    options.max_body = 1024;
    options.timeout = Duration::from_millis(300);
    let server = start(&MudBike, options, None);
    let addr = server.addr;
    let host = format!("Host: {addr}\r\n");
    let cases: Vec<(String, u16, &str)> = vec![
        ("HELLO\r\n\r\n".into(), 400, "malformed request line"),
        (format!("GET / HTTP/2.0\r\n{host}\r\n"), 505, "HTTP/1.1"),
        (
            format!("get / HTTP/1.1\r\n{host}\r\n"),
            400,
            "malformed method",
        ),
        (format!("GET nowhere HTTP/1.1\r\n{host}\r\n"), 400, "path"),
        (
            "GET / HTTP/1.1\r\n\r\n".into(),
            400,
            "Host header is missing",
        ),
        (
            "GET / HTTP/1.1\r\nHost: attacker.example:80\r\n\r\n".into(),
            403,
            "only requests to 127.0.0.1",
        ),
        (
            format!("GET / HTTP/1.1\r\n{host}bad header\r\n\r\n"),
            400,
            "header",
        ),
        (
            format!("GET /nope HTTP/1.1\r\n{host}\r\n"),
            404,
            "nothing is at",
        ),
        (
            format!("GET /../Cargo.toml HTTP/1.1\r\n{host}\r\n"),
            404,
            "nothing is at",
        ),
        (
            format!("GET /src/serve/page.js HTTP/1.1\r\n{host}\r\n"),
            404,
            "nothing",
        ),
        (format!("DELETE / HTTP/1.1\r\n{host}\r\n"), 405, "use GET"),
        (
            format!("GET /api/compute HTTP/1.1\r\n{host}\r\n"),
            405,
            "use POST",
        ),
        (
            format!("POST /api/compute HTTP/1.1\r\n{host}Content-Length: 99999\r\n\r\n"),
            413,
            "at most 1024",
        ),
        (
            format!(
                "POST /api/compute HTTP/1.1\r\n{host}Transfer-Encoding: chunked\r\n\r\n0\r\n\r\n"
            ),
            411,
            "Content-Length",
        ),
        (
            format!("POST /api/compute HTTP/1.1\r\n{host}Content-Length: x\r\n\r\n"),
            400,
            "malformed Content-Length",
        ),
        (
            format!(
                "POST /api/compute HTTP/1.1\r\n{host}Content-Length: 2\r\nContent-Length: 2\r\n\r\n{{}}"
            ),
            400,
            "more than one Content-Length",
        ),
        (
            format!(
                "GET / HTTP/1.1\r\n{host}X-Big: {}\r\n\r\n",
                "a".repeat(20_000)
            ),
            431,
            "head is larger",
        ),
        (
            format!("GET / HTTP/1.1\r\n{host}"),
            408,
            "not received in time",
        ),
        (
            format!("POST /api/compute HTTP/1.1\r\n{host}Content-Length: 10\r\n\r\n{{}}"),
            408,
            "not received in time",
        ),
    ];
    for (request, status, text) in &cases {
        let (got, _, body) = raw(addr, request.as_bytes());
        assert_eq!(got, *status, "{request:?}: {body}");
        assert!(body.contains(text), "{request:?}: {body}");
    }
    let bodies: [(&str, &str); 7] = [
        ("not json", "not JSON"),
        ("[1, 2]", "must be a JSON object"),
        (r#"{"colour": "red"}"#, "unknown key `colour`"),
        (
            r#"{"parameters": {"k_suss": "1"}}"#,
            "no parameter is named `k_suss`",
        ),
        (r#"{"parameters": [1]}"#, "`parameters` must be an object"),
        (r#"{"parameters": {"k_sus": {"v": 1}}}"#, "text or a number"),
        (r#"{"signal": 3}"#, "`signal` must be text"),
    ];
    for (body, text) in bodies {
        let (status, r) = post(addr, body);
        assert_eq!(status, 400, "{body}: {r}");
        assert!(
            r["error"].as_str().is_some_and(|m| m.contains(text)),
            "{body}: {r}"
        );
    }
    // Invalid UTF-8 and a body cut short.
    let (status, _, body) = raw(
        addr,
        format!("POST /api/compute HTTP/1.1\r\n{host}Content-Length: 2\r\n\r\n\u{0}\u{1}")
            .as_bytes(),
    );
    assert_eq!(status, 400, "{body}");
    let mut s = TcpStream::connect(addr).expect("connects");
    s.write_all(
        format!("POST /api/compute HTTP/1.1\r\n{host}Content-Length: 50\r\n\r\n{{").as_bytes(),
    )
    .expect("sent");
    s.shutdown(std::net::Shutdown::Write).expect("half close");
    let mut answer = String::new();
    s.read_to_string(&mut answer).expect("answer");
    assert!(answer.starts_with("HTTP/1.1 400"), "{answer}");
    // After all that the server still serves.
    assert_eq!(get(addr, "/").0, 200);
    assert_eq!(post(addr, "{}").0, 200);
    server.stop();
}

#[test]
fn any_model_gets_a_page() {
    let study = StudyOptions {
        pinned: Vec::new(),
        wheelbase_points: None,
        speeds: Vec::new(),
        step_height: 0.0,
        ..StudyOptions::default()
    };
    let server = start(&Chain, ServeOptions::new(study), None);
    let addr = server.addr;
    let (status, _, page) = get(addr, "/");
    assert_eq!(status, 200);
    assert!(page.contains("<h1>Chain</h1>") && page.contains("id=\"f-k\""));
    assert!(
        page.contains("no inputs"),
        "no step case for a model without inputs"
    );
    let (status, r) = post(addr, r#"{"parameters": {"k": 800}}"#);
    assert_eq!(status, 200, "{r}");
    // Two equal masses between three equal springs: √(k/m) and √(3k/m).
    let f: Vec<f64> = r["modes"]
        .as_array()
        .expect("modes")
        .iter()
        .map(|m| m["frequency_hz"].as_f64().expect("f"))
        .collect();
    let w = (800.0_f64 / 2.0).sqrt() / (2.0 * std::f64::consts::PI);
    assert!(
        (f[0] - w).abs() < 1e-9 * w && (f[1] - 3f64.sqrt() * w).abs() < 1e-9 * w,
        "{f:?}"
    );
    // No drawing hints: the bodies are drawn as dots, and they move.
    assert_eq!(r["modes"][0]["kind"], "elastic");
    assert!(
        r["animations"][0]
            .as_str()
            .is_some_and(|s| s.contains("class=\"dot\"") && s.contains("data-cx")),
        "{}",
        r["animations"][0]
    );
    assert_eq!(r["steps"]["applies"], false);
    assert!(r["comfort"].is_null() && !page.contains("id=\"comfort\""));
    let (status, r) = post(addr, r#"{"parameters": {"m": "0"}}"#);
    assert_eq!(status, 422);
    assert!(
        r["field_errors"]["m"]
            .as_str()
            .is_some_and(|m| m.contains("mass must be positive"))
    );
    server.stop();
}

/// A door that a study computation waits at: lets a test hold a computation while it acts.
struct Gate {
    state: std::sync::Mutex<(usize, bool)>,
    changed: std::sync::Condvar,
}

impl Gate {
    const fn new() -> Self {
        Gate {
            state: std::sync::Mutex::new((0, false)),
            changed: std::sync::Condvar::new(),
        }
    }

    /// Counts one arrival and waits until the gate is open (20 s at most, so a failing test
    /// cannot hang).
    fn pass(&self) {
        let mut s = self.state.lock().expect("gate");
        s.0 += 1;
        self.changed.notify_all();
        let _ = self
            .changed
            .wait_timeout_while(s, Duration::from_secs(20), |s| !s.1)
            .expect("gate");
    }

    /// Waits until `n` computations have arrived (20 s at most).
    fn wait_for(&self, n: usize) {
        let s = self.state.lock().expect("gate");
        let (s, _) = self
            .changed
            .wait_timeout_while(s, Duration::from_secs(20), |s| s.0 < n)
            .expect("gate");
        assert!(s.0 >= n, "{} of {n} computations arrived", s.0);
    }

    /// How many computations have arrived.
    fn arrivals(&self) -> usize {
        self.state.lock().expect("gate").0
    }

    fn open(&self) {
        self.state.lock().expect("gate").1 = true;
        self.changed.notify_all();
    }
}

fn chain_study() -> StudyOptions {
    StudyOptions {
        pinned: Vec::new(),
        wheelbase_points: None,
        speeds: Vec::new(),
        step_height: 0.0,
        ..StudyOptions::default()
    }
}

static LATE_BYTES: Gate = Gate::new();

/// The study, once the test lets it through [`LATE_BYTES`].
fn held_for_late_bytes(
    model: &Chain,
    p: &ChainParams,
    options: &StudyOptions,
) -> Result<Study, StudyError> {
    LATE_BYTES.pass();
    run(model, p, options)
}

#[test]
fn framing_of_host_and_content_length_is_strict() {
    let server = start(&Chain, ServeOptions::new(chain_study()), None);
    let addr = server.addr;
    let host = format!("Host: {addr}\r\n");
    // A second Host header, whichever comes first (RFC 9112 §3.2: 400).
    for hosts in [
        format!("{host}Host: attacker.example\r\n"),
        format!("Host: attacker.example\r\n{host}"),
        format!("{host}{host}"),
    ] {
        let (status, _, body) = raw(addr, format!("GET / HTTP/1.1\r\n{hosts}\r\n").as_bytes());
        assert_eq!(status, 400, "{hosts:?}: {body}");
        assert!(body.contains("more than one Host"), "{body}");
    }
    // Content-Length is digits only.
    for length in ["+2", "-2", "2 2", "0x2", "2,2", "", "\u{ff12}"] {
        let (status, _, body) = raw(
            addr,
            format!("POST /api/compute HTTP/1.1\r\n{host}Content-Length: {length}\r\n\r\n{{}}")
                .as_bytes(),
        );
        assert_eq!(status, 400, "Content-Length: {length:?}: {body}");
        assert!(
            body.contains("malformed Content-Length"),
            "{length:?}: {body}"
        );
    }
    // Too many digits is too large a body, not a wrapped number.
    let (status, _, body) = raw(
        addr,
        format!(
            "POST /api/compute HTTP/1.1\r\n{host}Content-Length: 99999999999999999999999\r\n\r\n{{}}"
        )
        .as_bytes(),
    );
    assert_eq!(status, 413, "{body}");
    // A control character in a header value.
    let (status, _, body) = raw(
        addr,
        format!("GET / HTTP/1.1\r\n{host}X-A: a\u{0}b\r\n\r\n").as_bytes(),
    );
    assert_eq!(status, 400, "{body}");
    assert!(body.contains("control character"), "{body}");
    // Whitespace around a valid length is allowed (RFC 9110 §5.5).
    let (status, _, body) = raw(
        addr,
        format!("POST /api/compute HTTP/1.1\r\n{host}Content-Length:  2 \r\n\r\n{{}}").as_bytes(),
    );
    assert_eq!(status, 200, "{body}");
    server.stop();
}

#[test]
fn body_bytes_past_the_content_length_are_refused() {
    let server = start(
        &Chain,
        ServeOptions::new(chain_study()),
        Some(held_for_late_bytes),
    );
    let addr = server.addr;
    let request =
        format!("POST /api/compute HTTP/1.1\r\nHost: {addr}\r\nContent-Length: 2\r\n\r\n{{}}");
    let send = || {
        let mut s = TcpStream::connect(addr).expect("connects");
        s.set_read_timeout(Some(Duration::from_secs(30)))
            .expect("timeout");
        s.write_all(request.as_bytes()).expect("sent");
        s
    };
    let refused_at_once = |mut s: TcpStream| {
        s.write_all(b"late").expect("late bytes sent");
        let mut answer = String::new();
        s.read_to_string(&mut answer).expect("an answer");
        assert!(answer.starts_with("HTTP/1.1 400"), "{answer}");
        assert!(
            answer.contains("more bytes than the Content-Length"),
            "{answer}"
        );
    };
    // The bytes come late: after the request was complete, while it is computed (held at the
    // gate) or waits for its computation. Both are refused at once, before the gate opens.
    let computed = send();
    LATE_BYTES.wait_for(1);
    let waiting = send();
    let until = std::time::Instant::now() + Duration::from_secs(10);
    while server.monitor.computations() < 2 && std::time::Instant::now() < until {
        std::thread::sleep(Duration::from_millis(10));
    }
    assert_eq!(server.monitor.computations(), 2);
    refused_at_once(computed);
    refused_at_once(waiting);
    LATE_BYTES.open();
    // Bytes that come with the request are refused as before, and a request without extra
    // bytes is computed.
    let (status, _, body) = raw(addr, format!("{request}xx").as_bytes());
    assert_eq!(status, 400, "{body}");
    let (status, _, body) = raw(addr, request.as_bytes());
    assert_eq!(status, 200, "{body}");
    // The refused request that was still waiting was never computed.
    assert_eq!(LATE_BYTES.arrivals(), 2);
    server.stop();
}

static PANICS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

/// A study computation that panics.
fn panicking(_: &Chain, _: &ChainParams, _: &StudyOptions) -> Result<Study, StudyError> {
    PANICS.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
    panic!("a study computation that fails");
}

#[test]
fn a_computation_that_panics_is_a_500_and_the_server_goes_on() {
    let server = start(&Chain, ServeOptions::new(chain_study()), Some(panicking));
    let addr = server.addr;
    for n in 1..=2 {
        let (status, r) = post(addr, "{}");
        assert_eq!(status, 500, "{r}");
        assert!(
            r["error"]
                .as_str()
                .is_some_and(|m| m.contains("failed unexpectedly")),
            "{r}"
        );
        assert_eq!(PANICS.load(std::sync::atomic::Ordering::SeqCst), n);
    }
    assert_eq!(get(addr, "/").0, 200);
    server.stop();
}

#[test]
fn connections_beyond_the_limit_are_refused_without_holding_up_the_accept_loop() {
    let mut options = ServeOptions::new(chain_study());
    options.max_connections = 4;
    options.timeout = Duration::from_secs(1);
    let server = start(&Chain, options, None);
    let addr = server.addr;
    // Clients that connect and send nothing fill the connections.
    let silent: Vec<TcpStream> = (0..4)
        .map(|_| TcpStream::connect(addr).expect("connects"))
        .collect();
    let until = std::time::Instant::now() + Duration::from_secs(10);
    while server.monitor.connections() < 4 && std::time::Instant::now() < until {
        std::thread::sleep(Duration::from_millis(10));
    }
    assert_eq!(server.monitor.connections(), 4);
    // Dozens more that neither send nor read are refused by tasks of their own...
    let beyond: Vec<TcpStream> = (0..30)
        .map(|_| TcpStream::connect(addr).expect("connects"))
        .collect();
    // ... so the next one is told at once, within a second.
    let mut s = TcpStream::connect(addr).expect("connects");
    s.set_read_timeout(Some(Duration::from_secs(1)))
        .expect("timeout");
    let mut answer = String::new();
    s.read_to_string(&mut answer)
        .expect("a 503 within a second");
    assert!(answer.starts_with("HTTP/1.1 503"), "{answer}");
    assert!(
        answer.contains("too many connections at once (at most 4)"),
        "{answer}"
    );
    // The silent clients are answered 408 at the deadline, and the server serves again.
    for mut s in silent {
        s.set_read_timeout(Some(Duration::from_secs(10)))
            .expect("timeout");
        let mut answer = String::new();
        s.read_to_string(&mut answer).expect("a 408");
        assert!(answer.starts_with("HTTP/1.1 408"), "{answer}");
    }
    drop(beyond);
    let until = std::time::Instant::now() + Duration::from_secs(10);
    while server.monitor.connections() > 0 && std::time::Instant::now() < until {
        std::thread::sleep(Duration::from_millis(10));
    }
    assert_eq!(get(addr, "/").0, 200);
    server.stop();
}

static BUSY: Gate = Gate::new();

/// The study, once the test lets it through [`BUSY`].
fn held_while_busy(
    model: &Chain,
    p: &ChainParams,
    options: &StudyOptions,
) -> Result<Study, StudyError> {
    BUSY.pass();
    run(model, p, options)
}

#[test]
fn computations_beyond_the_limit_get_503() {
    let mut options = ServeOptions::new(chain_study());
    options.max_computations = 2;
    let server = start(&Chain, options, Some(held_while_busy));
    let addr = server.addr;
    // One computation held at the gate, one waiting behind it.
    let held: Vec<_> = (0..2)
        .map(|i| {
            std::thread::spawn(move || {
                post(addr, &format!(r#"{{"parameters": {{"k": {}}}}}"#, 600 + i))
            })
        })
        .collect();
    BUSY.wait_for(1);
    let until = std::time::Instant::now() + Duration::from_secs(10);
    while server.monitor.computations() < 2 && std::time::Instant::now() < until {
        std::thread::sleep(Duration::from_millis(10));
    }
    assert_eq!(server.monitor.computations(), 2);
    // A third is refused with a message; pages are still served.
    let (status, r) = post(addr, "{}");
    assert_eq!(status, 503, "{r}");
    assert!(
        r["error"]
            .as_str()
            .is_some_and(|m| m.contains("2 computations are waiting already")),
        "{r}"
    );
    assert_eq!(get(addr, "/").0, 200);
    BUSY.open();
    for (i, h) in held.into_iter().enumerate() {
        let (status, r) = h.join().expect("answered");
        assert_eq!(status, 200, "{r}");
        // √(k/m) for the first mode of the chain, for this request's k.
        let w = ((600.0 + i as f64) / 2.0).sqrt() / (2.0 * std::f64::consts::PI);
        let f = r["modes"][0]["frequency_hz"].as_f64().expect("f");
        assert!((f - w).abs() < 1e-9 * w, "{f} vs {w}");
    }
    // The answer reaches the client before the server's task ends and counts itself out.
    let until = std::time::Instant::now() + Duration::from_secs(10);
    while server.monitor.computations() > 0 && std::time::Instant::now() < until {
        std::thread::sleep(Duration::from_millis(10));
    }
    assert_eq!(server.monitor.computations(), 0);
    server.stop();
}
