//! A local web page to explore any model: parameters in, equilibrium, stability, modes (animated)
//! and step responses out.
//!
//! [`serve`] is the one line a model needs: it binds `127.0.0.1` (never another address) on
//! [`ServeOptions::port`], prints the address and serves until the process ends. The page
//! (`GET /`) is built from the model's metadata ([`ModelInfo`](mbody_core::ModelInfo)): a form
//! with every parameter (name, SI unit, doc, default), grouped by kind of quantity, and the step
//! case (height, speeds) when the model has inputs. Each change posts the form to
//! `POST /api/compute`, which runs the [`Study`] and answers with JSON: equilibrium, stability
//! verdict, modes with modal and exact damping ratios, one animated picture per mode (SVG with
//! SMIL animation, drawn from the drawing hints), the equilibrium picture and the step-response
//! plots (SVG), and the server time it took. Wrong values come back as `422` with a message per
//! field or per result; the page shows them there and keeps the last good results.
//!
//! Nothing here knows a particular model. Step responses are plotted when the study has step
//! histories; [`Server::with_steps`] gives the function that supplies them (without one the
//! page says they are not computed). [`serve`] gives the study's own,
//! [`page_hook`](crate::study::steps::page_hook): the exact linear responses and, as the study
//! options ask ([`StepOptions`](crate::study::StepOptions)), the enveloped step and the
//! nonlinear simulation, with the parts it could not compute listed under the plots. The
//! front and rear inputs are the model's inputs in declaration order, delayed by the wheelbase
//! between the study options' wheelbase points.
//!
//! **Safety.** Requests never touch files: the page, its script and style sheet are compiled in.
//! One request per connection, head and body size limits, read and write timeouts and a cap on
//! simultaneous connections ([`http`] and [`ServeOptions`]); a request whose `Host` is not a
//! loopback name is refused (against DNS rebinding). Malformed requests get a 4xx status with a
//! message. The model is evaluated on the thread that calls [`Server::run`] (so a model needs
//! neither `Send` nor `Sync`); connection threads only parse and write.
//!
//! The example command line `serve [--port N]` is [`main`].

mod animate;
mod api;
pub mod http;
mod page;

use std::io::Write;
use std::net::{Ipv4Addr, SocketAddr, TcpListener, TcpStream};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::Duration;

use mbody_core::Model;

use crate::study::{Study, StudyOptions};
use http::{HttpError, Request, Response};

/// The port [`serve`] uses unless told otherwise.
pub const DEFAULT_PORT: u16 = 8765;

/// Most connections served at once; more are answered with 503 at once.
pub const MAX_CONNECTIONS: usize = 16;

/// How the server runs.
#[derive(Debug, Clone, PartialEq)]
pub struct ServeOptions {
    /// TCP port on 127.0.0.1; 0 takes any free port ([`Server::local_addr`] tells which).
    pub port: u16,
    /// The default study: pinned coordinates, wheelbase points, step speeds and height (the form
    /// starts with these speeds and height).
    pub study: StudyOptions,
    /// Largest request body accepted, bytes.
    pub max_body: usize,
    /// Read and write timeout of a connection.
    pub timeout: Duration,
}

impl ServeOptions {
    /// The defaults ([`DEFAULT_PORT`], 64 KiB bodies, 10 s timeouts) for `study`.
    pub fn new(study: StudyOptions) -> Self {
        ServeOptions {
            port: DEFAULT_PORT,
            study,
            max_body: 64 * 1024,
            timeout: Duration::from_secs(10),
        }
    }
}

/// Why the server could not run.
#[derive(Debug)]
pub enum ServeError {
    /// The port could not be bound (in use, say).
    Bind {
        /// The address asked for.
        address: SocketAddr,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// Another I/O failure of the listening socket.
    Io(std::io::Error),
}

impl std::fmt::Display for ServeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ServeError::Bind { address, source } => write!(
                f,
                "cannot listen on {address}: {source} (choose another port with --port N)"
            ),
            ServeError::Io(e) => write!(f, "server socket failed: {e}"),
        }
    }
}

impl std::error::Error for ServeError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            ServeError::Bind { source, .. } => Some(source),
            ServeError::Io(e) => Some(e),
        }
    }
}

/// The function that fills in a study's step histories (see [`Study::set_step_histories`]) for
/// the parameters of a request; its error is shown at the step responses.
pub type StepResponses<M> = fn(&M, &<M as Model>::Params, &mut Study) -> Result<(), String>;

/// Stops a running [`Server`] from another thread.
#[derive(Debug, Clone)]
pub struct Stopper {
    flag: Arc<AtomicBool>,
    address: SocketAddr,
}

impl Stopper {
    /// Makes [`Server::run`] return after the requests in progress.
    pub fn stop(&self) {
        self.flag.store(true, Ordering::SeqCst);
        // Wake the accepting thread; if the server is gone already there is nothing to wake.
        let _ = TcpStream::connect_timeout(&self.address, Duration::from_secs(1));
    }
}

