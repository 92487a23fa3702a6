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
//! SMIL animation, drawn from the drawing hints), the equilibrium picture, the step-response
//! plots (SVG), the parameter sensitivities (the study's rankings with their tables and tornado
//! charts, one shown at a time), and the server time it took. Wrong values come back as `422` with a message per
//! field or per result; the page shows them there and keeps the last good results.
//!
//! Nothing here knows a particular model, and nothing here computes physics: each request's
//! study is [`study::run`](crate::study::run) of the request's parameters and step case, and
//! the answer is a view of that one result. Its step responses are the exact linear responses
//! and, as the study options ask ([`StepOptions`](crate::study::StepOptions)), the enveloped
//! step, with the parts not computed listed under the plots; the nonlinear simulation only when
//! [`ServeOptions::nonlinear`] asks for it (otherwise the page says it is left out,
//! [`WITHOUT_NONLINEAR`]). The front and rear inputs are the model's inputs in declaration
//! order, delayed by the wheelbase between the study options' wheelbase points.
//! [`Server::with_compute`] replaces `study::run` by another function of the same signature:
//! the way to serve a study computed otherwise, and for tests a computation that panics or
//! waits, which the server must survive.
//!
//! **Safety.** Requests never touch files: the page, its script and style sheet are compiled in.
//! The server binds loopback only, and a request whose `Host` is not a loopback name is refused
//! (against DNS rebinding). One request per connection, with head and body size limits, one
//! deadline for the whole head and body and one for writing the answer, a cap on simultaneous
//! connections and one on computations waiting or running ([`http`] and [`ServeOptions`]).
//! Connections are tasks on one I/O thread, so dozens of slow clients hold up no one
//! (`transport.rs` says how). Malformed requests get a 4xx status with a message; too many at
//! once get 503 with a message. The model is evaluated on the thread that calls
//! [`Server::run`] (so a model needs neither `Send` nor `Sync`), one request after the other;
//! the I/O thread only parses and writes.
//!
//! **Following a model's files.** [`Server::live`] serves a model that a [`ModelSource`]
//! replaces while the server runs: a thread watches the source's files, the model thread loads
//! them again when they change, and the page hears of it on `GET /api/events` (server-sent
//! events) and reloads its form, keeping the values typed where the parameter still exists,
//! then recomputes; errors of the files are shown on the page with the last good results kept,
//! and cleared by a fixed edit ([`live`] says how). `mbody serve FILE.mbd` is this on the
//! evaluated model.
//!
//! The example command line `serve [--port N]` is [`main`].

mod animate;
mod api;
pub mod http;
mod live;
mod page;
mod transport;

pub use live::{Diagnostic, ModelSource};

use std::io::Write;
use std::net::{Ipv4Addr, SocketAddr, TcpListener};
use std::path::PathBuf;
use std::sync::mpsc;
use std::sync::{Arc, Mutex, RwLock};
use std::time::Duration;

use mbody_core::Model;
use mbody_core::derivatives::ParameterDerivatives;
use tokio::sync::{Notify, watch};

use crate::study::{Study, StudyError, StudyOptions};
use http::{HttpError, Request, Response};
use live::{Print, State, Watcher, fingerprints};
use transport::{Answer, Gauge, Limits, Work};

/// The port [`serve`] uses unless told otherwise.
pub const DEFAULT_PORT: u16 = 8765;

/// The default of [`ServeOptions::max_connections`].
pub const MAX_CONNECTIONS: usize = 256;

/// The default of [`ServeOptions::max_computations`].
pub const MAX_COMPUTATIONS: usize = 8;

/// The default of [`ServeOptions::max_events`].
pub const MAX_EVENTS: usize = 32;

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
    /// Deadline for the whole request, head and body together (a client that has not sent it
    /// all by then is answered 408), and separately for writing the answer.
    pub timeout: Duration,
    /// Most connections served at once; more are answered 503.
    pub max_connections: usize,
    /// Most computations waiting or running at once (they run one after the other); more are
    /// answered 503.
    pub max_computations: usize,
    /// Most event streams (`GET /api/events`) open at once, each also counted as a
    /// connection; more are answered 503.
    pub max_events: usize,
    /// Time between the heartbeat comments of an event stream.
    pub heartbeat: Duration,
    /// Time between two looks at a live server's files.
    pub poll: Duration,
    /// Simulate the nonlinear model on the page too (default `false`: it takes about as long
    /// as the rest of a recomputation; the page says it is left out, [`WITHOUT_NONLINEAR`]).
    pub nonlinear: bool,
}

