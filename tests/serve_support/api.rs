//! The page's two requests as a test makes them: `GET /` (the page) and `POST /api/compute`
//! (the study at the posted parameters, as JSON), each on its own connection.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::time::Duration;

use serde_json::Value;

fn exchange(addr: SocketAddr, request: String) -> (u16, String) {
    let mut s = TcpStream::connect(addr).expect("connects");
    s.set_read_timeout(Some(Duration::from_secs(120)))
        .expect("timeout");
    s.write_all(request.as_bytes()).expect("request sent");
    let mut answer = String::new();
    s.read_to_string(&mut answer).expect("answer read");
    let (head, body) = answer.split_once("\r\n\r\n").expect("a head and a body");
    let status = head
        .split(' ')
        .nth(1)
        .and_then(|c| c.parse().ok())
        .expect("status");
    (status, body.to_string())
}

pub fn page(addr: SocketAddr) -> String {
    let (status, body) = exchange(addr, format!("GET / HTTP/1.1\r\nHost: {addr}\r\n\r\n"));
    assert_eq!(status, 200);
    body
}

pub fn compute(addr: SocketAddr, body: &str) -> Value {
    let (status, text) = exchange(
        addr,
        format!(
            "POST /api/compute HTTP/1.1\r\nHost: {addr}\r\nContent-Type: application/json\r\n\
             Content-Length: {}\r\n\r\n{body}",
            body.len()
        ),
    );
    assert_eq!(status, 200, "{text}");
    serde_json::from_str(&text).expect("JSON")
}
