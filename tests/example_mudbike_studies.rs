//! The mud bike example's design studies, `mudbike sweep …` and `mudbike sensitivity …`, called
//! as the example calls them ([`mbody::cli::studies`] on the generated model and the text of the
//! file it was compiled from), against the same commands on the model evaluated from
//! `models/mudbike.mbd`, which is what `mbody sweep` and `mbody sensitivity` run after loading
//! the file: the tables hold the same cases with the same numbers (the generated and the
//! evaluated model agree to rounding, so numbers are compared with a tolerance, not as text),
//! the JSON of the derivatives likewise. The example's shards merge into its one run, its
//! sidecar names the model by the SHA-256 of the model file (checked with `sha256sum` where it is
//! installed), and bad command lines end with exit 2 and a message that names the fault. The
//! joints' multipliers' derivatives `dλ/dp` that `sensitivity --json` prints for models with
//! closed loops are checked against central differences of the equilibrium's multipliers.

use mbody::cli;
use mbody::cli::args::{Form, Parsed};
use mbody::core::{EquilibriumOptions, Model, Parameters, find_equilibrium};
use mbody_compiler::EvaluatedModel;
use serde_json::Value;
use std::path::{Path, PathBuf};

mbody::model!("models/mudbike.mbd");

/// The text the example passes: the file `model!` compiled.
const MODEL_TEXT: &str = include_str!("../models/mudbike.mbd");

fn workspace_file(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(name)
}

/// A fresh directory for one test's files.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("example-mudbike-studies")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a scratch directory");
    dir
}

fn strings(args: &[&str]) -> Vec<String> {
    args.iter().map(|a| a.to_string()).collect()
}

/// The example's `sweep` with the arguments after it: (exit code, stdout, stderr).
fn example_sweep(args: &[&str]) -> (i32, String, String) {
    let mut full = vec!["sweep"];
    full.extend(args);
    example(&full)
}

/// The example's command line: (exit code, stdout, stderr).
fn example(args: &[&str]) -> (i32, String, String) {
    let (mut o, mut e) = (Vec::new(), Vec::new());
    let code = cli::studies(
        &MudBike,
        MODEL_TEXT,
        "mudbike",
        &strings(args),
        &mut o,
        &mut e,
    )
    .expect("a study command");
    (
        code,
        String::from_utf8(o).expect("UTF-8"),
        String::from_utf8(e).expect("UTF-8"),
    )
}

/// The model file evaluated, as `mbody` loads it.
fn evaluated(file: &str) -> (EvaluatedModel, String) {
    let path = workspace_file(file);
    let text = std::fs::read_to_string(&path).expect("the model file");
    let model = EvaluatedModel::compile_in(&text, path.parent().expect("its directory"))
        .expect("the model compiles");
    (model, text)
}

/// `mbody sweep models/mudbike.mbd ARGS` after its file is loaded: (exit code, stdout).
fn evaluated_sweep(args: &[&str]) -> (i32, String) {
    let (model, text) = evaluated("models/mudbike.mbd");
    let mut full = vec![workspace_file("models/mudbike.mbd").display().to_string()];
    full.extend(strings(args));
    let Ok(Parsed::Run(cli::sweep::Options::Run(run))) =
        cli::sweep::Options::parse(&full, Form::File)
    else {
        panic!("a run's command line: {full:?}");
    };
    let (mut o, mut e) = (Vec::new(), Vec::new());
    let code = cli::sweep::run_design(&model, text.as_bytes(), "mbody sweep", &run, &mut o, &mut e);
    assert!(e.is_empty() || code != 0, "{}", String::from_utf8_lossy(&e));
    (code, String::from_utf8(o).expect("UTF-8"))
}

/// `mbody sensitivity FILE ARGS` after its file is loaded: (exit code, stdout).
fn evaluated_sensitivity(file: &str, args: &[&str]) -> (i32, String) {
    let (model, _) = evaluated(file);
    let mut full = vec![workspace_file(file).display().to_string()];
    full.extend(strings(args));
    let Ok(Parsed::Run(options)) = cli::sensitivity::Options::parse(&full, Form::File) else {
        panic!("a run's command line: {full:?}");
    };
    let (mut o, mut e) = (Vec::new(), Vec::new());
    let code = cli::sensitivity::run(&model, "mbody sensitivity", &options, &mut o, &mut e);
    assert_eq!(code, 0, "{}", String::from_utf8_lossy(&e));
    (code, String::from_utf8(o).expect("UTF-8"))
}

