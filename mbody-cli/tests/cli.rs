//! The `mbody` binary run as a user runs it: every model of `models/` checks clean, a broken model
//! gives the compiler's own rendering of its errors (computed here through the compiler library,
//! a route independent of the binary's output), JSON lines point at the offending text, the
//! generated code parses as Rust, and every bad command line or input file ends with a message
//! and the documented exit code, never a panic.

use mbody_compiler::{Diagnostic, EvaluatedModel, MAX_ERRORS};
use mbody_core::Model;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_mbody");

fn mbody(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(workspace())
        .output()
        .expect("the mbody binary runs")
}

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the workspace")
        .to_path_buf()
}

fn models() -> Vec<PathBuf> {
    let mut m: Vec<PathBuf> = std::fs::read_dir(workspace().join("models"))
        .expect("models/")
        .map(|e| e.expect("an entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "mbd"))
        .collect();
    m.sort();
    assert!(m.len() >= 10, "the zoo: {m:?}");
    m
}

/// A fresh directory for one test's files.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("mbody-cli")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a scratch directory");
    dir
}

fn stdout(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).expect("UTF-8 output")
}

fn stderr(o: &Output) -> String {
    String::from_utf8(o.stderr.clone()).expect("UTF-8 output")
}

/// The run ended with `code` and without a panic.
fn assert_code(o: &Output, code: i32) {
    assert_eq!(
        o.status.code(),
        Some(code),
        "stdout:\n{}\nstderr:\n{}",
        stdout(o),
        stderr(o)
    );
    assert!(!stderr(o).contains("panicked"), "{}", stderr(o));
}

/// The errors of a model text, straight from the compiler library.
fn compiler_errors(text: &str) -> Vec<Diagnostic> {
    match mbody_compiler::parse(text).and_then(|s| mbody_compiler::check(text, &s)) {
        Ok(_) => Vec::new(),
        Err(e) => e,
    }
}

/// The mud bike with its first `kg` unit (the rim mass) replaced by `furlong`.
fn broken_mudbike(dir: &Path) -> (PathBuf, String) {
    let text = std::fs::read_to_string(workspace().join("models/mudbike.mbd")).expect("mudbike");
    let broken = text.replacen("2.1    kg", "2.1    furlong", 1);
    assert_ne!(broken, text);
    let path = dir.join("mudbike.mbd");
    std::fs::write(&path, &broken).expect("written");
    (path, broken)
}

#[test]
fn every_model_checks_clean_with_its_name_and_degrees_of_freedom() {
    for path in models() {
        let text = std::fs::read_to_string(&path).expect("a model");
        let model = EvaluatedModel::compile(&text).expect("a valid model");
        let rel = format!("models/{}", path.file_name().unwrap().to_string_lossy());
        let o = mbody(&["check", &rel]);
        assert_code(&o, 0);
        let info = model.info();
        // The zoo's loops are independent: every loop equation takes one degree of freedom.
        let n = info.coordinates.len() - info.equation_count();
        let line = stdout(&o);
        assert!(line.starts_with(&format!("{rel}: ok, model {}, {n} degree", info.name)));
        let names: Vec<&str> = info.coordinates.iter().map(|v| v.name.as_str()).collect();
        assert!(line.contains(&names.join(", ")), "{line}");
        assert_eq!(line.lines().count(), 1, "{line}");
        assert_eq!(stderr(&o), "");
    }
}

#[test]
fn several_files_are_checked_together() {
    let args: Vec<String> = models()
        .iter()
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = mbody(&[&["check"], args.as_slice()].concat());
    assert_code(&o, 0);
    assert_eq!(stdout(&o).lines().count(), args.len());
}

