//! `mbody linearize FILE [--set NAME=VALUE]... [--pin NAME]... [--format F] [--out FILE]`: the
//! linear model of a model file about its static equilibrium, with named rows and columns, as
//! JSON, a NumPy `.npz` archive or a MATLAB MAT-file.
//!
//! About the equilibrium `q0` (inputs `u0 = 0`), [`mbody::core::linearize`] gives
//! `M δq̈ + C δq̇ + K δq = B_u δu + B_ud δu̇`. The first-order form has the state
//! `x = [q; q̇]` (rows named by the coordinates, then `NAME_dot`), and
//!
//! ```text
//! ẋ = A x + B v,   y = C x + D v,
//! A = [[0, I], [−M⁻¹K, −M⁻¹C]],   B = [[0, 0], [M⁻¹B_u, M⁻¹B_ud]],   C = I,   D = 0
//! ```
//!
//! with the inputs `v = [u; u̇]` (columns named by the inputs, then `NAME_dot`) where the model
//! has a force on an input rate (`B_ud ≠ 0`, a damper on a road input, say), else `v = u` and
//! `B = [0; M⁻¹B_u]`. The outputs are the states (`C = I`, `D = 0`): pick rows of `C` for
//! other outputs.
//!
//! The JSON nests the first-order form under `state_space`, each matrix with its `rows` and
//! `columns`. The binary formats hold flat arrays (see [`arrays`]): the names once each
//! (`coordinates`, `inputs`, `ss_states`, `ss_inputs`, `ss_outputs`), the matrices `M`, `K`,
//! `C`, `B_u`, `B_ud` and `ss_A`, `ss_B`, `ss_C`, `ss_D` (JSON's `state_space.X` is `ss_X`),
//! the vectors `q0`, `u0` and the text `model`.

use crate::args::{Parsed, Usage, rest, set_pair, split_flag};
use crate::arrays::{Array, Arrays};
use crate::exit::{Code, Stdout, error_line};
use crate::report::{load, parameters, pins};
use crate::{mat, npz};
use mbody::core::{EquilibriumOptions, Linearization, Model, find_equilibrium};
use nalgebra::DMatrix;
use serde_json::{Value, json};
use std::fmt;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::str::FromStr;

/// The subcommand's line in `mbody --help`.
pub const SUMMARY: &str =
    "the linear model about the equilibrium: M, K, C, B and A, B, C, D (JSON, NumPy, MATLAB)";

const USAGE: &str = "mbody linearize FILE.mbd [--set NAME=VALUE]... [--pin NAME]... \
                     [--format json|npz|mat] [--out FILE]";

/// `mbody linearize --help`.
pub const HELP: &str = "\
Linearizes a model file about its static equilibrium (inputs at 0) and writes the matrices
with named rows and columns: M, K, C, B_u, B_ud of
M q'' + C q' + K q = B_u u + B_ud u', and the first-order A, B, C, D of
x' = A x + B v, y = C x + D v with the state x = [q; q'] (rows: the coordinates, then
NAME_dot), the inputs v = [u; u'] (u' only where the model has a force on an input rate,
B_ud != 0; columns: the inputs, then NAME_dot) and the outputs y = x (C = I, D = 0).
q0 and u0 are the equilibrium, all values SI.

