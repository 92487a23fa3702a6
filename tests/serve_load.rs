//! The page server under load, on loopback only, bounded in count and time: dozens of slow
//! clients trickling bytes do not lock anyone out (each is cut off at the deadline of its whole
//! request, while normal requests are answered within a second), a couple of hundred concurrent
//! requests are all answered correctly, and afterwards the server's threads and open connections
//! are back to their idle count.
//!
//! One test in its own binary, so that the thread count of the process (`/proc/self/task`) is
//! this test's alone.

mod serve_support;

use std::io::{ErrorKind, Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::sync::{Arc, Barrier};
use std::time::{Duration, Instant};

use mbody::serve::ServeOptions;
use mbody::study::StudyOptions;
use serde_json::Value;
use serve_support::start;

mbody::model!("models/two_mass_chain.mbd");

/// Slow clients connected at once.
const SLOW: usize = 40;
/// Concurrent requests.
const CONCURRENT: usize = 200;
/// The server's deadline for a request's head and body.
const DEADLINE: Duration = Duration::from_secs(2);
/// Time between two bytes of a slow client.
const TRICKLE: Duration = Duration::from_millis(100);

/// The threads of this process.
fn threads() -> usize {
    std::fs::read_dir("/proc/self/task")
        .expect("/proc/self/task lists the threads")
        .count()
}

/// Status and body of one answer read to the end of the connection.
fn parse(answer: &[u8]) -> (u16, String) {
    let text = String::from_utf8_lossy(answer);
    let (head, body) = text.split_once("\r\n\r\n").unwrap_or((&text, ""));
    let status = head
        .split(' ')
        .nth(1)
        .and_then(|c| c.parse().ok())
        .unwrap_or(0);
    (status, body.to_string())
}

/// Sends `request` at once and reads the answer, the whole exchange within `limit`.
fn request(addr: SocketAddr, request: &str, limit: Duration) -> (u16, String) {
    let mut s = TcpStream::connect(addr).expect("connects");
    s.set_read_timeout(Some(limit)).expect("timeout");
    s.set_write_timeout(Some(limit)).expect("timeout");
    s.write_all(request.as_bytes()).expect("sent");
    let mut answer = Vec::new();
    s.read_to_end(&mut answer)
        .unwrap_or_else(|e| panic!("no answer to {request:?} within {limit:?}: {e}"));
    parse(&answer)
}

fn get(addr: SocketAddr, path: &str, limit: Duration) -> (u16, String) {
    request(
        addr,
        &format!("GET {path} HTTP/1.1\r\nHost: {addr}\r\n\r\n"),
        limit,
    )
}

/// The chain's two frequencies (Hz) computed by the server for spring stiffness `k`.
fn compute(addr: SocketAddr, k: f64, limit: Duration) -> Vec<f64> {
    let body = format!(r#"{{"parameters": {{"k": {k}}}}}"#);
    let (status, text) = request(
        addr,
        &format!(
            "POST /api/compute HTTP/1.1\r\nHost: {addr}\r\nContent-Length: {}\r\n\r\n{body}",
            body.len()
        ),
        limit,
    );
    assert_eq!(status, 200, "k = {k}: {text}");
    let v: Value = serde_json::from_str(&text).expect("JSON");
    v["modes"]
        .as_array()
        .expect("modes")
        .iter()
        .map(|m| m["frequency_hz"].as_f64().expect("f"))
        .collect()
}

/// Two equal masses `m` between three equal springs `k`: √(k/m) and √(3k/m), in Hz.
fn chain_frequencies(k: f64) -> [f64; 2] {
    let w = (k / 2.0).sqrt() / (2.0 * std::f64::consts::PI);
    [w, 3f64.sqrt() * w]
}

fn assert_chain(f: &[f64], k: f64) {
    let expected = chain_frequencies(k);
    assert_eq!(f.len(), 2, "{f:?}");
    for (a, b) in f.iter().zip(expected) {
        assert!((a - b).abs() < 1e-9 * b, "k = {k}: {f:?} vs {expected:?}");
    }
}

/// A client that sends a valid request one byte every [`TRICKLE`], reading between bytes,
/// until it is answered or has sent it all: the status it got and when, after connecting.
/// A slow head (`in_body` false) or a head at once and a slow body.
fn slow_client(addr: SocketAddr, in_body: bool) -> (u16, Duration) {
    let padding = "a".repeat(200);
    let (at_once, slowly) = if in_body {
        let body = format!(r#"{{"signal": "{padding}"}}"#);
        (
            format!(
                "POST /api/compute HTTP/1.1\r\nHost: {addr}\r\nContent-Length: {}\r\n\r\n",
                body.len()
            ),
            body,
        )
    } else {
        (
            String::new(),
            format!("GET / HTTP/1.1\r\nHost: {addr}\r\nX-Padding: {padding}\r\n\r\n"),
        )
    };
    let mut s = TcpStream::connect(addr).expect("a slow client connects");
    let start = Instant::now();
    s.write_all(at_once.as_bytes()).expect("head sent");
    s.set_read_timeout(Some(TRICKLE)).expect("timeout");
    let mut answer = Vec::new();
    let mut chunk = [0u8; 4096];
    for byte in slowly.as_bytes() {
        if s.write_all(&[*byte]).is_err() {
            break;
        }
        match s.read(&mut chunk) {
            Ok(0) => break,
            Ok(n) => {
                answer.extend_from_slice(&chunk[..n]);
                break;
            }
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {}
            Err(_) => break,
        }
    }
    let at = start.elapsed();
    s.set_read_timeout(Some(Duration::from_secs(5)))
        .expect("timeout");
    let mut rest = Vec::new();
    let _ = s.read_to_end(&mut rest);
    answer.extend_from_slice(&rest);
    let (status, body) = parse(&answer);
    if status != 0 {
        assert!(body.contains("not received in time"), "{body}");
    }
    (status, at)
}

#[test]
fn slow_and_many_clients_do_not_lock_anyone_out() {
    let study = StudyOptions {
        pinned: Vec::new(),
        wheelbase_points: None,
        speeds: Vec::new(),
        step_height: 0.0,
        ..StudyOptions::default()
    };
    let mut options = ServeOptions::new(study);
    options.timeout = DEADLINE;
    // Room for every computation of the concurrent requests (the limit itself is tested in
    // tests/serve_http.rs).
    options.max_computations = CONCURRENT;
    let server = start(&Chain, options, None);
    let addr = server.addr;
    let (status, page) = get(addr, "/", Duration::from_secs(10));
    assert_eq!(status, 200);
    assert!(page.contains("<h1>Chain</h1>"));
    let (_, script) = get(addr, "/page.js", Duration::from_secs(10));
    let idle = threads();

    // Dozens of slow clients: each would need over 20 s to send its head, or its body.
    let slow: Vec<_> = (0..SLOW)
        .map(|i| std::thread::spawn(move || slow_client(addr, i % 2 == 1)))
        .collect();
    std::thread::sleep(Duration::from_millis(300));
    // Normal requests are answered meanwhile, each within a second.
    let second = Duration::from_secs(1);
    for i in 0..6 {
        let (status, body) = get(addr, "/", second);
        assert_eq!((status, body == page), (200, true), "page {i}");
        let k = 400.0 + 100.0 * i as f64;
        assert_chain(&compute(addr, k, second), k);
    }
    // Every slow client is cut off at the deadline of its whole request (not of each read)
    // with 408.
    for client in slow {
        let (status, at) = client.join().expect("a slow client ends");
        assert_eq!(status, 408, "a slow client after {at:?}");
        assert!(
            at < DEADLINE + Duration::from_secs(2),
            "a slow client was answered only after {at:?}"
        );
    }

    // A couple of hundred concurrent requests, all answered correctly.
    let start_line = Arc::new(Barrier::new(CONCURRENT));
    let clients: Vec<_> = (0..CONCURRENT)
        .map(|i| {
            let start_line = start_line.clone();
            let (page, script) = (page.clone(), script.clone());
            std::thread::spawn(move || {
                start_line.wait();
                let limit = Duration::from_secs(30);
                match i % 4 {
                    0 => {
                        let k = 300.0 + i as f64;
                        assert_chain(&compute(addr, k, limit), k);
                    }
                    1 => assert_eq!(get(addr, "/page.js", limit), (200, script)),
                    _ => assert_eq!(get(addr, "/", limit), (200, page)),
                }
            })
        })
        .collect();
    for c in clients {
        c.join()
            .expect("every concurrent request is answered correctly");
    }

    // Back to idle: the threads of the process as before the load, no connection open and
    // no computation left.
    let until = Instant::now() + Duration::from_secs(5);
    let load = || {
        (
            threads(),
            server.monitor.connections(),
            server.monitor.computations(),
        )
    };
    while load() != (idle, 0, 0) && Instant::now() < until {
        std::thread::sleep(Duration::from_millis(20));
    }
    assert_eq!(
        load(),
        (idle, 0, 0),
        "threads, connections, computations after the load"
    );
    server.stop();
}
