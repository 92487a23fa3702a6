//! Every number and claim of the README's mud bike sections, read from README.md itself and
//! checked against the study of `models/mudbike.mbd` with the example's options: a test that
//! fails when the README and the program part ways, whichever of them moved.
//!
//! Numbers are compared within the rounding of the digits the README shows (`≈` and "about"
//! as written: to the digits given; "about 15 s" as 15 ± 1 s).

mod common;

use common::study::mudbike_linearization;
use common::tables::{Shown, assert_shows};
use mbody::core::{Complex, ModeKind};
use mbody::study::{Study, run};
use nalgebra::DMatrix;

#[path = "../examples/support/mudbike_study.rs"]
mod mudbike_study;

mbody::model!("models/mudbike.mbd");

/// The README's text between the heading `## {title}` (the file's start for `""`) and the
/// next `## ` heading, with its line breaks as spaces.
fn section(title: &str) -> String {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md"))
        .expect("README.md");
    let body = if title.is_empty() {
        readme.as_str()
    } else {
        let heading = format!("\n## {title}\n");
        let start = readme
            .find(&heading)
            .unwrap_or_else(|| panic!("README has no section `{title}`"));
        &readme[start + heading.len()..]
    };
    let end = body.find("\n## ").unwrap_or(body.len());
    body[..end].split_whitespace().collect::<Vec<_>>().join(" ")
}

/// The number written right after `before` in `text` (up to a space, comma, parenthesis or
/// the unit that follows it).
fn after(text: &str, before: &str) -> String {
    let at = text
        .find(before)
        .unwrap_or_else(|| panic!("the README no longer says `{before}`"));
    text[at + before.len()..]
        .trim_start()
        .chars()
        .take_while(|c| c.is_ascii_digit() || matches!(c, '.' | 'e' | '-' | '+'))
        .collect::<String>()
        .trim_end_matches('.')
        .to_string()
}

/// The numbers of the README's table row whose first cell is `label`, cell `cell`.
fn table_cell(text: &str, label: &str, cell: usize) -> Vec<String> {
    let at = text
        .find(&format!("| {label} |"))
        .unwrap_or_else(|| panic!("the README's table has no row `{label}`"));
    let row = &text[at..];
    let row = &row[..row.find(" | | ").unwrap_or(row.len())];
    let cells: Vec<&str> = row.split('|').map(str::trim).collect();
    cells[cell + 1]
        .split(',')
        .map(|s| s.trim().to_string())
        .collect()
}

fn study() -> Study {
    let p = MudBikeParams::default();
    run(&MudBike, &p, &mudbike_study::options()).expect("study")
}

fn coordinate(s: &Study, name: &str) -> usize {
    s.info.coordinate_index(name).expect("coordinate")
}