/// The relative difference of two numbers on the scale `scale` (the largest magnitude of their
/// column or list), never below the numbers' own.
fn relative(a: f64, b: f64, scale: f64) -> f64 {
    (a - b).abs() / scale.max(a.abs()).max(b.abs()).max(f64::MIN_POSITIVE)
}

/// The table's rows as fields.
fn rows(csv: &str) -> Vec<Vec<String>> {
    csv.lines()
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

/// The largest relative difference between two tables with the same header and cases: the
/// case and factor columns and the errors must be equal as text, every other field as a number
/// to `tol` of its column's largest magnitude.
fn table_difference(a: &str, b: &str, factors: usize) -> f64 {
    let (a, b) = (rows(a), rows(b));
    assert_eq!(a[0], b[0], "the headers");
    assert_eq!(a.len(), b.len(), "the number of rows");
    assert!(a.len() > 1, "a table with cases");
    let columns = a[0].len();
    let mut worst = 0.0_f64;
    for c in 0..columns {
        if c <= factors + 1 {
            for (x, y) in a.iter().zip(&b) {
                assert_eq!(x[c], y[c], "column {}", a[0][c]);
            }
            continue;
        }
        let scale = a[1..]
            .iter()
            .filter_map(|r| r[c].parse::<f64>().ok())
            .fold(0.0_f64, |m, x| m.max(x.abs()));
        for (x, y) in a[1..].iter().zip(&b[1..]) {
            match (x[c].parse::<f64>(), y[c].parse::<f64>()) {
                (Ok(u), Ok(v)) => worst = worst.max(relative(u, v, scale)),
                _ => assert_eq!(x[c], y[c], "column {}", a[0][c]),
            }
        }
    }
    worst
}

/// The design of the comparisons: the suspension's stiffness and damping on a grid, every
/// modal result group, the front tire's rolling pinned.
const DESIGN: [&str; 8] = [
    "--vary",
    "k_sus=5e4:2e5:3",
    "--vary",
    "c_sus=2e3:8e3:2",
    "--results",
    "equilibrium,modes,damping,poles",
    "--pin",
    "th_tF",
];

#[test]
fn the_sweep_table_is_that_of_the_evaluated_model_file() {
    let (code, table, err) = example_sweep(&DESIGN);
    assert_eq!(code, 0, "{err}");
    let (code, theirs) = evaluated_sweep(&DESIGN);
    assert_eq!(code, 0);
    let worst = table_difference(&table, &theirs, 2);
    eprintln!("the sweep tables differ by {worst:e} relative at most");
    assert!(worst < 1e-10, "the tables differ by {worst:e} relative");
    let header = &rows(&table)[0];
    assert!(header.contains(&"q0_th_f [1]".to_string()), "{header:?}");
    assert!(header.contains(&"pole_1_zeta".to_string()), "{header:?}");
    assert_eq!(rows(&table).len(), 1 + 3 * 2);
    // Every case ran.
    assert!(rows(&table)[1..].iter().all(|r| r[3].is_empty()), "{table}");
}

#[test]
fn the_sweep_json_is_that_of_the_evaluated_model_file_and_the_tables() {
    let mut args = DESIGN.to_vec();
    args.push("--json");
    let (code, text, err) = example_sweep(&args);
    assert_eq!(code, 0, "{err}");
    let (code, theirs) = evaluated_sweep(&args);
    assert_eq!(code, 0);
    let (ours, theirs): (Value, Value) = (
        serde_json::from_str(&text).expect("JSON"),
        serde_json::from_str(&theirs).expect("JSON"),
    );
    assert_eq!(ours["sweep"], theirs["sweep"], "the descriptions");
    let worst = json_difference(&ours["cases"], &theirs["cases"], "cases");
    assert!(worst < 1e-10, "the cases differ by {worst:e} relative");
    // The JSON holds the table's numbers.
    let (_, table, _) = example_sweep(&DESIGN);
    let table = rows(&table);
    let cases = ours["cases"].as_array().expect("cases");
    assert_eq!(cases.len(), table.len() - 1);
    for (case, row) in cases.iter().zip(&table[1..]) {
        assert_eq!(
            case["case"].as_u64().map(|c| c.to_string()),
            Some(row[0].clone())
        );
        let hz: f64 = row[table[0]
            .iter()
            .position(|h| h == "mode_1_hz")
            .expect("a mode")]
        .parse()
        .expect("a number");
        assert_eq!(case["mode_1_hz"].as_f64(), Some(hz));
    }
}

/// The largest relative difference of the numbers of two JSON values of the same shape (each
/// array's numbers on the scale of the array's largest), asserting that everything but the
/// numbers is equal.
fn json_difference(a: &Value, b: &Value, at: &str) -> f64 {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().expect("f64"), y.as_f64().expect("f64"));
            relative(x, y, 0.0)
        }
        (Value::Array(x), Value::Array(y)) => {
            assert_eq!(x.len(), y.len(), "the length of {at}");
            let scale = x
                .iter()
                .filter_map(Value::as_f64)
                .fold(0.0_f64, |m, v| m.max(v.abs()));
            x.iter()
                .zip(y)
                .enumerate()
                .map(|(k, (u, v))| match (u.as_f64(), v.as_f64()) {
                    (Some(u), Some(v)) => relative(u, v, scale),
                    _ => json_difference(u, v, &format!("{at}[{k}]")),
                })
                .fold(0.0, f64::max)
        }
        (Value::Object(x), Value::Object(y)) => {
            let (kx, ky): (Vec<&String>, Vec<&String>) = (x.keys().collect(), y.keys().collect());
            assert_eq!(kx, ky, "the keys of {at}");
            x.iter()
                .map(|(k, u)| json_difference(u, &y[k], &format!("{at}.{k}")))
                .fold(0.0, f64::max)
        }
        _ => {
            assert_eq!(a, b, "{at}");
            0.0
        }
    }
}

