//! Headless Chromium driven over the DevTools protocol, for the page tests.
//!
//! [`Browser::start`] runs Debian's `chromium` (as root it needs `--no-sandbox`; the
//! background-networking flags keep it off the network) with a fresh profile directory and
//! `--remote-debugging-port=0`, reads the port from the profile's `DevToolsActivePort` file and
//! connects to the first page's WebSocket. The WebSocket client (RFC 6455: masked text frames
//! out, text and continuation frames in) and the base64 decoder of screenshots are the few
//! lines below, so the tests need no crate. Every wait is bounded; the browser process is killed
//! when the [`Browser`] is dropped.
//!
//! The page's errors are collected from the protocol's events while the test drives it
//! (`Runtime.exceptionThrown`: an uncaught exception or rejected promise; `Runtime.consoleAPICalled`
//! of type `error` or `assert`; `Log.entryAdded` of level `error`: a failed resource load, a
//! content-security-policy violation, ...); [`Browser::take_console_errors`] hands them over.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::{Value, json};

pub mod references;
pub mod shown;
pub mod tables;

/// How long Chromium may take to start, and a protocol reply to come.
const TIMEOUT: Duration = Duration::from_secs(60);

/// The Chromium process, killed when dropped (also when a test fails).
struct Process(Child);

impl Drop for Process {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// A running headless Chromium with one page.
pub struct Browser {
    socket: TcpStream,
    next_id: u64,
    errors: Vec<ConsoleError>,
    _process: Process,
}

/// One error the page reported on its console.
#[derive(Debug, Clone, PartialEq)]
pub struct ConsoleError {
    /// `exception` (uncaught), `console` (`console.error` or a failed `console.assert`) or the
    /// log entry's source (`network`, `security`, `javascript`, ...).
    pub source: String,
    /// The message, with the exception's description when there is one.
    pub text: String,
    /// The resource or script it concerns, when the browser names one.
    pub url: String,
}

/// The error an event reports, if it reports one.
fn console_error(event: &Value) -> Option<ConsoleError> {
    let p = &event["params"];
    let text = |v: &Value| v.as_str().unwrap_or_default().to_string();
    match event["method"].as_str()? {
        "Runtime.exceptionThrown" => {
            let d = &p["exceptionDetails"];
            Some(ConsoleError {
                source: "exception".into(),
                text: format!(
                    "{} {}",
                    text(&d["text"]),
                    text(&d["exception"]["description"])
                ),
                url: text(&d["url"]),
            })
        }
        "Runtime.consoleAPICalled" if matches!(p["type"].as_str(), Some("error" | "assert")) => {
            let args: Vec<String> = p["args"]
                .as_array()
                .into_iter()
                .flatten()
                .map(|a| match &a["value"] {
                    Value::Null => text(&a["description"]),
                    Value::String(s) => s.clone(),
                    v => v.to_string(),
                })
                .collect();
            Some(ConsoleError {
                source: "console".into(),
                text: args.join(" "),
                url: String::new(),
            })
        }
        "Log.entryAdded" if p["entry"]["level"] == "error" => Some(ConsoleError {
            source: text(&p["entry"]["source"]),
            text: text(&p["entry"]["text"]),
            url: text(&p["entry"]["url"]),
        }),
        _ => None,
    }
}

/// One HTTP GET to the DevTools endpoint, its body.
fn http_get(port: u16, path: &str) -> Result<String, String> {
    let mut s = TcpStream::connect(("127.0.0.1", port)).map_err(|e| e.to_string())?;
    s.set_read_timeout(Some(TIMEOUT))
        .map_err(|e| e.to_string())?;
    write!(
        s,
        "GET {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nConnection: close\r\n\r\n"
    )
    .map_err(|e| e.to_string())?;
    // DevTools keeps the connection open: read the head, then Content-Length bytes.
    let mut reader = BufReader::new(s);
    let mut length = 0;
    loop {
        let mut line = String::new();
        reader.read_line(&mut line).map_err(|e| e.to_string())?;
        if line == "\r\n" || line.is_empty() {
            break;
        }
        if let Some((name, value)) = line.split_once(':')
            && name.eq_ignore_ascii_case("content-length")
        {
            length = value
                .trim()
                .parse()
                .map_err(|_| format!("bad length `{line}`"))?;
        }
    }
    let mut body = vec![0u8; length];
    reader.read_exact(&mut body).map_err(|e| e.to_string())?;
    String::from_utf8(body).map_err(|e| e.to_string())
}

impl Browser {
    /// Starts Chromium with a window of `width x height` and a fresh profile under `dir`.
    pub fn start(dir: &Path, width: u32, height: u32) -> Browser {
        let exe = ["/usr/bin/chromium", "/usr/bin/chromium-browser"]
            .into_iter()
            .find(|p| Path::new(p).exists())
            .unwrap_or_else(|| {
                panic!(
                    "Chromium is not installed (no /usr/bin/chromium): the browser test needs \
                     Debian's `chromium` package; install it with `apt-get update && apt-get \
                     install -y chromium` (.ci/run does so on CI)"
                )
            });
        let profile = dir.join("chromium-profile");
        let _ = std::fs::remove_dir_all(&profile);
        std::fs::create_dir_all(&profile).expect("profile directory");
        let child = Command::new(exe)
            .args([
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--disable-quic",
                "--no-first-run",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                "--disable-extensions",
                "--disable-dev-shm-usage",
                "--remote-debugging-port=0",
                "--remote-allow-origins=*",
                &format!("--window-size={width},{height}"),
                &format!("--user-data-dir={}", profile.display()),
                "about:blank",
            ])
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap_or_else(|e| panic!("cannot start {exe}: {e}"));
        let mut process = Process(child);
        let start = Instant::now();
        let port: u16 = loop {
            if let Ok(text) = std::fs::read_to_string(profile.join("DevToolsActivePort"))
                && let Some(Ok(p)) = text.lines().next().map(str::parse)
            {
                break p;
            }
            if let Ok(Some(status)) = process.0.try_wait() {
                panic!("Chromium exited at start with {status}");
            }
            assert!(
                start.elapsed() < TIMEOUT,
                "Chromium did not open its DevTools port within {TIMEOUT:?}"
            );
            std::thread::sleep(Duration::from_millis(50));
        };
        let ws = loop {
            let list = http_get(port, "/json/list").unwrap_or_default();
            let pages: Vec<Value> = serde_json::from_str(&list).unwrap_or_default();
            if let Some(url) = pages
                .iter()
                .find(|p| p["type"] == "page")
                .and_then(|p| p["webSocketDebuggerUrl"].as_str())
            {
                break url.to_string();
            }
            assert!(start.elapsed() < TIMEOUT, "Chromium shows no page target");
            std::thread::sleep(Duration::from_millis(50));
        };
        let mut browser = Browser {
            socket: websocket(&ws),
            next_id: 0,
            errors: Vec::new(),
            _process: process,
        };
        browser.call("Runtime.enable", json!({}));
        browser.call("Log.enable", json!({}));
        browser
    }

