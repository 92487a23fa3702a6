//! The full-suspension example's logic, called as the example calls it (`mbody::cli::main` on
//! `models/horst_link.mbd` with `examples/support/full_suspension_study.rs`): its kinematic
//! curves against the loop closed by hand (circle intersection) and central differences of the
//! model's own points, the rocker's moment balance with the joint force it prints, the report's
//! files and sections, and a study without the sweep unchanged.

use std::path::{Path, PathBuf};

use mbody::cli;
use mbody::core::{Model, Parameters, State};
use serde_json::Value;

mbody::model!("models/horst_link.mbd");

#[path = "../examples/support/full_suspension_study.rs"]
mod full_suspension_study;

fn defaults(out: &Path) -> cli::Defaults {
    cli::Defaults {
        program: "full_suspension".into(),
        out_dir: out.to_path_buf(),
        options: full_suspension_study::options(HorstLink.info()),
    }
}

/// A fresh directory under the target directory's temp area.
fn temp_dir(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Runs the command line with one short step case; returns (exit code, stdout, stderr).
fn run(args: &[&str], out: &Path) -> (i32, String, String) {
    let mut all: Vec<String> = ["--speed", "5", "--t-end", "0.5"]
        .iter()
        .chain(args)
        .map(|a| a.to_string())
        .collect();
    all.push("--out".into());
    all.push(out.display().to_string());
    let (mut o, mut e) = (Vec::new(), Vec::new());
    let code = cli::main(&HorstLink, &defaults(out), &all, &mut o, &mut e);
    (
        code,
        String::from_utf8(o).expect("utf8"),
        String::from_utf8(e).expect("utf8"),
    )
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("not an array: {v}"))
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

/// The model's points at `q`, by name.
struct Points(Vec<f64>);

impl Points {
    fn at(q: &[f64]) -> Self {
        let m = HorstLink;
        let mut out = vec![0.0; 2 * m.info().points.len()];
        m.points(
            &m.params(),
            &State::configuration(q),
            &mut m.scratch(),
            &mut out,
        )
        .expect("sizes");
        Points(out)
    }

    fn get(&self, name: &str) -> [f64; 2] {
        let i = HorstLink.info().point_index(name).expect("point");
        [self.0[2 * i], self.0[2 * i + 1]]
    }
}

fn index(name: &str) -> usize {
    HorstLink.info().coordinate_index(name).expect("coordinate")
}

/// The loop closed by hand at the chainstay angle `th_cs`, the rest of `q` kept: the rocker
/// link is where the circles of radius `l_ss` about the Horst pivot and `l_rk` about the
/// rocker pivot meet, on the side nearer `q`'s own (the start configuration's branch).
fn closed(q: &[f64], th_cs: f64) -> Vec<f64> {
    let p = HorstLink.params();
    let (l_ss, l_rk) = (p.get("l_ss").unwrap(), p.get("l_rk").unwrap());
    let mut q = q.to_vec();
    q[index("th_cs")] = th_cs;
    let pts = Points::at(&q);
    let (a, b) = (pts.get("chainstay.horst"), pts.get("frame.rocker_pivot"));
    let old = pts.get("seatstay.link");
    let d = (b[0] - a[0]).hypot(b[1] - a[1]);
    let along = (l_ss * l_ss - l_rk * l_rk + d * d) / (2.0 * d);
    let across = (l_ss * l_ss - along * along).sqrt();
    let (ux, uy) = ((b[0] - a[0]) / d, (b[1] - a[1]) / d);
    let candidates = [1.0, -1.0].map(|side| {
        [
            a[0] + along * ux - side * across * uy,
            a[1] + along * uy + side * across * ux,
        ]
    });
    let link = *candidates
        .iter()
        .min_by(|c, e| {
            let dc = (c[0] - old[0]).hypot(c[1] - old[1]);
            let de = (e[0] - old[0]).hypot(e[1] - old[1]);
            dc.total_cmp(&de)
        })
        .unwrap();
    q[index("th_ss")] = (link[1] - a[1]).atan2(link[0] - a[0]);
    q[index("th_rk")] = (link[1] - b[1]).atan2(link[0] - b[0]);
    q
}

fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

#[test]
fn the_curves_it_prints_are_the_loop_closed_by_hand() {
    let dir = temp_dir("full_suspension_json");
    let (code, stdout, stderr) = run(&["--json"], &dir);
    assert_eq!(code, 0, "{stderr}");
    let j: Value = serde_json::from_str(&stdout).expect("one JSON object");
    let k = &j["kinematics"];
    assert!(k["not_computed"].is_null(), "{}", k["not_computed"]);
    let names: Vec<String> = HorstLink
        .info()
        .coordinates
        .iter()
        .map(|c| c.name.clone())
        .collect();
    let eq: Vec<f64> = names
        .iter()
        .map(|n| j["equilibrium"][n].as_f64().expect("equilibrium"))
        .collect();
    let driver = numbers(&k["driver_values"]);
    let (w, s) = (numbers(&k["wheel_travel"]), numbers(&k["shock_length"]));
    let lr = numbers(&k["leverage_ratio"]);
    let mr = numbers(&k["motion_ratio"]);
    assert_eq!(driver.len(), 145);
    let (top, travel) = (
        HorstLink.info().coordinates[index("th_cs")].default,
        full_suspension_study::TRAVEL,
    );
    assert_eq!(
        (driver[0], *driver.last().unwrap()),
        (top, top - travel),
        "the travel from top-out"
    );
    // The frame held at its equilibrium attitude, the loop closed by hand at each position.
    let at = |th: f64| {
        let pts = Points::at(&closed(&eq, th));
        (
            pts.get("seatstay.axle")[1],
            distance(pts.get("frame.shock_mount"), pts.get("rocker.eye")),
        )
    };
    let y0 = at(driver[0]).0;
    let h = 1e-5;
    for i in (0..driver.len()).step_by(8) {
        let (y, shock) = at(driver[i]);
        assert!(
            (w[i] - (y - y0)).abs() < 1e-12,
            "w at {i}: {} vs {}",
            w[i],
            y - y0
        );
        assert!((s[i] - shock).abs() < 1e-12, "s at {i}");
        // The leverage ratio against central differences of the hand-closed travel and shock.
        let (yp, sp) = at(driver[i] + h);
        let (ym, sm) = at(driver[i] - h);
        let fd = -(yp - ym) / (sp - sm);
        assert!(
            (lr[i] - fd).abs() < 1e-6 * fd.abs(),
            "leverage ratio at {i}: {} vs {fd}",
            lr[i]
        );
        assert!((lr[i] * mr[i] - 1.0).abs() < 1e-14);
    }
    // The sag: the wheel travel at the equilibrium's chainstay angle.
    let sag = k["sag"].as_f64().expect("sag");
    let by_hand = at(eq[index("th_cs")]).0 - y0;
    assert!((sag - by_hand).abs() < 1e-5, "sag {sag} vs {by_hand}");
    assert!(sag > 0.0 && sag < *w.last().unwrap());
    // Anti-squat, chain growth and kickback per gear, the first position the reference.
    let gears = k["gears"].as_array().expect("gears");
    assert_eq!(gears.len(), 2);
    for g in gears {
        let growth = numbers(&g["chain_growth"]);
        assert_eq!(growth[0], 0.0);
        // The run's length is √(L² − (r₁ − r₂)²) with L the bottom bracket to axle distance.
        let p = HorstLink.params();
        let dr = p.get("r_ring").unwrap() - g["cog_radius"].as_f64().unwrap();
        let run_at = |th: f64| {
            let pts = Points::at(&closed(&eq, th));
            let l = distance(pts.get("frame.bb"), pts.get("seatstay.axle"));
            (l * l - dr * dr).sqrt()
        };
        let last = driver.len() - 1;
        let hand = run_at(driver[last]) - run_at(driver[0]);
        assert!(
            (growth[last] - hand).abs() < 1e-12,
            "{} vs {hand}",
            growth[last]
        );
        assert!(numbers(&g["anti_squat"]).iter().all(|a| a.is_finite()));
    }
}

/// The rocker at rest: the moments about its pivot of the joint force it prints (on the
/// seatstay, so `−F` on the rocker), the shock's coil and the rocker's weight cancel.
#[test]
fn the_joint_force_it_prints_balances_the_rocker() {
    let dir = temp_dir("full_suspension_joint");
    let (code, stdout, stderr) = run(&["--json"], &dir);
    assert_eq!(code, 0, "{stderr}");
    let j: Value = serde_json::from_str(&stdout).expect("one JSON object");
    let joints = j["joint_forces"].as_array().expect("joint forces");
    assert_eq!(joints.len(), 1);
    assert_eq!(joints[0]["name"], "rocker_link");
    let f = numbers(&joints[0]["force"]);
    let q: Vec<f64> = HorstLink
        .info()
        .coordinates
        .iter()
        .map(|c| j["equilibrium"][&c.name].as_f64().unwrap())
        .collect();
    let p = HorstLink.params();
    let pts = Points::at(&q);
    let pivot = pts.get("frame.rocker_pivot");
    let (link, eye, mount) = (
        pts.get("rocker.link"),
        pts.get("rocker.eye"),
        pts.get("frame.shock_mount"),
    );
    let centre = pts.get("rocker");
    let s = distance(eye, mount);
    let tension = p.get("k_shock").unwrap() * (s - p.get("L_shock").unwrap());
    let shock = [
        tension * (mount[0] - eye[0]) / s,
        tension * (mount[1] - eye[1]) / s,
    ];
    let weight = [0.0, -p.get("m_rk").unwrap() * p.get("g").unwrap()];
    let moment = |at: [f64; 2], force: [f64; 2]| {
        (at[0] - pivot[0]) * force[1] - (at[1] - pivot[1]) * force[0]
    };
    let total = moment(link, [-f[0], -f[1]]) + moment(eye, shock) + moment(centre, weight);
    let scale = moment(eye, shock).abs();
    assert!(total.abs() < 1e-8 * scale, "{total} of {scale}");
    assert!(
        f[0].hypot(f[1]) > 100.0,
        "the loaded link carries a force: {f:?}"
    );
    // The nonlinear step runs keep the loop closed, and say by how much.
    let cases = j["step_response"].as_object().expect("step cases");
    assert!(!cases.is_empty());
    for (speed, case) in cases {
        let r = case["nonlinear"]["constraint_residual"]
            .as_f64()
            .unwrap_or_else(|| panic!("{speed} m/s: {}", case["nonlinear"]));
        assert!((0.0..1e-9).contains(&r), "{speed} m/s: {r}");
        let said = case["nonlinear"]["validity"].as_str().unwrap();
        assert!(
            said.contains(&format!("The loops stay closed to {r:.1e}")),
            "{said}"
        );
    }
}

#[test]
fn the_report_shows_the_curves_and_a_study_without_them_is_unchanged() {
    let dir = temp_dir("full_suspension_files");
    let (code, stdout, stderr) = run(&[], &dir);
    assert_eq!(code, 0, "{stderr}");
    for section in [
        "Suspension kinematics",
        "Joint forces at the equilibrium",
        "leverage ratio goes from",
        "anti-squat",
    ] {
        assert!(stdout.contains(section), "summary lacks `{section}`");
    }
    let html = std::fs::read_to_string(dir.join("report.html")).expect("report");
    assert!(html.contains("Suspension kinematics over the travel"));
    for stem in [
        "axle_path",
        "leverage_ratio",
        "wheel_rate",
        "anti_squat",
        "chain_growth",
    ] {
        for ext in ["svg", "png"] {
            let f = dir.join(format!("kinematics_{stem}.{ext}"));
            assert!(f.is_file(), "{}", f.display());
        }
    }
    // Without the option: no kinematics anywhere, the same equilibrium.
    let with = mbody::study::run(
        &HorstLink,
        &HorstLink.params(),
        &full_suspension_study::options(HorstLink.info()),
    )
    .expect("study");
    let mut plain = full_suspension_study::options(HorstLink.info());
    plain.kinematics = None;
    let without = mbody::study::run(&HorstLink, &HorstLink.params(), &plain).expect("study");
    assert!(without.kinematics.is_none() && without.to_json().get("kinematics").is_none());
    assert!(!without.summary().contains("Suspension kinematics"));
    assert_eq!(with.equilibrium.q, without.equilibrium.q);
}

#[test]
fn bad_kinematic_names_are_option_errors_that_list_the_valid_ones() {
    let mut o = full_suspension_study::options(HorstLink.info());
    let k = o.kinematics.as_mut().unwrap();
    k.axle = "seatstay.hub".into();
    let e = mbody::study::run(&HorstLink, &HorstLink.params(), &o).unwrap_err();
    let text = e.to_string();
    assert!(
        text.contains("`seatstay.hub`") && text.contains("seatstay.axle"),
        "{text}"
    );
    let mut o = full_suspension_study::options(HorstLink.info());
    o.kinematics.as_mut().unwrap().shock.rate = "k_coil".into();
    let text = mbody::study::run(&HorstLink, &HorstLink.params(), &o)
        .unwrap_err()
        .to_string();
    assert!(
        text.contains("`k_coil`") && text.contains("k_shock"),
        "{text}"
    );
    // A travel past the linkage's reach is kept as not computed, with the reason.
    let mut o = full_suspension_study::options(HorstLink.info());
    o.kinematics.as_mut().unwrap().travel.to -= 3.0;
    let s = mbody::study::run(&HorstLink, &HorstLink.params(), &o).expect("study");
    let k = s.kinematics.as_ref().unwrap();
    assert!(k.curves.is_none());
    assert!(
        k.not_computed.as_deref().unwrap().contains("driver ="),
        "{k:?}"
    );
    assert!(s.summary().contains("The kinematic sweep is not computed"));
}
