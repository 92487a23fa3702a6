//! Starting a model's page server for a test: on an ephemeral loopback port, in a thread.

use std::net::SocketAddr;
use std::time::Duration;

use mbody::core::derivatives::ParameterDerivatives;
use mbody::serve::{Compute, Monitor, ServeOptions, Server, Stopper};

/// A running server: its address, its load, its stopper and its thread.
pub struct Running {
    /// Where it listens.
    pub addr: SocketAddr,
    /// Its open connections and computations.
    pub monitor: Monitor,
    stopper: Stopper,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Running {
    /// Stops the server and waits for its thread, which ends after the connections in
    /// progress.
    pub fn stop(mut self) {
        self.stopper.stop();
        if let Some(t) = self.thread.take() {
            t.join().expect("the server thread ends without a panic");
        }
        assert_eq!(
            self.monitor.connections(),
            0,
            "connections open after the stop"
        );
    }
}

/// Serves `model` with `options` (its port replaced by 0) in a thread, each request's study
/// computed by `compute` in place of `study::run` when one is given.
pub fn start<M: ParameterDerivatives + Sync + 'static>(
    model: &'static M,
    mut options: ServeOptions,
    compute: Option<Compute<M>>,
) -> Running {
    options.port = 0;
    let (tx, rx) = std::sync::mpsc::channel();
    let thread = std::thread::spawn(move || {
        let mut server = Server::bind(model, options).expect("binds 127.0.0.1:0");
        if let Some(f) = compute {
            server = server.with_compute(f);
        }
        let addr = server.local_addr().expect("address");
        tx.send((addr, server.monitor(), server.stopper()))
            .expect("the test waits");
        server.run().expect("serves");
    });
    let (addr, monitor, stopper) = rx
        .recv_timeout(Duration::from_secs(30))
        .expect("the server starts");
    assert!(addr.ip().is_loopback(), "bound to loopback: {addr}");
    Running {
        addr,
        monitor,
        stopper,
        thread: Some(thread),
    }
}