#[test]
fn the_sensitivity_json_is_that_of_the_evaluated_model_file() {
    let args = ["--pin", "th_tF", "--json"];
    let mut example_args = vec!["sensitivity"];
    example_args.extend(args);
    let (code, text, err) = example(&example_args);
    assert_eq!(code, 0, "{err}");
    let (_, theirs) = evaluated_sensitivity("models/mudbike.mbd", &args);
    let (ours, theirs): (Value, Value) = (
        serde_json::from_str(&text).expect("JSON"),
        serde_json::from_str(&theirs).expect("JSON"),
    );
    let worst = json_difference(&ours, &theirs, "sensitivity");
    eprintln!("the derivatives differ by {worst:e} relative at most");
    assert!(worst < 1e-8, "the derivatives differ by {worst:e} relative");
    assert_eq!(
        ours["parameters"].as_array().map(Vec::len),
        Some(MudBike.info().params.len())
    );
    assert!(!ours["modes"].as_array().expect("modes").is_empty());
    // A tree model: no loop equations, so no multipliers.
    assert_eq!(ours["joint_multipliers"], Value::Array(Vec::new()));
    // The text names the same model and tables.
    let (code, text, _) = example(&["sensitivity", "--pin", "th_tF"]);
    assert_eq!(code, 0);
    assert!(text.starts_with("MudBike: exact derivatives"), "{text}");
    assert!(text.contains("equilibrium shift, d q0 / d p"), "{text}");
    assert!(!text.contains("joint multipliers"), "{text}");
}

