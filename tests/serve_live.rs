//! The live page server over plain HTTP: `GET /api/events` (its head, its frames, its
//! heartbeat, its cap, clients that go away or never read) and the model following its file:
//! a changed default reaches the page and the computation, a syntax error is published located
//! where the compiler locates it while the last good model keeps computing, a fix clears it, a
//! deleted file is an error and its return a recovery.

mod live_support;

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::time::Duration;

use live_support::{Events, Live, save, scratch_dir};
use mbody::serve::ServeOptions;
use mbody::study::StudyOptions;
use serde_json::Value;

const WAIT: Duration = Duration::from_secs(20);

const PENDULUM: &str = include_str!("../models/pendulum.mbd");

fn options() -> ServeOptions {
    let mut o = ServeOptions::new(StudyOptions::default());
    o.poll = Duration::from_millis(20);
    o
}

/// One request, the whole answer: (status, head, body).
fn request(addr: SocketAddr, method: &str, path: &str, body: &str) -> (u16, String, String) {
    let mut s = TcpStream::connect(addr).expect("connects");
    s.set_read_timeout(Some(WAIT)).unwrap();
    write!(
        s,
        "{method} {path} HTTP/1.1\r\nHost: 127.0.0.1:{}\r\nContent-Length: {}\r\n\r\n{body}",
        addr.port(),
        body.len()
    )
    .unwrap();
    let mut out = Vec::new();
    s.read_to_end(&mut out).expect("reads the answer");
    let text = String::from_utf8_lossy(&out).into_owned();
    let (head, body) = text.split_once("\r\n\r\n").expect("a head");
    let status = head[9..12].parse().expect("a status");
    (status, head.to_string(), body.to_string())
}

/// The `data-default` of the page's field `name`.
fn page_default(addr: SocketAddr, name: &str) -> String {
    let (status, _, page) = request(addr, "GET", "/", "");
    assert_eq!(status, 200);
    let at = page
        .find(&format!("name=\"{name}\""))
        .unwrap_or_else(|| panic!("the page has a field {name}"));
    let rest = &page[at..];
    let from = rest.find("data-default=\"").unwrap() + "data-default=\"".len();
    rest[from..from + rest[from..].find('"').unwrap()].to_string()
}

/// The equilibrium angle's reference as the computation answers it (the `coord th = …` value).
fn computed_reference(addr: SocketAddr) -> f64 {
    let (status, _, body) = request(addr, "POST", "/api/compute", "{}");
    assert_eq!(status, 200, "{body}");
    let v: Value = serde_json::from_str(&body).unwrap();
    v["equilibrium"]["coordinates"][0]["reference"]
        .as_f64()
        .expect("a reference")
}