formats:
  json  one object; each matrix is {\"rows\": [...], \"columns\": [...], \"values\": [[row], ...]},
        A, B, C, D under \"state_space\"
  npz   a NumPy archive (numpy.load(path), no pickle needed): float64 arrays M, K, C, B_u,
        B_ud, ss_A, ss_B, ss_C, ss_D, q0, u0; unicode arrays of names coordinates, inputs
        (rows and columns of M .. B_ud), ss_states, ss_inputs, ss_outputs (of ss_A .. ss_D);
        the text model. `npy` is the same format.
  mat   a MATLAB MAT-file, level 5 (load(path), scipy.io.loadmat): the same variables, double
        matrices and vectors (n x 1), names as n x 1 cell arrays of char rows, model a char row

usage: mbody linearize FILE.mbd [--set NAME=VALUE]... [--pin NAME]... [--format json|npz|mat]
                       [--out FILE]

options:
  --set NAME=VALUE  set a parameter, in SI units whatever unit the file writes it in
  --pin NAME        hold a coordinate at its reference value in the equilibrium search
                    (a rolling wheel's angle, which makes K singular), repeatable
  --format F        json, npz or mat (default: from the extension of --out, .npz, .npy or
                    .mat, else json); binary formats go to standard output only if it is not
                    a terminal
  --out FILE        write to FILE instead of standard output
  -h, --help        this text

exit codes:
  0  done
  1  the model has errors, or the equilibrium or the linearization failed
  2  the command line is wrong (an unknown option, format, parameter or coordinate, a value
     that is not a number, parameters that describe no physical model, a binary format to a
     terminal), or the file cannot be read";

/// An output format of `mbody linearize`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// One JSON object.
    Json,
    /// A NumPy `.npz` archive ([`npz`]).
    Npz,
    /// A MATLAB MAT-file, level 5 ([`mat`]).
    Mat,
}

/// A name that is not an output format.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnknownFormat(pub String);

impl fmt::Display for UnknownFormat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "no format `{}`: the formats are json, npz (or npy: NumPy) and mat (MATLAB)",
            self.0
        )
    }
}

impl std::error::Error for UnknownFormat {}

impl FromStr for Format {
    type Err = UnknownFormat;

    fn from_str(s: &str) -> Result<Format, UnknownFormat> {
        match s {
            "json" => Ok(Format::Json),
            "npz" | "npy" => Ok(Format::Npz),
            "mat" => Ok(Format::Mat),
            other => Err(UnknownFormat(other.to_string())),
        }
    }
}

impl Format {
    /// The format that the extension of `path` names, if any.
    fn of_path(path: &Path) -> Option<Format> {
        match path.extension()?.to_str()?.to_ascii_lowercase().as_str() {
            "json" => Some(Format::Json),
            "npz" | "npy" => Some(Format::Npz),
            "mat" => Some(Format::Mat),
            _ => None,
        }
    }
}

/// The options of one `mbody linearize`.
#[derive(Debug)]
pub struct Options {
    file: PathBuf,
    set: Vec<(String, f64)>,
    pin: Vec<String>,
    format: Format,
    out: Option<PathBuf>,
}

impl Options {
    /// Reads the arguments after `linearize`.
    pub fn parse(parser: &mut lexopt::Parser) -> Result<Parsed<Options>, Usage> {
        let wrong = |m: String| Usage::new("linearize", USAGE, m);
        let mut args = rest(parser, "linearize", USAGE)?.into_iter();
        let (mut file, mut set, mut pin, mut out) = (None, Vec::new(), Vec::new(), None);
        let mut format = None;
        while let Some(a) = args.next() {
            let (flag, inline) = split_flag(&a, &["--set"]);
            let mut value = |name: &str| {
                inline
                    .clone()
                    .or_else(|| args.next())
                    .ok_or_else(|| wrong(format!("{name} needs a value")))
            };
            match flag.as_str() {
                "-h" | "--help" => return Ok(Parsed::Help),
                "--set" => set.push(set_pair(&value("--set")?).map_err(wrong)?),
                "--pin" => pin.push(value("--pin")?),
                "--format" => {
                    let f = value("--format")?;
                    format = Some(f.parse::<Format>().map_err(|e| wrong(e.to_string()))?);
                }
                "--out" => out = Some(PathBuf::from(value("--out")?)),
                o if o.starts_with('-') => {
                    return Err(wrong(format!(
                        "unknown option `{o}`: the options are --set, --pin, --format, --out, \
                         --help"
                    )));
                }
                f if file.is_none() => file = Some(PathBuf::from(f)),
                _ => return Err(wrong("one model file at a time".into())),
            }
        }
        let file = file.ok_or_else(|| wrong("no model file given: name a `.mbd` file".into()))?;
        let format = format
            .or_else(|| out.as_deref().and_then(Format::of_path))
            .unwrap_or(Format::Json);
        if format != Format::Json && out.is_none() && std::io::stdout().is_terminal() {
            return Err(wrong(
                "a binary format is not written to a terminal: give --out FILE, or redirect \
                 standard output to a file"
                    .into(),
            ));
        }
        Ok(Parsed::Run(Options {
            file,
            set,
            pin,
            format,
            out,
        }))
    }
}