#[test]
fn a_broken_model_gives_the_compilers_rendering_and_exit_1() {
    let dir = scratch("broken");
    let (path, text) = broken_mudbike(&dir);
    let file = path.to_string_lossy();
    let errors = compiler_errors(&text);
    assert!(!errors.is_empty());
    let o = mbody(&["check", &file]);
    assert_code(&o, 1);
    assert_eq!(stdout(&o), "");
    let mut expected = String::new();
    for d in &errors {
        expected += &format!("error: {}\n\n", d.render(&file, &text));
    }
    let n = errors.len();
    expected += &format!(
        "error: `{file}` is not a valid model: {n} error{}\n",
        if n == 1 { "" } else { "s" }
    );
    assert_eq!(stderr(&o), expected);
    // The first error as one would write it by hand: file, line, column, the line, the caret.
    let first = format!(
        "error: {file}:15:25: unknown unit `furlong`\n   |\n15 | param m_wheel  = 2.1    furlong       \"rim mass\"\n   |                         ^^^^^^^\n   = hint: "
    );
    assert!(stderr(&o).starts_with(&first), "{}", stderr(&o));
}

#[test]
fn past_the_builds_limit_the_rest_of_the_errors_is_counted() {
    let dir = scratch("many");
    let mut text = String::from("model M \"m\"\n");
    for i in 0..MAX_ERRORS + 7 {
        text += &format!("param a{i} = 1 furlong\n");
    }
    let path = dir.join("many.mbd");
    std::fs::write(&path, &text).expect("written");
    let file = path.to_string_lossy();
    let errors = compiler_errors(&text);
    assert!(errors.len() > MAX_ERRORS);
    let o = mbody(&["check", &file]);
    assert_code(&o, 1);
    let err = stderr(&o);
    // The errors shown, and the line that counts the rest.
    assert_eq!(
        err.matches(&format!("error: {file}:")).count(),
        MAX_ERRORS + 1
    );
    for d in &errors[..MAX_ERRORS] {
        assert!(err.contains(&d.render(&file, &text)));
    }
    assert!(err.contains(&format!(
        "error: {file}: and {} more errors\n",
        errors.len() - MAX_ERRORS
    )));
    // JSON carries every error.
    let o = mbody(&["check", "--message-format", "json", &file]);
    assert_code(&o, 1);
    assert_eq!(stdout(&o).lines().count(), errors.len());
}

/// The text from (line, column) to (end_line, end_column), 1-based, columns in characters.
fn slice(text: &str, line: usize, column: usize, end_line: usize, end_column: usize) -> String {
    let offset = |l: usize, c: usize| -> usize {
        let start: usize = text.split_inclusive('\n').take(l - 1).map(str::len).sum();
        let rest = &text[start..];
        start
            + rest
                .char_indices()
                .nth(c - 1)
                .map_or(rest.len(), |(i, _)| i)
    };
    text[offset(line, column)..offset(end_line, end_column)].to_string()
}