#[test]
fn the_model_follows_its_file() {
    let dir = scratch_dir("live-follow");
    let path = dir.join("pendulum.mbd");
    std::fs::write(&path, PENDULUM).unwrap();
    let live = Live::start(&path, options());
    let head = {
        let mut s = TcpStream::connect(live.addr).unwrap();
        write!(
            s,
            "HEAD /api/events HTTP/1.1\r\nHost: 127.0.0.1:{}\r\n\r\n",
            live.addr.port()
        )
        .unwrap();
        let mut out = String::new();
        s.read_to_string(&mut out).unwrap();
        out
    };
    assert!(head.starts_with("HTTP/1.1 405"), "{head}");

    let mut events = Events::open(live.addr);
    assert!(events.read_until("\r\n\r\n", WAIT));
    let head = events.text.clone();
    assert!(head.starts_with("HTTP/1.1 200 OK\r\n"), "{head}");
    assert!(
        head.contains("Content-Type: text/event-stream\r\n"),
        "{head}"
    );
    assert!(
        !head.to_ascii_lowercase().contains("content-length"),
        "{head}"
    );
    assert_eq!(events.next("model", WAIT).unwrap()["version"], 0);
    assert_eq!(live.monitor.events(), 1);
    assert_eq!(page_default(live.addr, "m"), "3");
    assert!((computed_reference(live.addr) - 0.3).abs() < 1e-15);

    // A changed default: a new model, on the page and in the computation.
    let edited = PENDULUM
        .replace("param m = 3 kg", "param m = 4.5 kg")
        .replace("coord th = 0.3 rad", "coord th = 0.25 rad");
    save(&path, &edited);
    assert_eq!(events.next("model", WAIT).unwrap()["version"], 1);
    assert_eq!(page_default(live.addr, "m"), "4.5");
    assert!((computed_reference(live.addr) - 0.25).abs() < 1e-15);

    // A syntax error: located where the text has it; the last good model still computes.
    let broken = edited.replace("param l = 0.5 m", "param l = = 0.5 m");
    let line = broken.lines().position(|l| l.contains("= = 0.5")).unwrap() + 1;
    let column = broken.lines().nth(line - 1).unwrap().find("= 0.5").unwrap() + 1;
    save(&path, &broken);
    let d = events
        .next("diagnostics", WAIT)
        .expect("the errors are published");
    let first = &d["diagnostics"][0];
    assert_eq!(first["line"], line, "{d}");
    assert_eq!(first["column"], column, "{d}");
    assert_eq!(first["file"], path.display().to_string());
    let rendered = first["rendered"].as_str().unwrap();
    assert!(
        rendered.contains("param l = = 0.5 m"),
        "the line: {rendered}"
    );
    assert!(
        rendered
            .lines()
            .any(|l| l.ends_with(&format!("{}^", " ".repeat(column - 1))) || l.contains('^')),
        "a caret: {rendered}"
    );
    assert!(!first["message"].as_str().unwrap().is_empty());
    assert_eq!(
        page_default(live.addr, "m"),
        "4.5",
        "the last good page stays"
    );
    assert!((computed_reference(live.addr) - 0.25).abs() < 1e-15);

    // The fix: a new model and the errors cleared.
    save(&path, PENDULUM);
    assert_eq!(events.next("model", WAIT).unwrap()["version"], 2);
    assert!(events.next("cleared", WAIT).is_some());
    assert_eq!(page_default(live.addr, "m"), "3");

    // A deleted file is an error and the server goes on; its return recovers.
    std::fs::remove_file(&path).unwrap();
    let d = events
        .next("diagnostics", WAIT)
        .expect("the missing file is published");
    assert_eq!(d["diagnostics"][0]["line"], 0, "{d}");
    assert!((computed_reference(live.addr) - 0.3).abs() < 1e-15);
    std::fs::write(&path, &edited).unwrap();
    assert_eq!(events.next("model", WAIT).unwrap()["version"], 3);
    assert!(events.next("cleared", WAIT).is_some());

    // A second stream joining now gets the state as it is.
    let mut late = Events::open(live.addr);
    assert_eq!(late.next("model", WAIT).unwrap()["version"], 3);
    assert!(!late.text.contains("event: diagnostics"));
    drop((events, late));
    live.stop();
    std::fs::remove_dir_all(&dir).unwrap();
}