/// A bound server for one model.
pub struct Server<'m, M: Model> {
    model: &'m M,
    options: ServeOptions,
    listener: TcpListener,
    steps: Option<StepResponses<M>>,
    stop: Arc<AtomicBool>,
}

/// A compute request handed from a connection thread to the model thread.
struct Job {
    body: Vec<u8>,
    reply: mpsc::Sender<Response>,
}

/// What the connection threads share: the compiled-in files and the limits.
struct Shared {
    page: String,
    max_body: usize,
    timeout: Duration,
    port: u16,
}

impl<'m, M: Model> Server<'m, M> {
    /// Binds `127.0.0.1:options.port`.
    pub fn bind(model: &'m M, options: ServeOptions) -> Result<Self, ServeError> {
        let address = SocketAddr::from((Ipv4Addr::LOCALHOST, options.port));
        let listener =
            TcpListener::bind(address).map_err(|source| ServeError::Bind { address, source })?;
        Ok(Server {
            model,
            options,
            listener,
            steps: None,
            stop: Arc::new(AtomicBool::new(false)),
        })
    }

    /// This server with `steps` filling in the step histories of every computed study.
    pub fn with_steps(mut self, steps: StepResponses<M>) -> Self {
        self.steps = Some(steps);
        self
    }

    /// The bound address (the port chosen when [`ServeOptions::port`] is 0).
    pub fn local_addr(&self) -> Result<SocketAddr, ServeError> {
        self.listener.local_addr().map_err(ServeError::Io)
    }

    /// A handle that stops [`run`](Self::run).
    pub fn stopper(&self) -> Result<Stopper, ServeError> {
        Ok(Stopper {
            flag: self.stop.clone(),
            address: self.local_addr()?,
        })
    }

    /// Serves until a [`Stopper`] stops it. Connections are accepted and parsed on other
    /// threads; every analysis runs on this one.
    pub fn run(self) -> Result<(), ServeError> {
        let port = self.local_addr()?.port();
        let shared = Arc::new(Shared {
            page: page::render(self.model.info(), &self.options.study),
            max_body: self.options.max_body,
            timeout: self.options.timeout,
            port,
        });
        let (jobs, queue) = mpsc::channel::<Job>();
        let listener = self.listener;
        let stop = self.stop.clone();
        let acceptor = std::thread::spawn(move || accept_loop(&listener, &stop, &shared, &jobs));
        let api = api::Api::new(self.model, &self.options.study, self.steps);
        // Ends when the acceptor and every connection thread have dropped their senders.
        for job in queue {
            let _ = job.reply.send(api.compute(&job.body));
        }
        match acceptor.join() {
            Ok(result) => result,
            Err(_) => Err(ServeError::Io(std::io::Error::other(
                "the accepting thread panicked",
            ))),
        }
    }
}

/// Accepts connections until stopped, one thread per connection, at most [`MAX_CONNECTIONS`].
fn accept_loop(
    listener: &TcpListener,
    stop: &AtomicBool,
    shared: &Arc<Shared>,
    jobs: &mpsc::Sender<Job>,
) -> Result<(), ServeError> {
    let active = Arc::new(AtomicUsize::new(0));
    for stream in listener.incoming() {
        if stop.load(Ordering::SeqCst) {
            break;
        }
        let Ok(mut stream) = stream else {
            continue;
        };
        let _ = stream.set_read_timeout(Some(shared.timeout));
        let _ = stream.set_write_timeout(Some(shared.timeout));
        if active.load(Ordering::SeqCst) >= MAX_CONNECTIONS {
            let e = HttpError::new(503, "too many connections at once; try again");
            http::write_response(&mut stream, &Response::error(&e), false);
            continue;
        }
        active.fetch_add(1, Ordering::SeqCst);
        let (shared, jobs, count) = (shared.clone(), jobs.clone(), active.clone());
        let spawned = std::thread::Builder::new()
            .name("mbody-serve-connection".into())
            .spawn(move || {
                connection(&mut stream, &shared, &jobs);
                count.fetch_sub(1, Ordering::SeqCst);
            });
        if spawned.is_err() {
            active.fetch_sub(1, Ordering::SeqCst);
        }
    }
    Ok(())
}

/// `true` when the `Host` header names this machine's loopback interface (and this port, when
/// it names one).
fn loopback_host(host: &str, port: u16) -> bool {
    let (name, given) = match host.rfind(':') {
        Some(i) if !host[i..].contains(']') => (&host[..i], Some(&host[i + 1..])),
        _ => (host, None),
    };
    given.is_none_or(|p| p == port.to_string())
        && matches!(name, "127.0.0.1" | "localhost" | "[::1]")
}

/// Serves one connection.
fn connection(stream: &mut TcpStream, shared: &Shared, jobs: &mpsc::Sender<Job>) {
    let (response, head_only) = match http::read_request(stream, shared.max_body) {
        Ok(request) => (
            route(&request, shared, jobs).unwrap_or_else(|e| Response::error(&e)),
            request.method == "HEAD",
        ),
        Err(e) => (Response::error(&e), false),
    };
    http::write_response(stream, &response, head_only);
}