#[test]
fn json_lines_parse_and_point_at_the_offending_text() {
    let dir = scratch("json");
    let (path, text) = broken_mudbike(&dir);
    // A line with characters of two bytes before the error: columns count characters.
    let unicode = "model M \"größe\"\nparam k = 1 kg \"Größe\" furlong\n";
    let upath = dir.join("unicode.mbd");
    std::fs::write(&upath, unicode).expect("written");
    for (path, text, offending) in [
        (&path, &text, "furlong"),
        (&upath, &unicode.to_string(), "furlong"),
    ] {
        let file = path.to_string_lossy();
        let errors = compiler_errors(text);
        let o = mbody(&["check", "--message-format=json", &file]);
        assert_code(&o, 1);
        let lines: Vec<serde_json::Value> = stdout(&o)
            .lines()
            .map(|l| serde_json::from_str(l).expect("one JSON object per line"))
            .collect();
        assert_eq!(lines.len(), errors.len());
        for (v, d) in lines.iter().zip(&errors) {
            let n = |k: &str| v[k].as_u64().unwrap_or_else(|| panic!("{k} in {v}")) as usize;
            assert_eq!(v["file"], file.as_ref());
            assert_eq!(v["severity"], "error");
            assert_eq!(v["message"], d.message.as_str());
            let hints: Vec<&str> = v["hints"]
                .as_array()
                .expect("hints")
                .iter()
                .map(|h| h.as_str().expect("a hint"))
                .collect();
            assert_eq!(hints, d.hint.iter().map(String::as_str).collect::<Vec<_>>());
            assert_eq!(v["rendered"], d.render(&file, text).as_str());
            let at = slice(text, n("line"), n("column"), n("end_line"), n("end_column"));
            assert_eq!(at, text[d.span.start..d.span.end], "{v}");
        }
        let first = &lines[0];
        let at = slice(
            text,
            first["line"].as_u64().unwrap() as usize,
            first["column"].as_u64().unwrap() as usize,
            first["end_line"].as_u64().unwrap() as usize,
            first["end_column"].as_u64().unwrap() as usize,
        );
        assert_eq!(at, offending);
    }
    let o = mbody(&["check", "--message-format", "json", "models/pendulum.mbd"]);
    assert_code(&o, 0);
    assert_eq!(stdout(&o), "", "a valid model writes no JSON");
}

/// The items of `mbody codegen`'s output, and the name of the type that implements `Model`.
fn impls_model(code: &str) -> Vec<String> {
    let file: syn::File = syn::parse_str(code).expect("the output parses as Rust");
    file.items
        .iter()
        .filter_map(|item| match item {
            syn::Item::Impl(i) => {
                let (path, _) = i.trait_.as_ref()?;
                let segments: Vec<String> =
                    path.segments.iter().map(|s| s.ident.to_string()).collect();
                (segments == ["mbody", "core", "Model"]).then_some(())?;
                match &*i.self_ty {
                    syn::Type::Path(t) => Some(t.path.segments.last()?.ident.to_string()),
                    _ => None,
                }
            }
            _ => None,
        })
        .collect()
}

#[test]
fn codegen_writes_rust_that_parses_and_implements_the_model_trait() {
    let dir = scratch("codegen");
    for path in models() {
        let text = std::fs::read_to_string(&path).expect("a model");
        let name = EvaluatedModel::compile(&text)
            .expect("valid")
            .info()
            .name
            .clone();
        let file = path.to_string_lossy();
        let o = mbody(&["codegen", &file]);
        assert_code(&o, 0);
        let code = stdout(&o);
        assert_eq!(impls_model(&code), [name.as_str()], "{file}");
        // Formatted: no line of the output is one long line of tokens (string literals, such
        // as an energy term's formula, and doc comments are as long as their text).
        let outside_strings = |l: &str| l.split('"').step_by(2).map(str::len).sum::<usize>();
        assert!(
            code.lines()
                .all(|l| outside_strings(l) < 200 || l.trim_start().starts_with("///"))
        );
        let out = dir.join(format!("{name}.rs"));
        let o = mbody(&["codegen", "--out", &out.to_string_lossy(), &file]);
        assert_code(&o, 0);
        assert_eq!(stdout(&o), "");
        assert_eq!(std::fs::read_to_string(&out).expect("written"), code);
    }
}

#[test]
fn codegen_of_a_broken_model_shows_its_errors() {
    let dir = scratch("codegen-broken");
    let (path, text) = broken_mudbike(&dir);
    let file = path.to_string_lossy();
    let o = mbody(&["codegen", &file]);
    assert_code(&o, 1);
    assert_eq!(stdout(&o), "");
    let first = &compiler_errors(&text)[0];
    assert!(stderr(&o).starts_with(&format!("error: {}\n\n", first.render(&file, &text))));
}

