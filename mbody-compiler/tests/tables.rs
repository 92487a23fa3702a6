//! `table` declarations: every error is located at the declaration or use that causes it (a CSV
//! file's errors name its line), and hostile tables (empty, binary, huge, malformed files, huge
//! inline tables) are errors or models, never a panic or a hang.

mod support;

use mbody_compiler::{Diagnostic, Source, check, compile, line_col, parse, parse_in};
use std::path::{Path, PathBuf};
use support::{Outcome, run};

/// A valid model with a table spring; tests replace `TABLE` and `LAW`.
const BASE: &str = "model Osc \"a mass on a tabulated spring\"
param m = 2 kg
coord x = 0.1 m
coord y = 0 m
body block {
  mass m
  inertia m * (0.1 [m])^2
  pose free(y, x)
  angle 0
}
TABLE
spring s on x LAW
";

fn model(table: &str, law: &str) -> String {
    BASE.replace("TABLE", table).replace("LAW", law)
}

/// A fresh directory for table files.
fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mbody-tables-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).expect("a temporary directory");
    d
}

fn diagnostics(text: &str, dir: Option<&Path>) -> Vec<Diagnostic> {
    let parsed = match dir {
        Some(d) => parse_in(text, d),
        None => parse(text),
    };
    match parsed.and_then(|s| check(text, &s)) {
        Ok(_) => Vec::new(),
        Err(e) => e,
    }
}

/// Asserts exactly one error, containing every piece of `msg`, at the start of the last
/// `needle`.
#[track_caller]
fn fails_at(text: &str, dir: Option<&Path>, msg: &[&str], needle: &str) {
    let es = diagnostics(text, dir);
    assert_eq!(es.len(), 1, "expected one error, got {es:#?}\n{text}");
    for piece in msg {
        assert!(
            es[0].message.contains(piece),
            "`{}` does not contain `{piece}`",
            es[0].message
        );
    }
    let want = line_col(text, text.rfind(needle).expect("the needle"));
    assert_eq!(line_col(text, es[0].span.start), want, "{}", es[0].message);
}

/// `fit K`: a fitted table compiles from points and from a file; a knot count out of range,
/// too few points for the knots and points that leave a knot interval empty are errors at the
/// count.
#[test]
fn fitted_tables_and_their_errors() {
    let pts = "0 0, 1 1.1, 2 1.9, 3 3.2, 4 3.9, 5 5.1, 6 6, 7 6.8";
    let text = model(&format!("table t [mm] -> [N] fit 4 {{ {pts} }}"), "table t");
    assert!(
        diagnostics(&text, None).is_empty(),
        "{:?}",
        diagnostics(&text, None)
    );
    let d = dir("fit");
    std::fs::write(d.join("t.csv"), pts.replace(", ", "\n")).unwrap();
    let text = model(
        "table t [mm] -> [N] \"doc\" fit 3 from \"t.csv\"",
        "table t",
    );
    assert!(diagnostics(&text, Some(&d)).is_empty());
    for bad in ["1", "0", "101", "-3"] {
        let text = model(
            &format!("table t [mm] -> [N] fit {bad} {{ {pts} }}"),
            "table t",
        );
        fails_at(
            &text,
            None,
            &["a fit has from 2 to 100 knots", bad],
            &format!("{bad} {{"),
        );
    }
    let text = model(&format!("table t [mm] -> [N] fit 7 {{ {pts} }}"), "table t");
    fails_at(
        &text,
        None,
        &[
            "table `t` has 8 points",
            "a fit with 7 knots has 9 free numbers",
        ],
        "7 {",
    );
    let bunched = "0 0, 0.1 1, 0.2 2, 0.3 3, 0.4 4, 0.5 5, 0.6 6, 10 100";
    let text = model(
        &format!("table t [mm] -> [N] fit 5 {{ {bunched} }}"),
        "table t",
    );
    fails_at(
        &text,
        None,
        &["do not determine a fit with 5 knots", "4 intervals"],
        "5 {",
    );
    let steep = model(
        "table t [m] -> [N] fit 2 { 0 -1e308, 1 0, 2 1, 3 1e308 }",
        "table t",
    );
    fails_at(&steep, None, &["too large for its fit"], "table t [m]");
}

#[test]
fn a_table_spring_compiles_from_points_and_from_a_file() {
    let text = model("table t [mm] -> [N] { 0 0, 5 100, 10 400 }", "table t");
    assert!(diagnostics(&text, None).is_empty());
    let d = dir("good");
    std::fs::write(d.join("t.csv"), "x [mm], F [N]\n0, 0\n5, 100\n10, 400\n").unwrap();
    let text = model("table t [mm] -> [N] from \"t.csv\"", "table t");
    assert!(diagnostics(&text, Some(&d)).is_empty());
    // As a function in an expression, with its units.
    let text = model(
        "table t [mm] -> [N] { 0 0, 5 100, 10 400 }",
        "force t(defl) + 0 [N] energy 0 [J]",
    );
    let es = diagnostics(&text, None);
    assert!(
        es.len() == 1 && es[0].message.contains("does not belong to the force law"),
        "{es:#?}"
    );
}