/// Linearizes the file's model and writes the JSON.
pub fn run(options: &Options, out: &mut Stdout) -> Code {
    let model = match load(&options.file, "linearize") {
        Ok(m) => m,
        Err(c) => return c,
    };
    let fail = |code: Code, m: String| {
        error_line(&format!("mbody linearize: {m}"));
        code
    };
    let p = match parameters(&model, &options.set) {
        Ok(p) => p,
        Err(e) => return fail(Code::Usage, e),
    };
    let info = model.info();
    if let Err(e) = pins(info, &options.pin) {
        return fail(Code::Usage, e);
    }
    let mut eq_options = EquilibriumOptions::default();
    for name in &options.pin {
        eq_options = eq_options.pin(name);
    }
    let lin = match find_equilibrium(&model, &p, &eq_options)
        .and_then(|eq| Linearization::at_equilibrium(&model, &p, &eq))
    {
        Ok(l) => l,
        Err(e) => return fail(Code::Failed, format!("{e}")),
    };
    let linear = match LinearModel::new(&info.name, &lin) {
        Ok(l) => l,
        Err(e) => return fail(Code::Failed, e),
    };
    let bytes = match options.format {
        Format::Json => Ok(format!("{}\n", linear.to_json()).into_bytes()),
        Format::Npz => npz::write(&linear.arrays()),
        Format::Mat => mat::write(
            &format!("the linear model of {} from mbody linearize", info.name),
            &linear.arrays(),
        ),
    };
    let bytes = match bytes {
        Ok(b) => b,
        Err(e) => return fail(Code::Failed, e),
    };
    match &options.out {
        None => out.emit_bytes(&bytes),
        Some(path) => match std::fs::write(path, bytes) {
            Ok(()) => Code::Ok,
            Err(e) => fail(
                Code::Failed,
                format!("cannot write `{}`: {e}", path.display()),
            ),
        },
    }
}

/// `{"rows", "columns", "values"}` of `a`.
fn matrix(a: &DMatrix<f64>, rows: &[String], columns: &[String]) -> Value {
    let values: Vec<Vec<f64>> = (0..a.nrows())
        .map(|i| (0..a.ncols()).map(|j| a[(i, j)]).collect())
        .collect();
    json!({ "rows": rows, "columns": columns, "values": values })
}

/// `NAME_dot` for each name.
fn rates(names: &[String]) -> Vec<String> {
    names.iter().map(|n| format!("{n}_dot")).collect()
}

/// The linear model with its names, as every format writes it (see the module docs).
#[derive(Debug, Clone)]
pub struct LinearModel {
    model: String,
    coordinates: Vec<String>,
    inputs: Vec<String>,
    q0: Vec<f64>,
    u0: Vec<f64>,
    mass: DMatrix<f64>,
    stiffness: DMatrix<f64>,
    damping: DMatrix<f64>,
    b_u: DMatrix<f64>,
    b_ud: DMatrix<f64>,
    /// The state `x = [q; q̇]`, which is also the output.
    states: Vec<String>,
    /// `v`: the inputs, and their rates where `B_ud ≠ 0`.
    ss_inputs: Vec<String>,
    a: DMatrix<f64>,
    b: DMatrix<f64>,
}