/// Why the page leaves the nonlinear simulation out unless [`ServeOptions::nonlinear`] asks for
/// it.
pub const WITHOUT_NONLINEAR: &str = "left out on the page so that a recomputation stays within \
     100 ms (the command-line report has it)";

impl ServeOptions {
    /// The defaults ([`DEFAULT_PORT`], 64 KiB bodies, 10 s deadlines, [`MAX_CONNECTIONS`],
    /// [`MAX_COMPUTATIONS`], [`MAX_EVENTS`], a heartbeat every 15 s, files looked at every
    /// 100 ms, no nonlinear simulation) for `study`.
    pub fn new(study: StudyOptions) -> Self {
        ServeOptions {
            port: DEFAULT_PORT,
            study,
            max_body: 64 * 1024,
            timeout: Duration::from_secs(10),
            max_connections: MAX_CONNECTIONS,
            max_computations: MAX_COMPUTATIONS,
            max_events: MAX_EVENTS,
            heartbeat: Duration::from_secs(15),
            poll: Duration::from_millis(100),
            nonlinear: false,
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
    /// The first model of a live server's files could not be loaded: what is wrong with them.
    Model(Vec<Diagnostic>),
}

impl std::fmt::Display for ServeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ServeError::Bind { address, source } => write!(
                f,
                "cannot listen on {address}: {source} (choose another port with --port N)"
            ),
            ServeError::Io(e) => write!(f, "server socket failed: {e}"),
            ServeError::Model(diagnostics) => {
                let n = diagnostics.len();
                write!(
                    f,
                    "the model has {n} error{}",
                    if n == 1 { "" } else { "s" }
                )?;
                for d in diagnostics {
                    write!(f, "\n{}", d.rendered)?;
                }
                Ok(())
            }
        }
    }
}

impl std::error::Error for ServeError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            ServeError::Bind { source, .. } => Some(source),
            ServeError::Io(e) => Some(e),
            ServeError::Model(_) => None,
        }
    }
}

/// How a server computes the study of one request: [`study::run`](crate::study::run) unless
/// [`Server::with_compute`] says otherwise.
pub type Compute<M> = fn(&M, &<M as Model>::Params, &StudyOptions) -> Result<Study, StudyError>;

/// Stops a running [`Server`] from another thread.
#[derive(Debug, Clone)]
pub struct Stopper {
    signal: Arc<Notify>,
}

impl Stopper {
    /// Makes [`Server::run`] stop accepting and return after the requests in progress (at
    /// once when it has not started yet).
    pub fn stop(&self) {
        self.signal.notify_one();
    }
}

/// The load of a [`Server`], readable from another thread while it runs.
#[derive(Debug, Clone)]
pub struct Monitor {
    connections: Arc<Gauge>,
    computations: Arc<Gauge>,
    events: Arc<Gauge>,
}

impl Monitor {
    /// Connections being served now (not counting those answered 503 for being too many).
    pub fn connections(&self) -> usize {
        self.connections.get()
    }

    /// Computations waiting or running now.
    pub fn computations(&self) -> usize {
        self.computations.get()
    }

    /// Event streams open now.
    pub fn events(&self) -> usize {
        self.events.get()
    }
}

/// The model a server serves: borrowed for its life, or owned and replaced by its source.
enum Models<'m, M: Model> {
    Fixed(&'m M),
    Live {
        model: M,
        source: Box<dyn ModelSource<Model = M> + 'm>,
        /// The fingerprints of the source's files as they were when `model` was loaded.
        prints: Vec<Print>,
    },
}

impl<M: Model> Models<'_, M> {
    fn model(&self) -> &M {
        match self {
            Models::Fixed(m) => m,
            Models::Live { model, .. } => model,
        }
    }
}