/// The generated code of a model file makes cargo track the table files it read, by their
/// absolute path, as it tracks the model file.
#[test]
fn the_generated_code_tracks_the_table_file() {
    let d = dir("track");
    std::fs::write(d.join("t.csv"), "0, 0\n1, 5\n").unwrap();
    let text = model("table t [m] -> [N] from \"t.csv\"", "table t");
    let file = d.join("osc.mbd").display().to_string();
    let source = Source {
        name: "osc.mbd",
        path: Some(&file),
    };
    let tokens = compile(&text, &source).expect("compiles").to_string();
    let csv = format!(
        "include_bytes ! ({:?})",
        d.join("t.csv").display().to_string()
    );
    assert!(tokens.contains(&csv), "{csv} in {tokens}");
}

#[test]
fn bad_points_are_located() {
    let one = model("table t [m] -> [N] { 0 0 }", "table t");
    fails_at(
        &one,
        None,
        &["table `t` has 1 point", "at least 2"],
        "table t [m]",
    );
    let none = model("table t [m] -> [N] { }", "table t");
    fails_at(&none, None, &["has 0 points"], "table t [m]");
    let back = model("table t [m] -> [N] { 0 0, 0.2 5, 0.1 7 }", "table t");
    fails_at(
        &back,
        None,
        &["abscissa 0.1", "does not increase", "0.2"],
        "0.1 7",
    );
    let twice = model("table t [m] -> [N] { 0 0, 0.2 5, 0.2 7 }", "table t");
    fails_at(&twice, None, &["abscissa 0.2"], "0.2 7");
    let inf = model("table t [m] -> [N] { 0 0, 0.2 1e999 }", "table t");
    fails_at(&inf, None, &["`1e999` is not a finite number"], "1e999");
    // Finite as written, not in SI.
    let big = model("table t [km] -> [N] { 0 0, 1e306 1 }", "table t");
    fails_at(&big, None, &["not finite in SI units"], "1e306 1");
    let steep = model("table t [m] -> [N] { 0 -1e308, 1e-300 1e308 }", "table t");
    fails_at(
        &steep,
        None,
        &["too large for its interpolant"],
        "table t [m]",
    );
}

#[test]
fn wrong_units_and_names_are_located() {
    let rate = model("table t [m/s] -> [N] { 0 0, 1 5 }", "table t");
    fails_at(
        &rate,
        None,
        &["unit mismatch", "a spring needs a table from m to N"],
        "t\n",
    );
    let unit = model("table t [furlong] -> [N] { 0 0, 1 5 }", "table t");
    fails_at(&unit, None, &["unknown unit `furlong`"], "furlong");
    let unknown = model("table stiff [m] -> [N] { 0 0, 1 5 }", "table stif");
    fails_at(&unknown, None, &["unknown table `stif`"], "stif\n");
    let es = diagnostics(&unknown, None);
    assert_eq!(es[0].hint.as_deref(), Some("did you mean `stiff`?"));
    let not_table = model("table t [m] -> [N] { 0 0, 1 5 }", "table m");
    fails_at(&not_table, None, &["unknown table `m`"], "m\n");
    let value = model("table t [m] -> [N] { 0 0, 1 5 }", "force t energy 0 [J]");
    fails_at(&value, None, &["`t` is a table, not a value"], "t energy");
    let arg = model(
        "table t [m] -> [N] { 0 0, 1 5 }",
        "force t(1 [s]) energy 0 [J]",
    );
    fails_at(&arg, None, &["argument of table `t`"], "1 [s]");
    let two = model(
        "table t [m] -> [N] { 0 0, 1 5 }",
        "force t(defl, defl) energy 0 [J]",
    );
    fails_at(&two, None, &["takes 1 argument, got 2"], "t(defl");
    let damper = format!(
        "{}damper d on x table t\n",
        model("table t [m] -> [N] { 0 0, 1 5 }", "table t")
    );
    fails_at(
        &damper,
        None,
        &["a damper needs a table from m/s to N"],
        "t\n",
    );
}