#[test]
fn the_shards_merge_into_one_run_of_the_same_model() {
    let dir = scratch("shards");
    let path = |name: &str| dir.join(name).display().to_string();
    let design = ["sweep", "--vary", "k_sus=5e4:2e5:5", "--pin", "th_tF"];
    let whole = path("whole.csv");
    let mut args = design.to_vec();
    args.extend(["--out", &whole]);
    let (code, stdout, err) = example(&args);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.is_empty());
    assert!(
        err.contains("mudbike sweep: 5 cases (5 run now, 0 failed)"),
        "{err}"
    );
    let parts: Vec<String> = (0..2).map(|i| path(&format!("part{i}.csv"))).collect();
    for (i, part) in parts.iter().enumerate() {
        let shard = format!("{i}/2");
        let mut args = design.to_vec();
        args.extend(["--shard", &shard, "--out", part]);
        let (code, _, err) = example(&args);
        assert_eq!(code, 0, "{err}");
    }
    let merged = path("merged.csv");
    let (code, _, err) = example(&["sweep", "--merge", &parts[1], &parts[0], "--out", &merged]);
    assert_eq!(code, 0, "{err}");
    let read = |p: &str| std::fs::read_to_string(p).expect("a table");
    assert_eq!(read(&merged), read(&whole));
    // A resumed table that lost its last rows is the same file again.
    let text = read(&whole);
    let cut: String = text.lines().take(3).map(|l| format!("{l}\n")).collect();
    std::fs::write(&whole, &cut).expect("cut");
    let mut args = design.to_vec();
    args.extend(["--out", &whole, "--resume"]);
    let (code, _, err) = example(&args);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("5 cases (3 run now"), "{err}");
    assert_eq!(read(&whole), text);
    // The sidecar names the model file by its SHA-256, and equals the sidecar of the evaluated
    // model file's run of the same design: the two are tables of one model.
    let side: Value =
        serde_json::from_str(&read(&format!("{whole}.json"))).expect("the sidecar is JSON");
    let sha = side["model_sha256"].as_str().expect("a SHA-256");
    assert_eq!(sha.len(), 64);
    if let Ok(o) = std::process::Command::new("sha256sum")
        .arg(workspace_file("models/mudbike.mbd"))
        .output()
    {
        let printed = String::from_utf8_lossy(&o.stdout);
        assert_eq!(printed.split_whitespace().next(), Some(sha));
    }
    let (model, text) = evaluated("models/mudbike.mbd");
    let theirs = path("evaluated.csv");
    let mut full = vec![workspace_file("models/mudbike.mbd").display().to_string()];
    full.extend(strings(&design[1..]));
    full.extend(strings(&["--out", &theirs]));
    let Ok(Parsed::Run(cli::sweep::Options::Run(run))) =
        cli::sweep::Options::parse(&full, Form::File)
    else {
        panic!("a run");
    };
    let (mut o, mut e) = (Vec::new(), Vec::new());
    let code = cli::sweep::run_design(&model, text.as_bytes(), "mbody sweep", &run, &mut o, &mut e);
    assert_eq!(code, 0, "{}", String::from_utf8_lossy(&e));
    let their_side: Value =
        serde_json::from_str(&read(&format!("{theirs}.json"))).expect("the sidecar is JSON");
    assert_eq!(side, their_side);
}

#[test]
fn a_table_of_another_model_text_is_not_resumed() {
    let dir = scratch("other-text");
    let out = dir.join("t.csv").display().to_string();
    let args = [
        "sweep",
        "--vary",
        "k_sus=5e4:2e5:2",
        "--pin",
        "th_tF",
        "--out",
        &out,
    ];
    let (code, _, err) = example(&args);
    assert_eq!(code, 0, "{err}");
    let (mut o, mut e) = (Vec::new(), Vec::new());
    let mut resume = strings(&args);
    resume.push("--resume".into());
    let edited = format!("{MODEL_TEXT}\n// an edit\n");
    let code = cli::studies(&MudBike, &edited, "mudbike", &resume, &mut o, &mut e)
        .expect("a study command");
    let e = String::from_utf8_lossy(&e);
    assert_eq!(code, 2, "{e}");
    assert!(e.contains("another model text"), "{e}");
}

#[test]
fn help_names_the_example_and_no_model_file() {
    for command in ["sweep", "sensitivity"] {
        let (code, text, err) = example(&[command, "--help"]);
        assert_eq!(code, 0, "{err}");
        assert!(
            text.contains(&format!("usage: mudbike {command} ")),
            "{text}"
        );
        assert!(!text.contains("FILE.mbd"), "{text}");
    }
    assert!(
        cli::studies(
            &MudBike,
            MODEL_TEXT,
            "mudbike",
            &strings(&["--json"]),
            &mut Vec::new(),
            &mut Vec::new()
        )
        .is_none()
    );
}