/// A bound server for one model.
pub struct Server<'m, M: Model> {
    models: Models<'m, M>,
    options: ServeOptions,
    listener: TcpListener,
    compute: Compute<M>,
    stop: Arc<Notify>,
    monitor: Monitor,
}

/// What the routes need: the page of the current model and the port that `Host` must name.
struct Site {
    page: Arc<RwLock<String>>,
    port: u16,
}

impl<'m, M: ParameterDerivatives> Server<'m, M> {
    /// Binds `127.0.0.1:options.port` for `model`.
    pub fn bind(model: &'m M, options: ServeOptions) -> Result<Self, ServeError> {
        Self::with_models(Models::Fixed(model), options)
    }

    /// Loads the first model from `source` and binds `127.0.0.1:options.port` for it; the
    /// source replaces it whenever its files change (see the module docs). The files'
    /// fingerprints are taken before that first load, so an edit made at any time after this
    /// call begins is seen. A first load that fails is [`ServeError::Model`].
    pub fn live(
        mut source: impl ModelSource<Model = M> + 'm,
        options: ServeOptions,
    ) -> Result<Self, ServeError> {
        let before = source.files();
        let mut prints = fingerprints(&before);
        let model = source.load().map_err(ServeError::Model)?;
        let after = source.files();
        if after != before {
            prints = fingerprints(&after);
        }
        let source = Box::new(source);
        Self::with_models(
            Models::Live {
                model,
                source,
                prints,
            },
            options,
        )
    }

    fn with_models(models: Models<'m, M>, options: ServeOptions) -> Result<Self, ServeError> {
        let address = SocketAddr::from((Ipv4Addr::LOCALHOST, options.port));
        let listener =
            TcpListener::bind(address).map_err(|source| ServeError::Bind { address, source })?;
        Ok(Server {
            models,
            options,
            listener,
            compute: crate::study::run::<M>,
            stop: Arc::new(Notify::new()),
            monitor: Monitor {
                connections: Arc::default(),
                computations: Arc::default(),
                events: Arc::default(),
            },
        })
    }

    /// This server with `compute` in place of [`study::run`](crate::study::run) for every
    /// request's study (see the module docs). A panic in it is answered 500 and the server
    /// goes on; it runs on the thread of [`run`](Self::run), one request after the other.
    pub fn with_compute(mut self, compute: Compute<M>) -> Self {
        self.compute = compute;
        self
    }

    /// The model served now: a live server's first model until [`run`](Self::run).
    pub fn model(&self) -> &M {
        self.models.model()
    }

    /// The bound address (the port chosen when [`ServeOptions::port`] is 0).
    pub fn local_addr(&self) -> Result<SocketAddr, ServeError> {
        self.listener.local_addr().map_err(ServeError::Io)
    }

    /// A handle that stops [`run`](Self::run).
    pub fn stopper(&self) -> Stopper {
        Stopper {
            signal: self.stop.clone(),
        }
    }

    /// A handle that tells the load of the running server.
    pub fn monitor(&self) -> Monitor {
        self.monitor.clone()
    }