    /// The errors the page reported since the last call (every event sent before this call's
    /// round trip is in).
    pub fn take_console_errors(&mut self) -> Vec<ConsoleError> {
        self.call("Runtime.evaluate", json!({ "expression": "0" }));
        std::mem::take(&mut self.errors)
    }

    /// Sends one protocol command and returns its `result` (panics on a protocol error).
    pub fn call(&mut self, method: &str, params: Value) -> Value {
        self.next_id += 1;
        let id = self.next_id;
        let message = json!({ "id": id, "method": method, "params": params }).to_string();
        send_text(&mut self.socket, &message);
        let start = Instant::now();
        loop {
            assert!(
                start.elapsed() < TIMEOUT,
                "no reply to {method} within {TIMEOUT:?}"
            );
            let text = read_message(&mut self.socket);
            let v: Value = serde_json::from_str(&text).expect("protocol messages are JSON");
            if v["id"] == id {
                if let Some(e) = v.get("error") {
                    panic!("{method} failed: {e}");
                }
                return v["result"].clone();
            }
            self.errors.extend(console_error(&v));
        }
    }

    /// Evaluates `expression` in the page (awaiting a promise) and returns its value.
    pub fn eval(&mut self, expression: &str) -> Value {
        let r = self.call(
            "Runtime.evaluate",
            json!({ "expression": expression, "returnByValue": true, "awaitPromise": true }),
        );
        if let Some(e) = r.get("exceptionDetails") {
            panic!("the page threw on `{expression}`: {e}");
        }
        r["result"]["value"].clone()
    }

