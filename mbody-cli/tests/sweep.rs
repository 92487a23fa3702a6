//! `mbody sweep` run as a user runs it: its table is the library's sweep of the same design
//! (byte for byte: the same numbers in the same shortest round-trip form), shards run as
//! separate processes (GNU parallel where installed, else `std::process`) merge into the table
//! of one run, `--resume` after a stopped or cut run gives the same file, failed cases are rows
//! with their error, and bad command lines end with exit 2 and a message that names the fault.

use mbody_compiler::EvaluatedModel;
use mbody_core::design::{Design, Factor, Sampling};
use mbody_core::sensitivity::response::{StepPeakOptions, step_peak_value};
use mbody_core::sweep::{SweepOptions, sweep, write_csv};
use mbody_core::{
    ComfortOptions, EquilibriumOptions, Linearization, Model, Parameters, PointJacobian, RoadClass,
    comfort, find_equilibrium,
};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_mbody");

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the workspace")
        .to_path_buf()
}

fn model_file(name: &str) -> String {
    workspace()
        .join("models")
        .join(name)
        .to_string_lossy()
        .into_owned()
}

fn mbody(args: &[&str], dir: &Path) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the mbody binary runs")
}

/// A fresh directory for one test's files.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("mbody-cli-sweep")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a scratch directory");
    dir
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8(bytes.to_vec()).expect("UTF-8 output")
}