    /// Serves until a [`Stopper`] stops it. Connections are accepted, read and written on one
    /// other thread; every analysis and every reload of a live model runs on this one.
    pub fn run(self) -> Result<(), ServeError> {
        let Server {
            mut models,
            options,
            listener,
            compute,
            stop,
            monitor,
        } = self;
        let port = listener.local_addr().map_err(ServeError::Io)?.port();
        let page = Arc::new(RwLock::new(page::render(
            models.model().info(),
            &options.study,
            0,
        )));
        let site = Site {
            page: page.clone(),
            port,
        };
        let (publish, state) = watch::channel(State::default());
        let (jobs, queue) = mpsc::channel::<Work>();
        let context = transport::Context {
            limits: Limits {
                max_body: options.max_body,
                timeout: options.timeout,
                max_connections: options.max_connections,
                max_computations: options.max_computations,
                max_events: options.max_events,
                heartbeat: options.heartbeat,
            },
            route: move |request: &Request| route(request, &site),
            jobs: jobs.clone(),
            stop,
            connections: monitor.connections.clone(),
            computations: monitor.computations.clone(),
            events: monitor.events.clone(),
            state,
            closing: watch::channel(false).0,
        };
        let ended = jobs.clone();
        let io = std::thread::Builder::new()
            .name("mbody-serve-io".into())
            .spawn(move || {
                let result = transport::run(listener, context);
                let _ = ended.send(Work::Stopped);
                result
            })
            .map_err(ServeError::Io)?;
        let files: Arc<Mutex<Vec<PathBuf>>> = Arc::default();
        let watcher = match &models {
            Models::Fixed(_) => None,
            Models::Live { source, prints, .. } => {
                *files.lock().unwrap_or_else(|e| e.into_inner()) = source.files();
                Some(
                    Watcher::start(files.clone(), prints.clone(), options.poll, jobs)
                        .map_err(ServeError::Io)?,
                )
            }
        };
        let mut version = 0;
        for work in queue {
            match work {
                Work::Compute(job) => {
                    let api = api::Api::new(models.model(), &options, compute);
                    job.answer(|body| api.compute(body));
                }
                Work::Reload => {
                    let Models::Live { model, source, .. } = &mut models else {
                        continue;
                    };
                    let loaded =
                        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| source.load()))
                            .unwrap_or_else(|_| {
                                Err(vec![Diagnostic {
                                    file: String::new(),
                                    line: 0,
                                    column: 0,
                                    message: "loading the model failed unexpectedly".into(),
                                    rendered:
                                        "loading the model failed unexpectedly; the last good \
                                       model stays"
                                            .into(),
                                }])
                            });
                    *files.lock().unwrap_or_else(|e| e.into_inner()) = source.files();
                    match loaded {
                        Ok(new) => {
                            version += 1;
                            *model = new;
                            let html = page::render(model.info(), &options.study, version);
                            *page.write().unwrap_or_else(|e| e.into_inner()) = html;
                            publish.send_replace(State {
                                version,
                                diagnostics: Vec::new(),
                            });
                        }
                        Err(diagnostics) => {
                            publish.send_replace(State {
                                version,
                                diagnostics,
                            });
                        }
                    }
                }
                Work::Stopped => break,
            }
        }
        drop(watcher);
        match io.join() {
            Ok(result) => result,
            Err(_) => Err(ServeError::Io(std::io::Error::other(
                "the I/O thread panicked",
            ))),
        }
    }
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

/// The answer to one request.
fn route(request: &Request, site: &Site) -> Result<Answer, HttpError> {
    match request.header("host") {
        Some(host) if loopback_host(host, site.port) => {}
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
    let now = |response| Ok(Answer::Now(response));
    match request.path.as_str() {
        "/" if get => now(Response::new(
            200,
            "text/html; charset=utf-8",
            site.page.read().unwrap_or_else(|e| e.into_inner()).clone(),
        )
        .with_header("Content-Security-Policy", page::CSP)),
        "/page.js" if get => now(Response::new(
            200,
            "text/javascript; charset=utf-8",
            page::SCRIPT,
        )),
        "/page.css" if get => now(Response::new(200, "text/css; charset=utf-8", page::STYLE)),
        "/favicon.ico" if get => now(Response::new(204, "text/plain", "")),
        "/" | "/page.js" | "/page.css" | "/favicon.ico" => wrong_method("GET"),
        "/api/compute" if request.method == "POST" => Ok(Answer::Compute(request.body.clone())),
        "/api/compute" => wrong_method("POST"),
        "/api/events" if request.method == "GET" => Ok(Answer::Events),
        "/api/events" => wrong_method("GET"),
        other => Err(HttpError::new(
            404,
            format!("nothing is at `{other}`; the page is at /"),
        )),
    }
}

/// Serves `model` on `127.0.0.1:options.port` until the process ends, after printing the
/// address to standard output: the one line a model needs for its page.
pub fn serve<M: ParameterDerivatives>(model: &M, options: ServeOptions) -> Result<(), ServeError> {
    let server = Server::bind(model, options)?;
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
pub fn main<M: ParameterDerivatives>(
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