#[test]
fn the_readme_numbers_of_the_mud_bike_are_the_programs() {
    let s = study();
    let top = section("");
    let eq = &s.equilibrium.q;
    // The opening table: the equilibrium and frequencies, reference and mbody columns.
    let f = s.modes.frequencies_hz();
    let rows: [(&str, Vec<f64>); 4] = [
        (
            "frame centre `x_f, y_f` (m)",
            vec![eq[coordinate(&s, "x_f")], eq[coordinate(&s, "y_f")]],
        ),
        ("frame pitch `th_f` (rad)", vec![eq[coordinate(&s, "th_f")]]),
        ("lowest frequencies (Hz)", vec![f[1], f[2], f[3]]),
        ("highest frequency (Hz)", vec![f[10]]),
    ];
    for (label, values) in rows {
        for column in [1, 2] {
            let cells = table_cell(&top, label, column);
            assert_eq!(cells.len(), values.len(), "{label}");
            for (cell, v) in cells.iter().zip(&values) {
                assert_shows(label, cell, *v, 6);
            }
        }
    }

    let text = section("The mud bike, end to end");
    // Part 2: the Newton iterations and the residual.
    let iterations = after(&text, "Newton–Raphson with `th_tF` pinned (");
    assert_eq!(
        iterations.parse::<usize>().expect("a count"),
        s.equilibrium.iterations,
        "iterations"
    );
    assert_shows(
        "residual",
        &after(&text, "iterations to a residual of"),
        s.equilibrium.residual,
        2,
    );
    // Part 3: the damping of the suspension mode and of mode 7, the modal ratios solved here
    // from M, K and C alone (K x = ω² M x by Cholesky and a symmetric eigenproblem).
    let (lin, _) = mudbike_linearization(&MudBike, &MudBikeParams::default());
    let modal = modal_zetas(&lin.mass, &lin.stiffness, &lin.damping);
    let suspension = s.mode_dominated_by("s").expect("the suspension mode");
    assert_shows(
        "suspension modal ζ",
        &after(&text, "the suspension mode's modal ratio is"),
        modal[suspension].expect("an elastic mode"),
        3,
    );
    assert_shows(
        "mode 7 modal ζ",
        &after(&text, "mode 7's modal ratio is"),
        modal[6].expect("an elastic mode"),
        2,
    );
    // Mode 7's exact pole: the oscillatory pole nearest its undamped frequency, of the
    // first-order matrix built here.
    let poles = first_order_poles(&lin.mass, &lin.stiffness, &lin.damping);
    let nearest = |omega: f64| -> Complex<f64> {
        *poles
            .iter()
            .filter(|l| l.im > 0.0)
            .min_by(|a, b| (a.im - omega).abs().total_cmp(&(b.im - omega).abs()))
            .expect("a pole")
    };
    let p7 = nearest(s.modes.modes[6].omega);
    assert_shows(
        "mode 7 exact ζ",
        &after(&text, "where its exact pole has"),
        -p7.re / p7.norm(),
        2,
    );
    // The launch of the stepped tire ring.
    let p = MudBikeParams::default();
    assert_shows(
        "c_cont Y / m_tire",
        &after(&text, "`c_cont Y / m_tire` ="),
        p.c_cont * 0.1 / p.m_tire,
        2,
    );
    for c in &s.steps {
        let a = &c.analysis;
        let jumps = &a.rate_jumps;
        assert!(!jumps.is_empty());
        let tire = coordinate(
            &s,
            if jumps[0].input == "u_F" {
                "y_tF"
            } else {
                "y_tB"
            },
        );
        assert!((jumps[0].rates[tire] - p.c_cont * 0.1 / p.m_tire).abs() < 1e-9);
    }

    // Settling: the 4.17 Hz pole, its ζ and time constant; about 15 s; the slowest pole.
    let claim = |before: &str| after(&text, before);
    let bounce_hz = Shown::parse(&claim("Settling is set by a"))
        .expect("Hz")
        .value;
    let bounce = poles
        .iter()
        .filter(|l| l.im > 0.0)
        .min_by(|a, b| {
            (a.norm() / (2.0 * std::f64::consts::PI) - bounce_hz)
                .abs()
                .total_cmp(&(b.norm() / (2.0 * std::f64::consts::PI) - bounce_hz).abs())
        })
        .expect("a pole");
    assert_shows(
        "bounce pole",
        &claim("Settling is set by a"),
        bounce.norm() / (2.0 * std::f64::consts::PI),
        3,
    );
    assert_shows("bounce ζ", &claim("(ζ ≈"), -bounce.re / bounce.norm(), 2);
    assert_shows(
        "time constant",
        &claim("time constant"),
        -1.0 / bounce.re,
        2,
    );
    let about = Shown::parse(&claim("2 % settling of the heights takes about"))
        .expect("seconds")
        .value;
    for c in &s.steps {
        let t = c
            .analysis
            .settling
            .as_ref()
            .and_then(|st| st.time())
            .flatten()
            .expect("settled");
        assert!(
            (t - about).abs() < 1.0,
            "{} m/s settles in {t} s, not about {about}",
            c.speed
        );
    }
    // The slowest-decaying pole of all but the rolling mode's double zero (|λ| ~ 1e-6 1/s,
    // round-off against |λ| up to 2700 1/s).
    let slowest = poles
        .iter()
        .filter(|l| l.norm() > 1e-3)
        .max_by(|a, b| a.re.total_cmp(&b.re))
        .expect("a pole");
    assert_shows(
        "slowest pole",
        &claim("the slowest pole ("),
        slowest.norm() / (2.0 * std::f64::consts::PI),
        3,
    );
    let zeta_slowest = text
        .split("the slowest pole (")
        .nth(1)
        .and_then(|t| t.split("ζ ≈").nth(1))
        .map(|t| t.trim().split(')').next().unwrap_or("").to_string())
        .expect("its ζ");
    assert_shows("slowest ζ", &zeta_slowest, -slowest.re / slowest.norm(), 1);
    assert_eq!(s.modes.modes[0].kind, ModeKind::Rigid);

    // The ride comfort table: every cell.
    let comfort = s.comfort.as_ref().expect("comfort");
    for (k, case) in comfort.cases.iter().enumerate() {
        let v = case.speed;
        let label = format!("{v} m/s");
        for (j, class) in ["A", "B", "C", "D"].iter().enumerate() {
            let cell = &table_cell(&text, &label, j + 1)[0];
            let got = case.results[j].1.weighted_rms;
            assert_shows(&format!("a_w at {label}, class {class}"), cell, got, 3);
        }
        assert_eq!(k, s.steps.iter().position(|c| c.speed == v).expect("speed"));
    }
}