fn ok(o: &Output) -> String {
    assert_eq!(o.status.code(), Some(0), "stderr: {}", text(&o.stderr));
    text(&o.stdout)
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn evaluated(file: &str) -> EvaluatedModel {
    EvaluatedModel::compile(&read(Path::new(file))).expect("the model compiles")
}

/// The library's table of `design` over `model` with the default parameters.
fn library_csv(model: &EvaluatedModel, design: &Design, pins: &[&str]) -> String {
    let mut equilibrium = EquilibriumOptions::default();
    for p in pins {
        equilibrium = equilibrium.pin(p);
    }
    let options = SweepOptions {
        equilibrium,
        ..SweepOptions::default()
    };
    let results = sweep(
        model,
        &model.params(),
        design,
        0..design.len(),
        &options,
        &|_| {},
    )
    .expect("the sweep runs");
    let mut out = Vec::new();
    write_csv(model, design, &results, &mut out).expect("written");
    text(&out)
}

#[test]
fn the_table_is_the_library_sweep_of_the_same_design() {
    let dir = scratch("library");
    let qc = model_file("quarter_car.mbd");
    let model = evaluated(&qc);
    let grid = Design::new(
        vec![
            Factor::new("k_s", 1e4, 3e4).unwrap(),
            Factor::new("c_s", 1e3, 2e3).unwrap(),
        ],
        Sampling::Grid(vec![3, 2]),
    )
    .unwrap();
    let cli = ok(&mbody(
        &[
            "sweep",
            &qc,
            "--vary",
            "k_s=1e4:3e4:3",
            "--vary",
            "c_s=1000:2000:2",
        ],
        &dir,
    ));
    assert_eq!(cli, library_csv(&model, &grid, &[]));
    assert_eq!(cli.lines().count(), 7, "{cli}");

    let lhs = Design::new(
        vec![
            Factor::new("m_s", 200.0, 400.0).unwrap(),
            Factor::new("k_t", 1.5e5, 2.5e5).unwrap(),
        ],
        Sampling::LatinHypercube { count: 9, seed: 7 },
    )
    .unwrap();
    let cli = ok(&mbody(
        &[
            "sweep",
            &qc,
            "--vary",
            "m_s=200:400",
            "--vary",
            "k_t=1.5e5:2.5e5",
            "--sampling",
            "lhs",
            "--cases",
            "9",
            "--seed",
            "7",
            "--threads",
            "2",
        ],
        &dir,
    ));
    assert_eq!(cli, library_csv(&model, &lhs, &[]));

    let sobol = Design::new(
        vec![
            Factor::new("m_s", 200.0, 400.0).unwrap(),
            Factor::new("c_s", 1e3, 2e3).unwrap(),
        ],
        Sampling::Sobol { count: 8, seed: 3 },
    )
    .unwrap();
    let cli = ok(&mbody(
        &[
            "sweep",
            &qc,
            "--vary",
            "m_s=200:400",
            "--vary",
            "c_s=1e3:2e3",
            "--sampling",
            "sobol",
            "--cases",
            "8",
            "--seed",
            "3",
        ],
        &dir,
    ));
    assert_eq!(cli, library_csv(&model, &sobol, &[]));

    // The mud bike rolls: its front tire's angle is pinned in each case's equilibrium.
    let mb = model_file("mudbike.mbd");
    let bike = evaluated(&mb);
    let halton = Design::new(
        vec![
            Factor::new("k_sus", 5e4, 2e5).unwrap(),
            Factor::new("c_sus", 2e3, 8e3).unwrap(),
        ],
        Sampling::Halton(4),
    )
    .unwrap();
    let cli = ok(&mbody(
        &[
            "sweep",
            &mb,
            "--vary",
            "k_sus=5e4:2e5",
            "--vary",
            "c_sus=2e3:8e3",
            "--sampling",
            "halton",
            "--cases",
            "4",
            "--pin",
            "th_tF",
        ],
        &dir,
    ));
    assert_eq!(cli, library_csv(&bike, &halton, &["th_tF"]));
    assert!(
        cli.lines().skip(1).all(|l| l.split(',').nth(3) == Some("")),
        "every case of the mud bike runs: {cli}"
    );
}

#[test]
fn the_results_groups_hold_the_library_numbers() {
    let dir = scratch("groups");
    let qc = model_file("quarter_car.mbd");
    let model = evaluated(&qc);
    let design = Design::new(
        vec![Factor::new("k_s", 1e4, 3e4).unwrap()],
        Sampling::Grid(vec![4]),
    )
    .unwrap();
    let options = SweepOptions {
        damped: true,
        ..SweepOptions::default()
    };
    let lib = sweep(&model, &model.params(), &design, 0..4, &options, &|_| {}).unwrap();
    let out = ok(&mbody(
        &[
            "sweep",
            &qc,
            "--vary",
            "k_s=1e4:3e4:4",
            "--results",
            "equilibrium,poles",
            "--json",
        ],
        &dir,
    ));
    let json: serde_json::Value = serde_json::from_str(&out).expect("JSON");
    let cases = json["cases"].as_array().expect("cases");
    assert_eq!(cases.len(), 4);
    for (c, r) in cases.iter().zip(&lib) {
        let o = r.outcome.as_ref().expect("the case runs");
        assert_eq!(c["case"], r.index);
        assert_eq!(c["k_s"].as_f64(), Some(r.values[0]));
        assert!(c["error"].is_null());
        assert_eq!(c["q0_z_s"].as_f64(), Some(o.equilibrium[0]));
        assert_eq!(c["q0_z_u"].as_f64(), Some(o.equilibrium[1]));
        assert_eq!(o.poles.len(), 2);
        for (k, p) in o.poles.iter().enumerate() {
            assert_eq!(c[format!("pole_{}_hz", k + 1)].as_f64(), Some(p.0));
            assert_eq!(c[format!("pole_{}_zeta", k + 1)].as_f64(), Some(p.1));
        }
        assert!(c.get("mode_1_hz").is_none(), "modes not asked for: {c}");
    }
    let units: Vec<(String, String)> = json["sweep"]["columns"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            (
                c["name"].as_str().unwrap().to_string(),
                c["unit"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    assert!(units.contains(&("k_s".into(), "N/m".into())), "{units:?}");
    assert!(units.contains(&("q0_z_s".into(), "m".into())), "{units:?}");
    assert!(
        units.contains(&("pole_2_hz".into(), "Hz".into())),
        "{units:?}"
    );
}

#[test]
fn step_peaks_and_comfort_of_the_mud_bike_are_those_of_a_case_run_directly() {
    let dir = scratch("responses");
    let mb = model_file("mudbike.mbd");
    let bike = evaluated(&mb);
    let o = mbody(
        &[
            "sweep",
            &mb,
            "--vary",
            "c_sus=2e3:8e3:2",
            "--results",
            "modes,steps,comfort",
            "--step",
            "u_F=0.05",
            "--t-end",
            "2",
            "--comfort",
            "rider",
            "--road",
            "C",
            "--speed",
            "4",
            "--wheelbase",
            "front_tire,rear_tire",
            "--pin",
            "th_tF",
            "--json",
        ],
        &dir,
    );
    let json: serde_json::Value = serde_json::from_str(&ok(&o)).expect("JSON");
    let info = bike.info();
    let headers: Vec<&str> = json["sweep"]["columns"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["header"].as_str().unwrap())
        .collect();
    assert!(headers.contains(&"step_peak_beta [1]"), "{headers:?}");
    assert!(headers.contains(&"step_peak_y_tF [m]"), "{headers:?}");
    assert!(headers.contains(&"a_w [m/s^2]"), "{headers:?}");
    let cases = json["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 2);
    for c in cases {
        assert!(c["error"].is_null(), "{c}");
        // The same case, run directly through the library's analyses.
        let mut p = bike.params();
        p.set("c_sus", c["c_sus"].as_f64().unwrap()).unwrap();
        let eq = find_equilibrium(&bike, &p, &EquilibriumOptions::default().pin("th_tF")).unwrap();
        let lin = Linearization::at_equilibrium(&bike, &p, &eq).unwrap();
        let n = info.dof();
        for (k, coord) in info.coordinates.iter().enumerate() {
            let mut output = vec![0.0; n];
            output[k] = 1.0;
            let peak = step_peak_value(
                &lin,
                &StepPeakOptions {
                    input: 0,
                    height: 0.05,
                    output,
                    t_end: 2.0,
                    samples: 2000,
                },
            )
            .unwrap();
            let name = &coord.name;
            assert_eq!(c[format!("step_peak_{name}")].as_f64(), Some(peak.value));
            assert_eq!(c[format!("step_time_{name}")].as_f64(), Some(peak.time));
        }
        let points = PointJacobian::of(&bike, &p, &eq.q).unwrap();
        let x = |name: &str| points.p0[2 * points.points.iter().position(|q| q == name).unwrap()];
        let wheelbase = (x("front_tire") - x("rear_tire")).abs();
        assert!(
            wheelbase > 0.8 && wheelbase < 1.5,
            "a bicycle's wheelbase: {wheelbase} m"
        );
        let ride = comfort(
            &lin,
            &points,
            &ComfortOptions {
                point: "rider".into(),
                road: RoadClass::C,
                speed: 4.0,
                delays: vec![0.0, wheelbase / 4.0],
                samples: 2,
                ..ComfortOptions::default()
            },
        )
        .unwrap();
        assert_eq!(c["a_w"].as_f64(), Some(ride.weighted_rms));
        assert_eq!(c["rms"].as_f64(), Some(ride.rms));
    }
    // The factor reaches the comfort: the two dampers give two values.
    assert_ne!(cases[0]["a_w"], cases[1]["a_w"]);
}

#[test]
fn a_table_of_another_model_text_is_neither_resumed_nor_merged() {
    let dir = scratch("model-hash");
    let model = dir.join("qc.mbd");
    std::fs::copy(model_file("quarter_car.mbd"), &model).unwrap();
    let qc = model.to_string_lossy().into_owned();
    let args = design_args(&qc);
    ok(&run_args(
        &args,
        &["--out", "a.csv", "--shard", "0/2"],
        &dir,
    ));
    // The sidecar's hash is what `sha256sum` says of the file.
    let side: serde_json::Value =
        serde_json::from_str(&read(&dir.join("a.csv.json"))).expect("JSON");
    if let Ok(o) = Command::new("sha256sum").arg(&model).output() {
        let sum = text(&o.stdout);
        let sum = sum.split_whitespace().next().expect("a digest");
        assert_eq!(side["model_sha256"].as_str(), Some(sum));
    }
    // The same model with a comment more is another text.
    let mut changed = read(&model);
    changed.push_str("# a comment\n");
    std::fs::write(&model, changed).unwrap();
    let o = run_args(&args, &["--out", "a.csv", "--resume"], &dir);
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("another model text"), "{err}");
    ok(&run_args(
        &args,
        &["--out", "b.csv", "--shard", "1/2"],
        &dir,
    ));
    let o = mbody(&["sweep", "--merge", "a.csv", "b.csv"], &dir);
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("another model text"), "{err}");
    assert!(o.stdout.is_empty());
}

/// The command line of a 10-case Halton design of the quarter car.
fn design_args(qc: &str) -> Vec<String> {
    [
        "sweep",
        qc,
        "--vary",
        "k_s=1e4:3e4",
        "--vary",
        "m_u=30:50",
        "--sampling",
        "halton",
        "--cases",
        "10",
        "--results",
        "equilibrium,modes,damping,poles",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

fn run_args(args: &[String], extra: &[&str], dir: &Path) -> Output {
    let mut all: Vec<&str> = args.iter().map(String::as_str).collect();
    all.extend(extra);
    mbody(&all, dir)
}

#[test]
fn shards_run_as_processes_merge_into_one_run() {
    let dir = scratch("shards");
    let qc = model_file("quarter_car.mbd");
    let args = design_args(&qc);
    ok(&run_args(&args, &["--out", "whole.csv"], &dir));
    let whole = read(&dir.join("whole.csv"));
    assert_eq!(whole.lines().count(), 11);

    // GNU parallel where it is installed; else the same shards as concurrent processes.
    let parallel = Command::new("parallel")
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if parallel {
        let mut cmd = Command::new("parallel");
        cmd.arg(BIN).args(&args).args([
            "--shard",
            "{}/3",
            "--out",
            "part{}.csv",
            ":::",
            "0",
            "1",
            "2",
        ]);
        let o = cmd.current_dir(&dir).output().expect("parallel runs");
        ok(&o);
    } else {
        let children: Vec<_> = (0..3)
            .map(|i| {
                Command::new(BIN)
                    .args(&args)
                    .args([
                        "--shard",
                        &format!("{i}/3"),
                        "--out",
                        &format!("part{i}.csv"),
                    ])
                    .current_dir(&dir)
                    .stdout(Stdio::piped())
                    .stderr(Stdio::piped())
                    .spawn()
                    .expect("a shard starts")
            })
            .collect();
        for c in children {
            ok(&c.wait_with_output().expect("a shard ends"));
        }
    }
    let parts: Vec<String> = (0..3)
        .map(|i| read(&dir.join(format!("part{i}.csv"))))
        .collect();
    for p in &parts {
        assert!(p.lines().count() >= 4, "each shard holds 3 or 4 cases: {p}");
    }
    // The documented concatenation: the first shard whole, the others without their header.
    let mut cat = parts[0].clone();
    for p in &parts[1..] {
        cat.push_str(p.split_once('\n').unwrap().1);
    }
    assert_eq!(cat, whole);
    // --merge, in any order, and its description equals that of the one run.
    ok(&mbody(
        &[
            "sweep",
            "--merge",
            "part2.csv",
            "part0.csv",
            "part1.csv",
            "--out",
            "merged.csv",
        ],
        &dir,
    ));
    assert_eq!(read(&dir.join("merged.csv")), whole);
    assert_eq!(
        read(&dir.join("merged.csv.json")),
        read(&dir.join("whole.csv.json"))
    );
    let to_stdout = ok(&mbody(
        &["sweep", "--merge", "part1.csv", "part0.csv", "part2.csv"],
        &dir,
    ));
    assert_eq!(to_stdout, whole);

    // A missing shard is named, and a table of another design refused.
    let o = mbody(&["sweep", "--merge", "part0.csv", "part2.csv"], &dir);
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o.stderr).contains("missing"), "{}", text(&o.stderr));
    let mut other = design_args(&qc);
    other[3] = "k_s=1e4:4e4".into();
    ok(&run_args(
        &other,
        &["--shard", "1/3", "--out", "other.csv"],
        &dir,
    ));
    let o = mbody(
        &["sweep", "--merge", "part0.csv", "other.csv", "part2.csv"],
        &dir,
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains("another design"),
        "{}",
        text(&o.stderr)
    );
}

#[test]
fn resume_after_a_cut_or_stopped_run_gives_the_same_file() {
    let dir = scratch("resume");
    let qc = model_file("quarter_car.mbd");
    let args = design_args(&qc);
    ok(&run_args(&args, &["--out", "whole.csv"], &dir));
    let whole = read(&dir.join("whole.csv"));
    let side = read(&dir.join("whole.csv.json"));

    // Cut after four rows and half of the fifth, as a killed run leaves it.
    let ends: Vec<usize> = whole.match_indices('\n').map(|(i, _)| i + 1).collect();
    let cut = &whole[..ends[4] + (ends[5] - ends[4]) / 2];
    std::fs::write(dir.join("cut.csv"), cut).unwrap();
    std::fs::write(dir.join("cut.csv.json"), &side).unwrap();
    ok(&run_args(&args, &["--out", "cut.csv", "--resume"], &dir));
    assert_eq!(read(&dir.join("cut.csv")), whole);
    // A run stopped before it wrote its header.
    std::fs::write(dir.join("empty.csv"), "").unwrap();
    std::fs::write(dir.join("empty.csv.json"), &side).unwrap();
    ok(&run_args(&args, &["--out", "empty.csv", "--resume"], &dir));
    assert_eq!(read(&dir.join("empty.csv")), whole);
    // Resuming a finished table changes nothing.
    ok(&run_args(&args, &["--out", "cut.csv", "--resume"], &dir));
    assert_eq!(read(&dir.join("cut.csv")), whole);

    // Rows out of order and with gaps (the header and cases 7, 2, 5): the rest run, in order.
    let lines: Vec<&str> = whole.lines().collect();
    let holes = format!("{}\n{}\n{}\n{}\n", lines[0], lines[8], lines[3], lines[6]);
    std::fs::write(dir.join("holes.csv"), holes).unwrap();
    std::fs::write(dir.join("holes.csv.json"), &side).unwrap();
    ok(&run_args(&args, &["--out", "holes.csv", "--resume"], &dir));
    assert_eq!(read(&dir.join("holes.csv")), whole);

    // A table of another design is not resumed.
    let mut other = design_args(&qc);
    other[9] = "11".into();
    let o = run_args(&other, &["--out", "cut.csv", "--resume"], &dir);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    assert!(
        text(&o.stderr).contains("another sweep"),
        "{}",
        text(&o.stderr)
    );
    assert_eq!(read(&dir.join("cut.csv")), whole);

    // A run killed while it writes (20000 cases: a second or more after its first chunk of
    // rows), then resumed.
    let long: Vec<String> = [
        "sweep",
        &qc,
        "--vary",
        "k_s=1e4:3e4:200",
        "--vary",
        "c_s=1e3:2e3:100",
        "--threads",
        "1",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    ok(&run_args(&long, &["--out", "long_whole.csv"], &dir));
    let mut child = Command::new(BIN)
        .args(&long)
        .args(["--out", "long.csv"])
        .current_dir(&dir)
        .stderr(Stdio::null())
        .spawn()
        .expect("the sweep starts");
    let start = std::time::Instant::now();
    while start.elapsed() < std::time::Duration::from_secs(60) {
        let len = std::fs::metadata(dir.join("long.csv")).map_or(0, |m| m.len());
        if len > 2000 || child.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let running = child.try_wait().unwrap().is_none();
    let _ = child.kill();
    let _ = child.wait();
    if running {
        let cut = read(&dir.join("long.csv")).len();
        assert!(
            cut < read(&dir.join("long_whole.csv")).len(),
            "killed before the end"
        );
    }
    ok(&run_args(&long, &["--out", "long.csv", "--resume"], &dir));
    assert_eq!(
        read(&dir.join("long.csv")),
        read(&dir.join("long_whole.csv"))
    );
}

#[test]
fn a_failed_case_is_a_row_with_its_error() {
    let dir = scratch("failed");
    let qc = model_file("quarter_car.mbd");
    let out = ok(&mbody(&["sweep", &qc, "--vary", "m_s=-100:300:3"], &dir));
    let rows: Vec<&str> = out.lines().collect();
    assert_eq!(rows.len(), 4, "{out}");
    let first: Vec<&str> = rows[1].split(',').collect();
    assert_eq!(first[1], "-100");
    assert!(
        first[2].contains("m_s"),
        "the error names the mass: {}",
        rows[1]
    );
    assert!(first[3..].iter().all(|f| f.is_empty()), "{}", rows[1]);
    for r in &rows[2..] {
        assert_eq!(r.split(',').nth(2), Some(""), "{r}");
    }
}

#[test]
fn a_declared_range_is_the_default_of_a_factor() {
    let dir = scratch("declared");
    let text = read(Path::new(&model_file("quarter_car.mbd"))).replace(
        "param k_s = 20e3  N/m ",
        "param k_s = 20e3  N/m in [1e4, 4e4] ",
    );
    assert!(text.contains("in [1e4, 4e4]"), "the edit applies");
    std::fs::write(dir.join("qc.mbd"), &text).unwrap();
    let out = ok(&mbody(&["sweep", "qc.mbd", "--vary", "k_s"], &dir));
    let ks: Vec<&str> = out
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap())
        .collect();
    assert_eq!(ks, ["10000", "17500", "25000", "32500", "40000"]);
    let o = mbody(&["sweep", "qc.mbd", "--vary", "m_s"], &dir);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("declares no range"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn bad_command_lines_exit_2_with_what_is_wrong() {
    let dir = scratch("bad");
    let qc = model_file("quarter_car.mbd");
    let cases: &[(&[&str], &str)] = &[
        (
            &["sweep", &qc, "--vary", "nope=1:2"],
            "no parameter is named `nope`",
        ),
        (&["sweep", &qc, "--vary", "k_s=3:1"], "LO < HI"),
        (&["sweep", &qc, "--vary", "k_s=1:1"], "LO < HI"),
        (
            &["sweep", &qc, "--vary", "k_s=1:2:0"],
            "at least 1, got `0`",
        ),
        (
            &[
                "sweep",
                &qc,
                "--vary",
                "k_s=1:2",
                "--sampling",
                "mc",
                "--cases",
                "0",
            ],
            "at least 1, got `0`",
        ),
        (&["sweep", &qc, "--vary", "k_s=a:2"], "finite number"),
        (
            &["sweep", &qc, "--vary", "k_s=1:2", "--shard", "3/3"],
            "0 <= I < N",
        ),
        (
            &["sweep", &qc, "--vary", "k_s=1:2", "--shard", "1/0"],
            "0 <= I < N",
        ),
        (
            &["sweep", &qc, "--vary", "k_s=1:2", "--shard", "x"],
            "--shard needs I/N",
        ),
        (&["sweep", &qc], "no factor given"),
        (
            &["sweep", &qc, "--vary", "k_s=1:2", "--results", "comfort"],
            "needs --comfort POINT",
        ),
        (
            &["sweep", &qc, "--vary", "k_s=1:2", "--comfort", "chassis"],
            "add comfort to --results",
        ),
        (
            &[
                "sweep",
                &qc,
                "--vary",
                "k_s=1:2",
                "--results",
                "comfort",
                "--comfort",
                "nowhere",
            ],
            "no point is named `nowhere`",
        ),
        (
            &[
                "sweep",
                &qc,
                "--vary",
                "k_s=1:2",
                "--results",
                "steps",
                "--step",
                "zz=0.1",
            ],
            "no input is named `zz`",
        ),
        (
            &[
                "sweep",
                &qc,
                "--vary",
                "k_s=1:2",
                "--results",
                "steps",
                "--t-end",
                "2000",
            ],
            "at most 1000 s",
        ),
        (
            &[
                "sweep",
                &qc,
                "--vary",
                "k_s=1:2",
                "--results",
                "comfort",
                "--comfort",
                "chassis",
                "--wheelbase",
                "chassis,wheel",
            ],
            "the second of two inputs; the model has 1",
        ),
        (
            &[
                "sweep",
                &qc,
                "--vary",
                "k_s=1:2",
                "--results",
                "comfort",
                "--comfort",
                "chassis",
                "--road",
                "F",
            ],
            "no ISO 8608 road class",
        ),
        (
            &["sweep", &qc, "--vary", "k_s=1:2", "--sampling", "lhs"],
            "--cases N",
        ),
        (
            &["sweep", &qc, "--vary", "k_s=1:2", "--sampling", "sobol"],
            "--cases N",
        ),
        (
            &[
                "sweep",
                &qc,
                "--vary",
                "k_s=1:2",
                "--sampling",
                "sobol",
                "--cases",
                "65537",
            ],
            "at most 65536 cases, got 65537",
        ),
        (
            &[
                "sweep",
                &qc,
                "--vary",
                "k_s=1:2",
                "--sampling",
                "sobol",
                "--cases",
                "8",
                "--seed",
                "4294967296",
            ],
            "from 0 to 4294967295, got 4294967296",
        ),
        (
            &["sweep", &qc, "--vary", "k_s=1:2", "--sampling", "x"],
            "no sampling `x`",
        ),
        (
            &["sweep", &qc, "--vary", "k_s=1:2", "--results", "x"],
            "no group `x`",
        ),
        (
            &["sweep", &qc, "--vary", "k_s=1:2", "--resume"],
            "--resume needs --out",
        ),
        (
            &["sweep", &qc, "--vary", "k_s=1:2", "--pin", "zz"],
            "no coordinate is named `zz`",
        ),
        (&["sweep", &qc, "--vary", "k_s=1:2", "--set", "zz=1"], "zz"),
        (
            &["sweep", &qc, "--vary", "k_s=1:2", "--frob"],
            "unknown option `--frob`",
        ),
        (
            &["sweep", &qc, "--vary", "k_s=1:2", "--json=yes"],
            "--json takes no value",
        ),
        (&["sweep", "--merge"], "--merge needs the tables"),
        (&["sweep", "--merge", "none.csv"], "cannot read"),
        (
            &["sweep", "missing.mbd", "--vary", "k_s=1:2"],
            "missing.mbd",
        ),
        (&["sensitivity"], "no model file given"),
        (&["sensitivity", &qc, "--set", "zz=1"], "zz"),
        (&["sensitivity", &qc, "--set", "m_s=-1"], "m_s"),
        (
            &["sensitivity", &qc, "--pin", "zz"],
            "no coordinate is named `zz`",
        ),
        (&["sensitivity", &qc, "--frob"], "unknown option `--frob`"),
    ];
    for (args, message) in cases {
        let o = mbody(args, &dir);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(message), "{args:?}: `{message}` not in {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(o.stdout.is_empty(), "{args:?}");
    }
}