#[test]
fn help_lists_the_subcommands_and_the_exit_codes() {
    let o = mbody(&["--help"]);
    assert_code(&o, 0);
    let help = stdout(&o);
    let listed: Vec<&str> = help
        .split("subcommands:\n")
        .nth(1)
        .expect("a subcommand list")
        .lines()
        .take_while(|l| !l.is_empty())
        .map(|l| l.split_whitespace().next().expect("a name"))
        .collect();
    assert_eq!(
        listed,
        [
            "check",
            "codegen",
            "report",
            "info",
            "linearize",
            "sweep",
            "plot",
            "sensitivity",
            "optimize",
            "serve",
            "help"
        ]
    );
    for code in ["0  ", "1  ", "2  "] {
        assert!(help.contains(&format!("\n  {code}")), "{help}");
    }
    assert_eq!(stdout(&mbody(&["-h"])), help);
    assert_eq!(stdout(&mbody(&["help"])), help);
    for sub in [
        "check",
        "codegen",
        "sweep",
        "plot",
        "sensitivity",
        "optimize",
        "serve",
    ] {
        let o = mbody(&[sub, "--help"]);
        assert_code(&o, 0);
        let text = stdout(&o);
        assert!(text.contains(&format!("usage: mbody {sub}")), "{text}");
        assert!(text.contains("exit codes:"), "{text}");
        assert_eq!(stdout(&mbody(&["help", sub])), text);
        assert_eq!(stdout(&mbody(&[sub, "-h"])), text);
    }
    let o = mbody(&["--version"]);
    assert_code(&o, 0);
    assert_eq!(stdout(&o), format!("mbody {}\n", env!("CARGO_PKG_VERSION")));
    assert_eq!(stdout(&mbody(&["-V"])), stdout(&o));
}

#[test]
fn a_wrong_command_line_says_what_is_wrong_and_exits_2() {
    let cases: &[(&[&str], &str)] = &[
        (
            &[],
            "no subcommand given: the subcommands are `check`, `codegen`, `report`, `info`, \
             `linearize`, `sweep`, `plot`, `sensitivity`, `optimize`, `serve`",
        ),
        (&["frob"], "no subcommand `frob`"),
        (&["--frob"], "invalid option '--frob'"),
        (&["help", "frob"], "no subcommand `frob`"),
        (&["check"], "no model file given"),
        (
            &["check", "--frob", "models/pendulum.mbd"],
            "invalid option '--frob'",
        ),
        (
            &["check", "--message-format", "xml", "models/pendulum.mbd"],
            "use `human` or `json`",
        ),
        (
            &["check", "--message-format"],
            "missing argument for option '--message-format'",
        ),
        (&["codegen"], "no model file given"),
        (&["serve"], "no model file given"),
        (
            &["serve", "models/pendulum.mbd", "models/quarter_car.mbd"],
            "one model file at a time: 2 were given",
        ),
        (
            &["serve", "--port", "80000", "models/pendulum.mbd"],
            "--port needs a port number from 0 to 65535, got `80000`",
        ),
        (
            &["codegen", "models/pendulum.mbd", "models/quarter_car.mbd"],
            "one model file at a time: 2 were given",
        ),
        (
            &["codegen", "models/pendulum.mbd", "--out"],
            "missing argument for option '--out'",
        ),
    ];
    for (args, message) in cases {
        let o = mbody(args);
        assert_code(&o, 2);
        assert_eq!(stdout(&o), "", "{args:?}");
        let err = stderr(&o);
        assert!(err.contains(message), "{args:?}: {err}");
        assert!(err.contains("usage: mbody"), "{args:?}: {err}");
    }
}