#[test]
fn the_readme_claims_of_the_nonlinear_run_hold() {
    let s = study();
    let text = section("The mud bike, end to end");
    assert!(
        text.contains(
            "already at 1 m/s the front tire lifts off, and at 5 and 10 m/s the frame turns \
             through more than half a radian"
        ),
        "the README's claim changed: change this test with it"
    );
    let th_f = coordinate(&s, "th_f");
    for c in &s.steps {
        let n = c.analysis.nonlinear.as_ref().expect("a nonlinear run");
        if c.speed == 1.0 {
            assert!(
                n.lift_off
                    .iter()
                    .any(|(contact, _, _)| *contact == "front_ground"),
                "at 1 m/s the front tire lifts off: {:?}",
                n.lift_off
            );
        } else {
            assert!(
                n.extremes[th_f].peak() > 0.5,
                "at {} m/s the frame turns through more than half a radian: {:?}",
                c.speed,
                n.extremes[th_f]
            );
        }
    }
}

/// The modal damping ratios `ζ_r = x_rᵀ C x_r / (2 ω_r)` of the `M`-normalized shapes of
/// `K x = ω² M x`, ascending in `ω²`, solved here from `M`, `K`, `C` alone (`M = L Lᵀ`, the
/// symmetric eigenproblem of `L⁻¹ K L⁻ᵀ`, `x = L⁻ᵀ y`); `None` where `ω² ≤ 0`.
fn modal_zetas(m: &DMatrix<f64>, k: &DMatrix<f64>, c: &DMatrix<f64>) -> Vec<Option<f64>> {
    let l = m.clone().cholesky().expect("M positive definite").l();
    let l_inv = l.clone().try_inverse().expect("L regular");
    let a = &l_inv * k * l_inv.transpose();
    let eig = nalgebra::SymmetricEigen::new((&a + a.transpose()) * 0.5);
    let mut order: Vec<usize> = (0..eig.eigenvalues.len()).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let floor = 1e-9 * eig.eigenvalues.amax();
    order
        .into_iter()
        .map(|r| {
            let w2 = eig.eigenvalues[r];
            let x = l_inv.transpose() * eig.eigenvectors.column(r);
            (w2 > floor).then(|| (x.transpose() * c * &x)[0] / (2.0 * w2.sqrt()))
        })
        .collect()
}

/// The eigenvalues of `A = [[0, I], [−M⁻¹K, −M⁻¹C]]`, built here (nalgebra's Schur
/// decomposition).
fn first_order_poles(m: &DMatrix<f64>, k: &DMatrix<f64>, c: &DMatrix<f64>) -> Vec<Complex<f64>> {
    let n = m.nrows();
    let chol = m.clone().cholesky().expect("M positive definite");
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    a.view_mut((0, n), (n, n))
        .copy_from(&DMatrix::identity(n, n));
    a.view_mut((n, 0), (n, n)).copy_from(&-chol.solve(k));
    a.view_mut((n, n), (n, n)).copy_from(&-chol.solve(c));
    a.complex_eigenvalues().iter().copied().collect()
}