#[test]
fn table_files_say_what_is_wrong_and_on_which_line() {
    let d = dir("bad");
    let text = |file: &str| model(&format!("table t [m] -> [N] from \"{file}\""), "table t");
    let case = |file: &str, content: Option<&[u8]>, msg: &[&str]| {
        if let Some(c) = content {
            std::fs::write(d.join(file), c).unwrap();
        }
        fails_at(&text(file), Some(&d), msg, &format!("\"{file}\""));
    };
    case(
        "missing.csv",
        None,
        &["cannot read table file", "missing.csv"],
    );
    case(
        "word.csv",
        Some(b"x, y\n0, 0\n0.1, abc\n"),
        &["word.csv:3:", "two numbers", "abc"],
    );
    case(
        "three.csv",
        Some(b"0, 0\n0.1, 2, 3\n"),
        &["three.csv:2:", "two numbers"],
    );
    case(
        "nan.csv",
        Some(b"0, 0\n# a comment\n0.1, NaN\n"),
        &["nan.csv:3:", "`NaN` is not a finite number"],
    );
    case(
        "back.csv",
        Some(b"0, 0\n0.2, 1\n0.1, 2\n"),
        &["back.csv:3:", "abscissa 0.1", "does not increase"],
    );
    case("empty.csv", Some(b""), &["table `t` has 0 points"]);
    case("header.csv", Some(b"x, y\n"), &["table `t` has 0 points"]);
    case(
        "binary.csv",
        Some(&[0x30, 0x2c, 0x30, 0x0a, 0xff, 0xfe, 0x00, 0x9c]),
        &["not UTF-8 text (line 2)"],
    );
    // Junk that is UTF-8: a located line, not a panic.
    let junk: Vec<u8> = (0..4000u32)
        .map(|i| (i.wrapping_mul(2_654_435_761) >> 25) as u8 & 0x7f)
        .collect();
    let es = diagnostics(
        &text("junk.csv"),
        Some(&{
            std::fs::write(d.join("junk.csv"), &junk).unwrap();
            d.clone()
        }),
    );
    assert_eq!(es.len(), 1, "{es:#?}");
    assert!(es[0].message.contains("junk.csv:"), "{}", es[0].message);
    let many: String = (0..100_001).map(|i| format!("{i}, {i}\n")).collect();
    case(
        "many.csv",
        Some(many.as_bytes()),
        &["many.csv:100001:", "more than 100000 points"],
    );
    let huge = vec![b'\n'; (8 << 20) + 1];
    case("huge.csv", Some(&huge), &["larger than 8 MiB"]);
    std::fs::create_dir_all(d.join("folder.csv")).unwrap();
    case("folder.csv", None, &["not a regular file"]);
    // A device would never end, or block: refused before it is read.
    fails_at(
        &model("table t [m] -> [N] from \"/dev/zero\"", "table t"),
        Some(&d),
        &["not a regular file"],
        "\"/dev/zero\"",
    );
    // Model text with no file has nowhere to read a table from.
    fails_at(
        &text("t.csv"),
        None,
        &["no file to read it next to"],
        "\"t.csv\"",
    );
}

#[test]
fn the_rendered_error_shows_the_model_line() {
    let d = dir("render");
    std::fs::write(d.join("t.csv"), "0, 0\n1, x\n").unwrap();
    let text = model("table t [m] -> [N] from \"t.csv\"", "table t");
    let es = diagnostics(&text, Some(&d));
    let r = es[0].render("osc.mbd", &text);
    assert!(
        r.starts_with(
            "osc.mbd:11:25: table `t`: t.csv:2: expected two numbers `x, y`, found `1, x`"
        ),
        "{r}"
    );
    assert!(r.contains("11 | table t [m] -> [N] from \"t.csv\""), "{r}");
}

/// Huge inline tables in the probe (a small stack, a deadline): one too many points is a
/// located error, a large table compiles.
#[test]
fn huge_inline_tables_are_bounded() {
    let points = |n: usize| {
        (0..n)
            .map(|i| format!("{i} {i}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let inputs = [
        model(
            &format!("table t [m] -> [N] {{ {} }}", points(100_001)),
            "table t",
        ),
        model(
            &format!("table t [m] -> [N] {{ {} }}", points(20_000)),
            "table t",
        ),
        model("table t [m] -> [N] { 0 0, 1 1 ", "table t"),
        model("table t [m] -> [N] { 0 0, 1 }", "table t"),
        model("table t [m] -> { 0 0, 1 1 }", "table t"),
        model("table t [m] -> [N] from", "table t"),
    ];
    let outcomes: Vec<Outcome> = run(&inputs).into_iter().map(|(o, _)| o).collect();
    match &outcomes[0] {
        Outcome::Errors(es) => assert!(
            es.len() == 1 && es[0].0.contains("more than 100000 points") && es[0].1 == 11,
            "{es:?}"
        ),
        o => panic!("{o:?}"),
    }
    assert_eq!(outcomes[1], Outcome::Compiled);
    for o in &outcomes[2..] {
        assert!(matches!(o, Outcome::Errors(es) if !es.is_empty()), "{o:?}");
    }
}