#[test]
fn a_file_that_is_not_model_text_says_why_and_exits_2() {
    let dir = scratch("inputs");
    let write = |name: &str, bytes: &[u8]| {
        let p = dir.join(name);
        std::fs::write(&p, bytes).expect("written");
        p.to_string_lossy().into_owned()
    };
    let binary = write("binary.mbd", b"model M \"m\"\n\x00\x01\x02");
    let latin1 = write(
        "latin1.mbd",
        b"model M \"m\"\nparam k = 1 kg \"Gr\xf6\xdfe\"\n",
    );
    let huge = write(
        "huge.mbd",
        "# fill the file\n".repeat(10 << 20 >> 4).as_bytes(),
    );
    assert!(std::fs::metadata(&huge).unwrap().len() > 5 << 20);
    let dir_name = dir.to_string_lossy().into_owned();
    let cases: Vec<(String, String)> = vec![
        ("no/such/file.mbd".into(), "cannot read `no/such/file.mbd`: no such file".into()),
        ("models".into(), "`models` is a directory, not a model file: give a `.mbd` file, such as `models/bicycle_suspension.mbd`".into()),
        (dir_name.clone(), format!("`{dir_name}` is a directory")),
        (binary.clone(), format!("`{binary}` is a binary file (a NUL byte at byte 12)")),
        (latin1.clone(), format!("`{latin1}` is not UTF-8 text: line 2, byte 19 of the line")),
        (huge.clone(), format!("`{huge}` is longer than 4 MiB")),
        ("/dev/zero".into(), "`/dev/zero` is longer than 4 MiB".into()),
    ];
    for (file, message) in &cases {
        for sub in ["check", "codegen", "serve"] {
            let o = mbody(&[sub, file]);
            assert_code(&o, 2);
            assert_eq!(stdout(&o), "");
            assert!(
                stderr(&o).starts_with(&format!("mbody {sub}: {message}")),
                "{}",
                stderr(&o)
            );
        }
    }
    // A readable file among unreadable ones is still checked; the worst code wins.
    let o = mbody(&["check", "no/such/file.mbd", "models/pendulum.mbd"]);
    assert_code(&o, 2);
    assert!(stdout(&o).starts_with("models/pendulum.mbd: ok"));
}

#[test]
fn empty_and_hostile_model_text_gets_the_compilers_errors() {
    let dir = scratch("hostile");
    let deep = format!(
        "model M \"m\"\nparam a = {}1{} kg\n",
        "(".repeat(5000),
        ")".repeat(5000)
    );
    let chain = format!("model M \"m\"\nparam a = 1{} kg\n", " + 1".repeat(100_000));
    let cases = [
        ("empty.mbd", String::new()),
        ("deep.mbd", deep),
        ("chain.mbd", chain),
    ];
    for (name, text) in cases {
        let path = dir.join(name);
        std::fs::write(&path, &text).expect("written");
        let file = path.to_string_lossy();
        let errors = compiler_errors(&text);
        assert!(!errors.is_empty(), "{name}");
        let o = mbody(&["check", &file]);
        assert_code(&o, 1);
        let first = format!("error: {}\n\n", errors[0].render(&file, &text));
        assert!(stderr(&o).starts_with(&first), "{name}: {}", stderr(&o));
        let served = mbody(&["serve", "--port", "0", &file]);
        assert_code(&served, 1);
        assert_eq!(stdout(&served), "", "{name}: no address for a broken model");
        assert_eq!(
            stderr(&served),
            stderr(&o),
            "{name}: serve shows the errors as check"
        );
    }
}

#[test]
fn a_closed_pipe_ends_the_output_not_the_process() {
    let mut child = Command::new(BIN)
        .args(["codegen", "models/mudbike.mbd"])
        .current_dir(workspace())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawned");
    let mut first = String::new();
    BufReader::new(child.stdout.take().expect("stdout"))
        .read_line(&mut first)
        .expect("a line");
    // The reader is dropped here, as `head -1` exits: the rest of the code meets a closed pipe
    // (the mud bike's code is far more than a pipe's buffer).
    assert!(
        first.starts_with("// The items of `mbody::model!"),
        "{first}"
    );
    let o = child.wait_with_output().expect("finished");
    assert_code(&o, 0);
    assert_eq!(stderr(&o), "");
}