impl LinearModel {
    /// The linear model of `lin`, a linearization of the model called `model`.
    pub fn new(model: &str, lin: &Linearization) -> Result<LinearModel, String> {
        let ss = lin.state_space().map_err(|e| e.to_string())?;
        let (q, u) = (&lin.coordinates, &lin.inputs);
        let states: Vec<String> = q.iter().cloned().chain(rates(q)).collect();
        let with_rates = lin.b_ud.iter().any(|&v| v != 0.0);
        let (b, ss_inputs) = if with_rates {
            let mut b = DMatrix::zeros(ss.b.nrows(), 2 * u.len());
            b.columns_mut(0, u.len()).copy_from(&ss.b);
            b.columns_mut(u.len(), u.len()).copy_from(&ss.b_d);
            (b, u.iter().cloned().chain(rates(u)).collect::<Vec<_>>())
        } else {
            (ss.b, u.clone())
        };
        Ok(LinearModel {
            model: model.to_string(),
            coordinates: q.clone(),
            inputs: u.clone(),
            q0: lin.q0.clone(),
            u0: lin.u0.clone(),
            mass: lin.mass.clone(),
            stiffness: lin.stiffness.clone(),
            damping: lin.damping.clone(),
            b_u: lin.b_u.clone(),
            b_ud: lin.b_ud.clone(),
            states,
            ss_inputs,
            a: ss.a,
            b,
        })
    }

    /// `C = I`: the outputs are the states.
    fn c(&self) -> DMatrix<f64> {
        let n = self.states.len();
        DMatrix::identity(n, n)
    }

    /// `D = 0`.
    fn d(&self) -> DMatrix<f64> {
        DMatrix::zeros(self.states.len(), self.ss_inputs.len())
    }

    /// The linear model as one JSON object.
    pub fn to_json(&self) -> Value {
        let (q, u, x, v) = (
            &self.coordinates,
            &self.inputs,
            &self.states,
            &self.ss_inputs,
        );
        json!({
            "model": self.model,
            "coordinates": q,
            "inputs": u,
            "q0": self.q0,
            "u0": self.u0,
            "M": matrix(&self.mass, q, q),
            "K": matrix(&self.stiffness, q, q),
            "C": matrix(&self.damping, q, q),
            "B_u": matrix(&self.b_u, q, u),
            "B_ud": matrix(&self.b_ud, q, u),
            "state_space": {
                "states": x,
                "inputs": v,
                "outputs": x,
                "A": matrix(&self.a, x, x),
                "B": matrix(&self.b, x, v),
                "C": matrix(&self.c(), x, x),
                "D": matrix(&self.d(), x, v),
            },
        })
    }

    /// The linear model as the flat named arrays of the binary formats.
    pub fn arrays(&self) -> Arrays {
        vec![
            ("model", Array::Text(self.model.clone())),
            ("coordinates", Array::Names(self.coordinates.clone())),
            ("inputs", Array::Names(self.inputs.clone())),
            ("q0", Array::Vector(self.q0.clone())),
            ("u0", Array::Vector(self.u0.clone())),
            ("M", Array::Matrix(self.mass.clone())),
            ("K", Array::Matrix(self.stiffness.clone())),
            ("C", Array::Matrix(self.damping.clone())),
            ("B_u", Array::Matrix(self.b_u.clone())),
            ("B_ud", Array::Matrix(self.b_ud.clone())),
            ("ss_states", Array::Names(self.states.clone())),
            ("ss_inputs", Array::Names(self.ss_inputs.clone())),
            ("ss_outputs", Array::Names(self.states.clone())),
            ("ss_A", Array::Matrix(self.a.clone())),
            ("ss_B", Array::Matrix(self.b.clone())),
            ("ss_C", Array::Matrix(self.c())),
            ("ss_D", Array::Matrix(self.d())),
        ]
    }
}