#[test]
fn bad_command_lines_exit_2_with_what_is_wrong() {
    let cases: &[(&[&str], &str)] = &[
        (&["sweep"], "no factor given"),
        (
            &["sweep", "--vary", "nope=1:2"],
            "no parameter is named `nope`",
        ),
        (&["sweep", "--vary", "k_sus=3:1"], "LO < HI"),
        (&["sweep", "--vary", "k_sus=1:2:0"], "at least 1, got `0`"),
        (
            &["sweep", "models/mudbike.mbd", "--vary", "k_sus=1:2"],
            "takes no model file",
        ),
        (
            &["sweep", "--vary", "k_sus=1:2", "--shard", "2/2"],
            "0 <= I < N",
        ),
        (
            &["sweep", "--vary", "k_sus=1:2", "--pin", "zz"],
            "no coordinate is named `zz`",
        ),
        (&["sweep", "--vary", "k_sus=1:2", "--set", "zz=1"], "zz"),
        (
            &["sweep", "--vary", "k_sus=1:2", "--resume"],
            "--resume needs --out",
        ),
        (
            &[
                "sweep",
                "--vary",
                "k_sus=1:2",
                "--results",
                "comfort",
                "--comfort",
                "nowhere",
            ],
            "no point is named `nowhere`",
        ),
        (
            &["sweep", "--vary", "k_sus=1:2", "--frob"],
            "unknown option `--frob`",
        ),
        (&["sweep", "--merge"], "--merge needs the tables"),
        (&["sweep", "--merge", "none.csv"], "cannot read"),
        (&["sensitivity", "--frob"], "unknown option `--frob`"),
        (&["sensitivity", "--set", "m_f=-1"], "m_f"),
        (&["sensitivity", "--set", "zz=1"], "zz"),
        (
            &["sensitivity", "--pin", "zz"],
            "no coordinate is named `zz`",
        ),
        (&["sensitivity", "--json=yes"], "--json takes no value"),
        (&["sensitivity", "mudbike.mbd"], "takes no model file"),
    ];
    for (args, message) in cases {
        let (code, out, err) = example(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(message), "{args:?}: `{message}` not in {err}");
        assert!(
            err.contains(&format!("mudbike {}", args[0])),
            "{args:?}: {err}"
        );
        assert!(out.is_empty(), "{args:?}: {out}");
    }
    // A usage error shows the example's usage line and where its help is.
    let (_, _, err) = example(&["sweep", "--frob"]);
    assert!(err.contains("usage: mudbike sweep --vary"), "{err}");
    assert!(err.contains("`mudbike sweep --help`"), "{err}");
}

/// `p_k dλ/dp_k` of `sensitivity --json` on a model file with closed loops against central
/// differences of the equilibrium's multipliers at `p_k ± h`, `h = 1e-5 |p_k|` (truncation
/// `O(h²) ≈ 1e-10` relative, rounding `ε / 1e-5 ≈ 1e-11`), to `1e-6` of the largest over the
/// parameters with the stiffness scale as the floor of joints that carry no load. Returns how
/// many parameters move a joint's load.
fn multipliers_against_differences(file: &str, pins: &[&str]) -> usize {
    let mut args = vec!["--json"];
    for p in pins {
        args.extend(["--pin", p]);
    }
    let (_, text) = evaluated_sensitivity(file, &args);
    let json: Value = serde_json::from_str(&text).expect("JSON");
    let rows = json["joint_multipliers"].as_array().expect("multipliers");
    let (model, _) = evaluated(file);
    let info = model.info();
    assert_eq!(
        rows.len(),
        info.equation_count(),
        "one row per loop equation"
    );
    let mut options = EquilibriumOptions::default();
    for p in pins {
        options = options.pin(p);
    }
    let p = model.params();
    let base = find_equilibrium(&model, &p, &options).expect("equilibrium");
    for (row, lambda) in rows.iter().zip(&base.lambda) {
        let printed = row["lambda"].as_f64().expect("λ");
        assert!(relative(printed, *lambda, 0.0) < 1e-12, "{row}: λ {lambda}");
    }
    let largest = base.lambda.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
    let (mut exact, mut fd) = (Vec::new(), Vec::new());
    let mut moving = 0;
    for (k, s) in info.params.iter().enumerate() {
        let v = p.get(&s.name).expect("a parameter");
        let (h, scale) = if v == 0.0 {
            (1e-5, 1.0)
        } else {
            (1e-5 * v.abs(), v)
        };
        let lambda = |x: f64| {
            let mut q = p.clone();
            q.set(&s.name, x).expect("settable");
            find_equilibrium(&model, &q, &options)
                .expect("equilibrium")
                .lambda
        };
        let (a, b) = (lambda(v + h), lambda(v - h));
        let column: Vec<f64> = rows
            .iter()
            .map(|r| scale * r["d_lambda"][k].as_f64().expect("dλ/dp"))
            .collect();
        if column.iter().any(|d| d.abs() > 1e-9 * largest) {
            moving += 1;
        }
        exact.push(column);
        fd.push(
            a.iter()
                .zip(&b)
                .map(|(x, y)| scale * (x - y) / (2.0 * h))
                .collect::<Vec<f64>>(),
        );
    }
    let top = exact.iter().flatten().fold(0.0_f64, |a, x| a.max(x.abs()));
    let floor = top.max(largest);
    for (k, (e, f)) in exact.iter().zip(&fd).enumerate() {
        for (r, (x, y)) in e.iter().zip(f).enumerate() {
            assert!(
                (x - y).abs() <= 1e-6 * floor,
                "{file}: dλ_{r}/d{}: exact {x:e}, central difference {y:e} (scale {floor:e})",
                info.params[k].name
            );
        }
    }
    // The text prints the same rows.
    let (_, text) = evaluated_sensitivity(file, &args[1..]);
    assert!(
        text.contains("joint multipliers' shift, d lambda / d p"),
        "{text}"
    );
    for row in rows {
        assert!(
            text.contains(row["label"].as_str().expect("a label")),
            "{text}"
        );
    }
    moving
}