#[test]
fn an_output_that_cannot_be_written_is_a_failed_job() {
    for args in [
        &["check", "models/pendulum.mbd"][..],
        &["codegen", "models/pendulum.mbd"],
        &["--help"],
    ] {
        let o = Command::new(BIN)
            .args(args)
            .current_dir(workspace())
            .stdout(std::fs::File::create("/dev/full").expect("/dev/full"))
            .output()
            .expect("ran");
        assert_code(&o, 1);
        assert!(
            stderr(&o).contains("cannot write to standard output"),
            "{}",
            stderr(&o)
        );
    }
    let o = mbody(&[
        "codegen",
        "--out",
        "no/such/dir/x.rs",
        "models/pendulum.mbd",
    ]);
    assert_code(&o, 1);
    assert!(stderr(&o).starts_with("mbody codegen: cannot write `no/such/dir/x.rs`: "));
}

/// A loop model whose coordinates are written far from closing: `check` passes and warns, at each
/// declaration, of the coordinates the assembly moved by more than half a radian, with the
/// written and the assembled values (these the evaluated model's reference configuration).
#[test]
fn check_warns_where_the_assembly_moved_a_coordinate_far() {
    let rel = "tests/fixtures/dw_link.mbd";
    let text = std::fs::read_to_string(workspace().join(rel)).expect("the fixture");
    let info = EvaluatedModel::compile(&text)
        .expect("a valid model")
        .info()
        .clone();
    let o = mbody(&["check", rel]);
    assert_code(&o, 0);
    assert!(stdout(&o).starts_with(&format!("{rel}: ok, model DwLink")));
    let err = stderr(&o);
    let warned: Vec<&str> = err.lines().collect();
    assert_eq!(warned.len(), 3, "{err}");
    for (name, line) in [("th_f", 20), ("th_lo", 21), ("th_up", 23)] {
        let c = info.coordinates.iter().find(|c| c.name == name).unwrap();
        let written: f64 = text
            .lines()
            .nth(line - 1)
            .unwrap()
            .split_whitespace()
            .nth(3)
            .unwrap()
            .parse()
            .unwrap();
        let w = warned
            .iter()
            .find(|w| w.contains(&format!("`{name}`")))
            .unwrap_or_else(|| panic!("{name}: {err}"));
        assert!(
            w.starts_with(&format!("warning: {rel}:{line}:7: closing the loops moved")),
            "{w}"
        );
        assert!(
            w.contains(&format!("from {written:.4} to {:.4} rad", c.default)),
            "{w}"
        );
        assert!((c.default - written).abs() > 0.5, "{name}");
    }
    // th_rt moved less than half a radian: no warning.
    assert!(!err.contains("`th_rt`"), "{err}");
    // Every subcommand that reads the file says the same warnings.
    for args in [vec!["info", rel], vec!["linearize", rel, "--pin", "x_f"]] {
        let o = mbody(&args);
        assert_eq!(stderr(&o), err, "{args:?}");
    }
}

/// The largest `|Φ_i|` of the evaluated model at its reference configuration (the assembled
/// values): metres for the pin joints of these fixtures.
fn constraint_residual(model: &EvaluatedModel) -> f64 {
    let info = model.info();
    let q: Vec<f64> = info.coordinates.iter().map(|c| c.default).collect();
    let mut phi = vec![0.0; info.equation_count()];
    model
        .constraints(
            &model.params(),
            &mbody_core::State::configuration(&q),
            &mut model.scratch(),
            &mut phi,
        )
        .expect("sizes");
    phi.iter().fold(0.0, |a, x| a.max(x.abs()))
}