/// The answer to one request.
fn route(
    request: &Request,
    shared: &Shared,
    jobs: &mpsc::Sender<Job>,
) -> Result<Response, HttpError> {
    match request.header("host") {
        Some(host) if loopback_host(host, shared.port) => {}
        Some(host) => {
            return Err(HttpError::new(
                403,
                format!("this server answers only requests to 127.0.0.1, not to `{host}`"),
            ));
        }
        None => return Err(HttpError::new(400, "the Host header is missing")),
    }
    let get = matches!(request.method.as_str(), "GET" | "HEAD");
    let wrong_method = |allow: &'static str| {
        Err(HttpError::new(
            405,
            format!("{} is not allowed here; use {allow}", request.method),
        ))
    };
    match request.path.as_str() {
        "/" if get => Ok(
            Response::new(200, "text/html; charset=utf-8", shared.page.clone())
                .with_header("Content-Security-Policy", page::CSP),
        ),
        "/page.js" if get => Ok(Response::new(
            200,
            "text/javascript; charset=utf-8",
            page::SCRIPT,
        )),
        "/page.css" if get => Ok(Response::new(200, "text/css; charset=utf-8", page::STYLE)),
        "/favicon.ico" if get => Ok(Response::new(204, "text/plain", "")),
        "/" | "/page.js" | "/page.css" | "/favicon.ico" => wrong_method("GET"),
        "/api/compute" if request.method == "POST" => {
            let (reply, answer) = mpsc::channel();
            let job = Job {
                body: request.body.clone(),
                reply,
            };
            if jobs.send(job).is_err() {
                return Err(HttpError::new(503, "the server is stopping"));
            }
            answer
                .recv_timeout(Duration::from_secs(60))
                .map_err(|_| HttpError::new(503, "the computation did not finish in time"))
        }
        "/api/compute" => wrong_method("POST"),
        other => Err(HttpError::new(
            404,
            format!("nothing is at `{other}`; the page is at /"),
        )),
    }
}

/// Serves `model` on `127.0.0.1:options.port` until the process ends, after printing the
/// address to standard output: the one line a model needs for its page. The step responses
/// are the study's ([`page_hook`](crate::study::steps::page_hook)).
pub fn serve<M: Model>(model: &M, options: ServeOptions) -> Result<(), ServeError> {
    let server = Server::bind(model, options)?.with_steps(crate::study::steps::page_hook::<M>);
    println!(
        "serving {} at http://{}/ (Ctrl-C stops)",
        model.info().name,
        server.local_addr()?
    );
    server.run()
}

/// The usage text of the `serve` subcommand.
fn usage() -> String {
    format!(
        "usage: serve [--port N]\n\n\
         Serves a page to explore the model at http://127.0.0.1:N/ (only this machine can\n\
         reach it): parameters in; equilibrium, stability, modes (animated) and step\n\
         responses out.\n\n\
         --port N   TCP port (default {DEFAULT_PORT}; 0 takes any free port)\n\
         --help     print this text\n"
    )
}

/// The `serve [--port N]` subcommand of an example (arguments after `serve`): serves `model`
/// with the default `study`. Returns the exit code: 2 for a bad command line, 1 when the port
/// cannot be bound; it does not return while serving.
pub fn main<M: Model>(
    model: &M,
    study: &StudyOptions,
    args: &[String],
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> i32 {
    let mut options = ServeOptions::new(study.clone());
    let mut it = args.iter();
    while let Some(arg) = it.next() {
        let value = match arg.split_once('=') {
            Some(("--port", v)) => Some(v.to_string()),
            _ if arg == "--port" => it.next().cloned(),
            _ if arg == "--help" || arg == "-h" => {
                let _ = write!(out, "{}", usage());
                return 0;
            }
            _ => {
                let _ = writeln!(err, "error: unknown option `{arg}`\n\n{}", usage());
                return 2;
            }
        };
        match value.as_deref().map(str::parse::<u16>) {
            Some(Ok(port)) => options.port = port,
            _ => {
                let _ = writeln!(
                    err,
                    "error: --port needs a port number from 0 to 65535\n\n{}",
                    usage()
                );
                return 2;
            }
        }
    }
    match serve(model, options) {
        Ok(()) => 0,
        Err(e) => {
            let _ = writeln!(err, "error: {e}");
            1
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_loopback_hosts_pass() {
        for ok in [
            "127.0.0.1:8765",
            "localhost:8765",
            "localhost",
            "[::1]:8765",
        ] {
            assert!(loopback_host(ok, 8765), "{ok}");
        }
        for bad in ["evil.example:8765", "127.0.0.1:80", "127.0.0.2:8765", ""] {
            assert!(!loopback_host(bad, 8765), "{bad}");
        }
    }
}