#[test]
fn four_bar_joint_multipliers_against_central_differences() {
    assert!(multipliers_against_differences("models/four_bar.mbd", &[]) >= 4);
}

#[test]
fn horst_link_joint_multipliers_against_central_differences() {
    assert!(multipliers_against_differences("models/horst_link.mbd", &["th_tF"]) >= 10);
}

#[cfg(not(feature = "parquet"))]
#[test]
fn without_the_parquet_feature_parquet_is_refused_with_the_advice() {
    let (code, out, err) = example_sweep(&["--vary", "k_sus=5e4:2e5:2", "--parquet", "t.parquet"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--features parquet"), "{err}");
    assert!(out.is_empty());
}

/// With the facade's feature `parquet`: the example's Parquet file, read back with the parquet
/// crate's own reader, holds the numbers of its JSON.
#[cfg(feature = "parquet")]
#[test]
fn the_parquet_file_holds_the_cases_of_the_json() {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    use parquet::record::Field;
    let dir = scratch("parquet");
    let file = dir.join("t.parquet").display().to_string();
    let mut args = DESIGN.to_vec();
    args.extend(["--parquet", &file, "--json"]);
    let (code, text, err) = example_sweep(&args);
    assert_eq!(code, 0, "{err}");
    let json: Value = serde_json::from_str(&text).expect("JSON");
    let cases = json["cases"].as_array().expect("cases");
    let reader = SerializedFileReader::new(std::fs::File::open(&file).expect("the file"))
        .expect("a Parquet file");
    let rows: Vec<_> = reader
        .get_row_iter(None)
        .expect("rows")
        .map(|r| r.expect("a row"))
        .collect();
    assert_eq!(rows.len(), cases.len());
    for (row, case) in rows.iter().zip(cases) {
        for (name, field) in row.get_column_iter() {
            let want = &case[name];
            match field {
                Field::Long(i) => assert_eq!(want.as_i64(), Some(*i), "{name}"),
                Field::Double(x) => assert_eq!(want.as_f64(), Some(*x), "{name}"),
                Field::Null => assert!(want.is_null(), "{name}: {want}"),
                other => panic!("{name}: an unexpected field {other:?}"),
            }
        }
    }
}

/// Standard output whose reader has gone (`… | head`): every write is `EPIPE`.
struct ClosedPipe;

impl std::io::Write for ClosedPipe {
    fn write(&mut self, _: &[u8]) -> std::io::Result<usize> {
        Err(std::io::ErrorKind::BrokenPipe.into())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Err(std::io::ErrorKind::BrokenPipe.into())
    }
}

#[test]
fn a_closed_pipe_ends_the_output_not_the_run() {
    for args in [
        &["sweep", "--vary", "k_sus=5e4:2e5:3", "--pin", "th_tF"][..],
        &["sensitivity", "--pin", "th_tF"],
        &["sweep", "--help"],
    ] {
        let mut e = Vec::new();
        let code = cli::studies(
            &MudBike,
            MODEL_TEXT,
            "mudbike",
            &strings(args),
            &mut ClosedPipe,
            &mut e,
        )
        .expect("a study command");
        assert_eq!(code, 0, "{args:?}: {}", String::from_utf8_lossy(&e));
        assert!(e.is_empty(), "{args:?}: {}", String::from_utf8_lossy(&e));
    }
}