/// The same DW-link with the frame's pitch marked `held`: the assembly keeps it at its written
/// 0 exactly and closes the loop with the links and the rear triangle alone (the closed loop
/// checked through the evaluated model's constraint equations), and `check` no longer warns of
/// the frame.
#[test]
fn a_held_coordinate_keeps_its_written_value_through_the_assembly() {
    let rel = "tests/fixtures/dw_link.mbd";
    let text = std::fs::read_to_string(workspace().join(rel)).expect("the fixture");
    let written = "coord th_f  = 0     rad \"frame pitch\"";
    assert!(text.contains(written));
    let held = text.replace(written, "coord th_f  = 0     rad held \"frame pitch\"");
    let free = EvaluatedModel::compile(&text).expect("a valid model");
    let model = EvaluatedModel::compile(&held).expect("a valid model");
    let value = |m: &EvaluatedModel, name: &str| {
        m.info()
            .coordinates
            .iter()
            .find(|c| c.name == name)
            .unwrap()
            .default
    };
    assert!(
        value(&free, "th_f").abs() > 0.5,
        "the fixture turns the frame"
    );
    assert_eq!(value(&model, "th_f"), 0.0);
    assert!(
        constraint_residual(&model) < 1e-12,
        "{}",
        constraint_residual(&model)
    );
    assert!(constraint_residual(&free) < 1e-12);
    // The links moved instead, and the mechanism keeps its one degree of freedom of the loop.
    let moved = ["th_lo", "th_rt", "th_up"]
        .iter()
        .filter(|n| {
            let w: f64 = text
                .lines()
                .find(|l| l.starts_with(&format!("coord {n} ")))
                .and_then(|l| l.split_whitespace().nth(3))
                .unwrap()
                .parse()
                .unwrap();
            (value(&model, n) - w).abs() > 1e-9
        })
        .count();
    assert!(moved >= 2, "{moved}");
    assert_eq!(model.info().mobility(), free.info().mobility());
    let dir = scratch("held");
    let file = dir.join("dw_link_held.mbd");
    std::fs::write(&file, &held).unwrap();
    let o = mbody(&["check", file.to_str().unwrap()]);
    assert_code(&o, 0);
    assert!(!stderr(&o).contains("`th_f`"), "{}", stderr(&o));
}

/// Holding every coordinate of the loop leaves nothing to close it with: the loop's miss is
/// reported at its `join`, with the held coordinates named; `held` in a model without loops is
/// an error at the mark.
#[test]
fn held_coordinates_that_cannot_close_a_loop_and_held_without_loops_are_located_errors() {
    let text = std::fs::read_to_string(workspace().join("tests/fixtures/dw_link.mbd")).unwrap();
    let mut all = text.clone();
    for name in ["th_f ", "th_lo", "th_rt", "th_up"] {
        let start = all.find(&format!("coord {name}")).unwrap();
        let quote = start + all[start..].find('"').unwrap();
        all.insert_str(quote, "held ");
    }
    let errors = compiler_errors(&all);
    let join = all.find("join upper_rear").unwrap();
    let miss = errors
        .iter()
        .find(|e| e.message.starts_with("the loop `upper_rear` misses by"))
        .unwrap_or_else(|| panic!("{errors:#?}"));
    assert_eq!(miss.span.start, join);
    let hint = miss.hint.as_deref().unwrap_or_default();
    assert!(
        hint.contains("`th_f`, `th_lo`, `th_rt` and `th_up` held at their written values"),
        "{hint}"
    );
    let tree = "model Tree \"a pendulum\"\n\
                coord th = 0.1 rad held \"angle\"\n\
                body arm \"arm\" {\n  mass 1 [kg]\n  inertia 0.1 [kg*m^2]\n  \
                pose pin([0.5, 0] [m], [0, 0] [m])\n  angle th\n}\n";
    let errors = compiler_errors(tree);
    assert_eq!(errors.len(), 1, "{errors:#?}");
    assert_eq!(errors[0].span.start, tree.find("held").unwrap());
    assert!(
        errors[0]
            .message
            .contains("`th` is held for the assembly of closed loops, and this model has none"),
        "{}",
        errors[0].message
    );
}
