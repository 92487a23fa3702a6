//! The explorer page's recomputation of the mud bike, as the page does it: a POST to
//! `/api/compute` with a changed parameter, answered by the page's study (equilibrium, modes,
//! damped modes, linear step responses, ride comfort, drawings), with the example's study
//! options.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};

use criterion::{Criterion, criterion_group, criterion_main};
use mbody::serve::ServeOptions;

#[path = "../examples/support/mudbike_study.rs"]
mod mudbike_study;
#[path = "../tests/serve_support/mod.rs"]
mod serve_support;

mbody::model!("models/mudbike.mbd");

fn post(addr: SocketAddr, body: &str) -> usize {
    let mut s = TcpStream::connect(addr).expect("connects");
    let request = format!(
        "POST /api/compute HTTP/1.1\r\nHost: {addr}\r\nContent-Type: application/json\r\n\
         Content-Length: {}\r\n\r\n{body}",
        body.len()
    );
    s.write_all(request.as_bytes()).expect("sent");
    let mut answer = Vec::new();
    s.read_to_end(&mut answer).expect("read");
    assert!(
        answer.starts_with(b"HTTP/1.1 200"),
        "{}",
        String::from_utf8_lossy(&answer)
    );
    answer.len()
}

fn page(c: &mut Criterion) {
    // The study the example serves.
    let study = mudbike_study::options();
    let server = serve_support::start(&MudBike, ServeOptions::new(study), None);
    let addr = server.addr;
    c.bench_function("mudbike page recomputation", |b| {
        b.iter(|| post(addr, r#"{"parameters": {"k_sus": "1.5e5"}}"#))
    });
    server.stop();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = page
}
criterion_main!(benches);