    /// Polls `expression` until it is truthy; panics with `what` after `limit`.
    pub fn wait_for(&mut self, expression: &str, what: &str, limit: Duration) -> Value {
        let start = Instant::now();
        loop {
            let v = self.eval(expression);
            if !(v.is_null() || v == false || v == "" || v == 0) {
                return v;
            }
            assert!(
                start.elapsed() < limit,
                "timed out after {limit:?} waiting for {what}"
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    /// Opens `url` and waits until the document has loaded.
    pub fn open(&mut self, url: &str) {
        self.call("Page.navigate", json!({ "url": url }));
        self.wait_for(
            "document.readyState === 'complete' && location.href.startsWith('http')",
            "the page to load",
            TIMEOUT,
        );
    }

    /// A PNG screenshot of the whole page (not only the window), written to `path`.
    pub fn screenshot(&mut self, path: &Path) {
        let metrics = self.call("Page.getLayoutMetrics", json!({}));
        let size = &metrics["cssContentSize"];
        let clip = json!({
            "x": 0, "y": 0, "scale": 1,
            "width": size["width"].as_f64().unwrap_or(1400.0),
            "height": size["height"].as_f64().unwrap_or(2000.0).min(6000.0),
        });
        let r = self.call(
            "Page.captureScreenshot",
            json!({ "format": "png", "clip": clip, "captureBeyondViewport": true }),
        );
        let data = r["data"].as_str().expect("screenshot data");
        let png = base64_decode(data);
        assert_eq!(&png[1..4], b"PNG", "the screenshot is a PNG");
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).expect("screenshot directory");
        }
        std::fs::write(path, png).expect("screenshot written");
    }
}

/// Opens the WebSocket `ws://host:port/path` (the DevTools page endpoint).
fn websocket(url: &str) -> TcpStream {
    let rest = url.strip_prefix("ws://").expect("a ws:// URL");
    let (host, path) = rest.split_once('/').expect("a ws URL with a path");
    let mut s = TcpStream::connect(host).unwrap_or_else(|e| panic!("cannot connect {host}: {e}"));
    s.set_read_timeout(Some(TIMEOUT)).expect("timeout");
    write!(
        s,
        "GET /{path} HTTP/1.1\r\nHost: {host}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n\
         Sec-WebSocket-Key: bWJvZHktc2VydmUtdGVzdA==\r\nSec-WebSocket-Version: 13\r\n\r\n"
    )
    .expect("handshake sent");
    let mut reader = BufReader::new(s.try_clone().expect("socket clone"));
    let mut status = String::new();
    reader.read_line(&mut status).expect("handshake status");
    assert!(
        status.contains(" 101 "),
        "WebSocket handshake refused: {status}"
    );
    loop {
        let mut line = String::new();
        reader.read_line(&mut line).expect("handshake header");
        if line == "\r\n" || line.is_empty() {
            break;
        }
    }
    assert!(
        reader.buffer().is_empty(),
        "no frame is sent before the first command"
    );
    s
}

/// Sends one masked text frame.
fn send_text(s: &mut TcpStream, text: &str) {
    let payload = text.as_bytes();
    let mut frame = vec![0x81u8];
    match payload.len() {
        n if n < 126 => frame.push(0x80 | n as u8),
        n if n <= 0xffff => {
            frame.push(0x80 | 126);
            frame.extend_from_slice(&(n as u16).to_be_bytes());
        }
        n => {
            frame.push(0x80 | 127);
            frame.extend_from_slice(&(n as u64).to_be_bytes());
        }
    }
    let mask = [0x6d, 0x62, 0x6f, 0x64];
    frame.extend_from_slice(&mask);
    frame.extend(payload.iter().enumerate().map(|(i, b)| b ^ mask[i % 4]));
    s.write_all(&frame).expect("frame sent");
}

/// Reads one whole text message (joining continuation frames; answering pings).
fn read_message(s: &mut TcpStream) -> String {
    let mut message = Vec::new();
    loop {
        let mut head = [0u8; 2];
        s.read_exact(&mut head).expect("frame head");
        let (fin, opcode) = (head[0] & 0x80 != 0, head[0] & 0x0f);
        let len = match head[1] & 0x7f {
            126 => {
                let mut b = [0u8; 2];
                s.read_exact(&mut b).expect("length");
                u16::from_be_bytes(b) as usize
            }
            127 => {
                let mut b = [0u8; 8];
                s.read_exact(&mut b).expect("length");
                u64::from_be_bytes(b) as usize
            }
            n => n as usize,
        };
        let mut payload = vec![0u8; len];
        s.read_exact(&mut payload).expect("frame payload");
        match opcode {
            0 | 1 => {
                message.extend_from_slice(&payload);
                if fin {
                    return String::from_utf8(message).expect("text frames are UTF-8");
                }
            }
            8 => panic!("the browser closed the DevTools connection"),
            9 => {
                let mut pong = vec![0x8a, 0x80 | payload.len() as u8, 0, 0, 0, 0];
                pong.extend_from_slice(&payload);
                s.write_all(&pong).expect("pong sent");
            }
            _ => {}
        }
    }
}

/// Decodes standard base64 (the screenshot).
fn base64_decode(text: &str) -> Vec<u8> {
    let value = |c: u8| match c {
        b'A'..=b'Z' => Some(c - b'A'),
        b'a'..=b'z' => Some(c - b'a' + 26),
        b'0'..=b'9' => Some(c - b'0' + 52),
        b'+' => Some(62),
        b'/' => Some(63),
        _ => None,
    };
    let mut out = Vec::with_capacity(text.len() * 3 / 4);
    let (mut acc, mut bits) = (0u32, 0);
    for v in text.bytes().filter_map(value) {
        acc = (acc << 6) | v as u32;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    out
}