/// An edit made as soon as the server is up, before its watcher has looked at the file even
/// once, is a change too: the watcher starts from the file as the first model was loaded.
#[test]
fn an_edit_before_the_first_look_is_seen() {
    let dir = scratch_dir("live-early");
    let path = dir.join("pendulum.mbd");
    std::fs::write(&path, PENDULUM).unwrap();
    let mut o = options();
    o.poll = Duration::from_millis(500);
    let live = Live::start(&path, o);
    save(
        &path,
        &PENDULUM.replace("param m = 3 kg", "param m = 4.5 kg"),
    );
    let mut events = Events::open(live.addr);
    assert_eq!(events.next("model", WAIT).unwrap()["version"], 0);
    assert_eq!(
        events
            .next("model", WAIT)
            .expect("the edit reaches the page")["version"],
        1
    );
    assert_eq!(page_default(live.addr, "m"), "4.5");
    live.stop();
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn heartbeats_keep_coming_and_gone_clients_are_noticed() {
    let dir = scratch_dir("live-heartbeat");
    let path = dir.join("pendulum.mbd");
    std::fs::write(&path, PENDULUM).unwrap();
    let mut o = options();
    o.heartbeat = Duration::from_millis(50);
    let live = Live::start(&path, o);
    let mut events = Events::open(live.addr);
    for _ in 0..3 {
        assert!(
            events.read_until(": heartbeat\n\n", WAIT),
            "{}",
            events.text
        );
        let at = events.text.rfind(": heartbeat\n\n").unwrap();
        events.text.replace_range(at..at + 2, "#");
    }
    assert_eq!(live.monitor.events(), 1);
    drop(events);
    // The closed connection ends its stream at the next read or heartbeat.
    let start = std::time::Instant::now();
    while live.monitor.events() > 0 && start.elapsed() < WAIT {
        std::thread::sleep(Duration::from_millis(10));
    }
    assert_eq!(live.monitor.events(), 0, "the gone client's stream ended");
    live.stop();
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn event_streams_have_their_own_cap_and_hold_up_no_one() {
    let dir = scratch_dir("live-cap");
    let path = dir.join("pendulum.mbd");
    std::fs::write(&path, PENDULUM).unwrap();
    let mut o = options();
    o.max_events = 4;
    o.max_connections = 400;
    let live = Live::start(&path, o);
    let mut open: Vec<Events> = (0..4).map(|_| Events::open(live.addr)).collect();
    for e in &mut open {
        assert!(e.next("model", WAIT).is_some());
    }
    assert_eq!(live.monitor.events(), 4);
    let (status, _, body) = request(live.addr, "GET", "/api/events", "");
    assert_eq!(status, 503, "{body}");
    assert!(body.contains("at most that many"), "{body}");

    // Hundreds of clients that ask for events and never read: each beyond the cap is answered
    // and closed, and the page is still served.
    let idle: Vec<TcpStream> = (0..300)
        .map(|_| {
            let mut s = TcpStream::connect(live.addr).unwrap();
            let _ = write!(
                s,
                "GET /api/events HTTP/1.1\r\nHost: 127.0.0.1:{}\r\n\r\n",
                live.addr.port()
            );
            s
        })
        .collect();
    let (status, _, page) = request(live.addr, "GET", "/", "");
    assert_eq!(status, 200);
    assert!(page.contains("data-version=\"0\""));
    assert_eq!(live.monitor.events(), 4, "the cap holds");
    drop(idle);

    // A stream that closes frees its place.
    open.pop();
    let start = std::time::Instant::now();
    while live.monitor.events() > 3 && start.elapsed() < WAIT {
        std::thread::sleep(Duration::from_millis(10));
    }
    let mut again = Events::open(live.addr);
    assert!(again.next("model", WAIT).is_some(), "{}", again.text);

    // Beyond the cap again with four open; a request with bytes past its head is refused.
    let mut chatty = Events::open(live.addr);
    assert!(chatty.read_until("\r\n\r\n", WAIT) && chatty.text.contains("503"));
    drop(again);
    let start = std::time::Instant::now();
    while live.monitor.events() > 3 && start.elapsed() < WAIT {
        std::thread::sleep(Duration::from_millis(10));
    }
    let mut s = TcpStream::connect(live.addr).unwrap();
    write!(
        s,
        "GET /api/events HTTP/1.1\r\nHost: 127.0.0.1:{}\r\n\r\nmore",
        live.addr.port()
    )
    .unwrap();
    s.set_read_timeout(Some(WAIT)).unwrap();
    let mut out = Vec::new();
    let _ = s.read_to_end(&mut out);
    let out = String::from_utf8_lossy(&out);
    assert!(out.starts_with("HTTP/1.1 400"), "{out}");
    drop(open);
    live.stop();
    std::fs::remove_dir_all(&dir).unwrap();
}
