//! The page's result tables read back from the DOM and checked cell by cell.
//!
//! The page shows (src/serve/page.js) equilibrium values to 6 significant digits, the
//! coordinates' reference values to 4, frequencies, ω and damped frequencies to 5, modal and
//! exact damping ratios to 3; the comfort tables (formatted by the study) show RMS values to 3
//! digits and speeds to 4. Every cell is parsed as a number ([`super::shown`]), must show at
//! least that many significant digits and must agree with the study's JSON for the same
//! parameters (`Study::to_json`) and with the [`References`] to within the rounding of its
//! shown digits (plus the reference's own rounding, for a spec's printed table).

use std::f64::consts::PI;

use mbody::core::{Complex, ModelInfo, RoadClass};
use mbody::study::StudyOptions;
use serde_json::Value;

use super::Browser;
use super::shown::{assert_shows, parse};

/// Significant digits of an equilibrium value.
pub const EQUILIBRIUM_DIGITS: usize = 6;
/// Significant digits of a coordinate's reference value (the model file's), and of the
/// stability sentences' poles.
pub const REFERENCE_DIGITS: usize = 4;
/// Significant digits of a frequency, an ω and a damped frequency.
pub const FREQUENCY_DIGITS: usize = 5;
/// Significant digits of a modal or exact damping ratio.
pub const ZETA_DIGITS: usize = 3;
/// Significant digits of an RMS acceleration of the comfort tables.
pub const COMFORT_DIGITS: usize = 3;
/// Significant digits of a speed of the comfort tables.
pub const SPEED_DIGITS: usize = 4;

/// The round-off of a damping ratio computed from eigenvalues (`−Re λ/|λ|` of poles that the
/// solvers give to about 1e-14 of `|λ|`): the floor of a comparison with a ratio that is zero.
pub const ZETA_ROUND_OFF: f64 = 1e-12;

/// Numbers of a model's page derived without mbody's analyses (see [`super::references`]).
pub struct References {
    /// Per coordinate: the equilibrium value and the half unit of its accuracy.
    pub equilibrium: Vec<(String, f64, f64)>,
    /// Per mode in the page's order: `ω²` (rad²/s², signed) and the half unit of the accuracy
    /// of `f = √ω² / 2π` (Hz).
    pub modes: Vec<(f64, f64)>,
    /// Per mode: the modal damping ratio `φᵀCφ / (2ω φᵀMφ)` of an elastic mode.
    pub modal_zeta: Vec<Option<f64>>,
    /// The poles of the first-order system.
    pub poles: Vec<Complex<f64>>,
}

/// The text of every body cell of the tables under `selector`, row by row.
pub fn rows(b: &mut Browser, selector: &str) -> Vec<Vec<String>> {
    let v = b.eval(&format!(
        "[...document.querySelectorAll({s})].map(tr => [...tr.children].map(td => \
         td.textContent))",
        s = Value::from(format!("{selector} tbody tr"))
    ));
    serde_json::from_value(v).expect("rows of cells")
}

/// Whether `text` stands for `value` to within its rounding plus `extra`.
pub fn stands_for(text: &str, value: f64, extra: f64) -> bool {
    parse(text).is_ok_and(|s| (s.value - value).abs() <= s.half_unit + extra + 1e-12 * value.abs())
}

/// Checks every cell of the equilibrium table against the study's JSON and the references.
pub fn check_equilibrium(b: &mut Browser, json: &Value, info: &ModelInfo, r: &References) {
    let rows = rows(b, "#equilibrium");
    assert_eq!(rows.len(), info.coordinates.len(), "one row per coordinate");
    assert_eq!(
        r.equilibrium.len(),
        info.coordinates.len(),
        "a reference each"
    );
    let pinned: Vec<&str> = json["pinned"]
        .as_array()
        .expect("pinned")
        .iter()
        .filter_map(Value::as_str)
        .collect();
    for ((row, c), (name, value, half)) in rows.iter().zip(&info.coordinates).zip(&r.equilibrium) {
        let (name, value, half) = (name.as_str(), *value, *half);
        assert_eq!(
            (row[0].as_str(), name),
            (c.name.as_str(), c.name.as_str()),
            "coordinate order"
        );
        let study = json["equilibrium"][&c.name].as_f64().expect("in the JSON");
        let what = format!("equilibrium {}", c.name);
        assert_shows(
            &format!("{what}, against the study's JSON"),
            &row[1],
            study,
            0.0,
            EQUILIBRIUM_DIGITS,
        );
        assert_shows(
            &format!("{what}, against the reference"),
            &row[1],
            value,
            half,
            EQUILIBRIUM_DIGITS,
        );
        assert_shows(
            &format!("reference value of {}", c.name),
            &row[3],
            c.default,
            0.0,
            REFERENCE_DIGITS,
        );
        let is_pinned = if pinned.contains(&c.name.as_str()) {
            "pinned"
        } else {
            ""
        };
        assert_eq!(row[4], is_pinned, "{what}: pinned or not");
    }
    let hint = b.eval("document.querySelector('#equilibrium .hint').textContent");
    let iterations = json["equilibrium_iterations"].as_u64().expect("iterations");
    assert!(
        hint.as_str()
            .is_some_and(|t| t.contains(&format!(": {iterations} iterations"))),
        "{hint} vs {iterations} iterations"
    );
}

/// Checks every cell of the modes table (f, ω, kind, modal ζ, exact ζ, damped f) against the
/// study's JSON and the references.
pub fn check_modes(b: &mut Browser, json: &Value, r: &References) {
    let rows = rows(b, "#modes");
    let f = json["frequencies_hz"].as_array().expect("frequencies");
    let modal = json["modal_damping_ratios"].as_array().expect("modal ζ");
    let damped = json["damped_modes"].as_array().expect("damped modes");
    assert_eq!(rows.len(), f.len(), "one row per mode");
    assert_eq!(r.modes.len(), f.len(), "a reference each");
    let mut used = vec![false; damped.len()];
    let largest = r.modes.iter().fold(0.0_f64, |a, m| a.max(m.0.abs()));
    for (i, row) in rows.iter().enumerate() {
        let what = format!("mode {}", i + 1);
        assert_eq!(row[0], (i + 1).to_string(), "{what}: its number");
        let (w2, f_half) = r.modes[i];
        let f_study = f[i].as_f64();
        let kind = if w2.abs() <= 1e-9 * largest {
            "rigid"
        } else if w2 > 0.0 {
            "elastic"
        } else {
            "unstable"
        };
        assert_eq!(row[3], kind, "{what}: kind (ω² = {w2:e} by the reference)");
        if kind != "elastic" {
            let f_cell = if kind == "rigid" { "0" } else { "unstable" };
            assert_eq!(row[1..3].to_vec(), [f_cell, "-"], "{what}: no frequency");
            assert_eq!(row[4..7].to_vec(), ["-", "-", "-"], "{what}: no ζ");
            assert!(modal[i].is_null(), "{what}: no modal ζ in the JSON");
            assert_eq!(
                f_study.is_none(),
                kind == "unstable",
                "{what}: a frequency in the JSON"
            );
            continue;
        }
        let f_study = f_study.expect("an elastic mode's frequency");
        let f_ref = w2.sqrt() / (2.0 * PI);
        for (cell, scale, name) in [(&row[1], 1.0, "f"), (&row[2], 2.0 * PI, "ω")] {
            assert_shows(
                &format!("{what} {name}, against the study's JSON"),
                cell,
                scale * f_study,
                0.0,
                FREQUENCY_DIGITS,
            );
            assert_shows(
                &format!("{what} {name}, against the reference"),
                cell,
                scale * f_ref,
                scale * f_half,
                FREQUENCY_DIGITS,
            );
        }
        let zeta = modal[i].as_f64().expect("an elastic mode's modal ζ");
        let zeta_ref = r.modal_zeta[i].expect("an elastic mode's reference ζ");
        assert_shows(
            &format!("{what} modal ζ, against the study's JSON"),
            &row[4],
            zeta,
            0.0,
            ZETA_DIGITS,
        );
        assert_shows(
            &format!("{what} modal ζ, against the reference"),
            &row[4],
            zeta_ref,
            ZETA_ROUND_OFF + 1e-9 * zeta_ref.abs(),
            ZETA_DIGITS,
        );
        // The exact ζ and damped f are those of one pole: an unused one of the study's damped
        // modes, and one of the reference poles.
        let (z_cell, fd_cell) = (&row[5], &row[6]);
        if z_cell == "-" && fd_cell == "-" {
            // A real pole (an overdamped mode) has neither: an unused real one of the study's,
            // and a real one among the reference poles.
            let k = (0..damped.len())
                .find(|&k| !used[k] && damped[k]["damping_ratio"].is_null())
                .unwrap_or_else(|| panic!("{what}: no unused real pole in {damped:?}"));
            used[k] = true;
            assert!(
                r.poles.iter().any(|l| l.im == 0.0 && l.re < 0.0),
                "{what}: no real reference pole in {:?}",
                r.poles
            );
            continue;
        }
        for (cell, digits) in [(z_cell, ZETA_DIGITS), (fd_cell, FREQUENCY_DIGITS)] {
            let s = parse(cell).unwrap_or_else(|e| panic!("{what} exact pole: {e}"));
            assert!(
                s.digits >= digits || s.value == 0.0,
                "{what}: `{cell}` shows fewer than {digits} digits"
            );
        }
        let k = damped
            .iter()
            .enumerate()
            .position(|(k, d)| {
                !used[k]
                    && stands_for(z_cell, d["damping_ratio"].as_f64().unwrap_or(f64::NAN), 0.0)
                    && stands_for(
                        fd_cell,
                        d["damped_frequency_hz"].as_f64().unwrap_or(f64::NAN),
                        0.0,
                    )
            })
            .unwrap_or_else(|| {
                panic!("{what}: ζ {z_cell}, damped f {fd_cell} is no unused pole of {damped:?}")
            });
        used[k] = true;
        assert!(
            r.poles.iter().any(|l| {
                stands_for(z_cell, -l.re / l.norm(), ZETA_ROUND_OFF)
                    && stands_for(fd_cell, l.im.abs() / (2.0 * PI), 1e-12 * l.norm())
            }),
            "{what}: ζ {z_cell}, damped f {fd_cell} is none of the reference poles {:?}",
            r.poles
        );
    }
}

/// Checks every cell of the two comfort tables (a_w, then the unweighted RMS; one row per
/// speed, one column per road class) against the study's JSON and, when given, a reference
/// `(a_w, rms)` per speed and class.
pub fn check_comfort(
    b: &mut Browser,
    json: &Value,
    options: &StudyOptions,
    reference: Option<&dyn Fn(f64, RoadClass) -> (f64, f64)>,
) {
    let comfort = options.comfort.as_ref().expect("a comfort study");
    let tables = b.eval(
        "[...document.querySelectorAll('#comfort table')].map(t => [...t.querySelectorAll('tr')]\
         .map(tr => [...tr.children].map(c => c.textContent)))",
    );
    let tables: Vec<Vec<Vec<String>>> = serde_json::from_value(tables).expect("tables");
    assert_eq!(tables.len(), 2, "weighted and unweighted");
    let names: Vec<String> = ["A", "B", "C", "D", "E", "F", "G", "H"]
        .iter()
        .map(|c| format!("class {c}"))
        .collect();
    for (t, (table, key)) in tables.iter().zip(["weighted_rms", "rms"]).enumerate() {
        let header = &table[0];
        assert_eq!(header.len(), 1 + comfort.classes.len(), "{key}: columns");
        assert_eq!(
            table.len(),
            1 + options.speeds.len(),
            "{key}: a row per speed"
        );
        for (row, &v) in table[1..].iter().zip(&options.speeds) {
            assert_shows(&format!("{key}: speed"), &row[0], v, 0.0, SPEED_DIGITS);
            for (j, &class) in comfort.classes.iter().enumerate() {
                let name = &header[1 + j];
                let letter = name.strip_prefix("class ").expect("a class column");
                assert!(names.contains(name), "{name}");
                let study = json["comfort"]["by_speed"][v.to_string()][letter][key]
                    .as_f64()
                    .unwrap_or_else(|| panic!("{key} at {v} m/s, {name} in the JSON"));
                let what = format!("{key} at {v} m/s on {name}");
                let cell = &row[1 + j];
                assert_shows(
                    &format!("{what}, against the study's JSON"),
                    cell,
                    study,
                    0.0,
                    COMFORT_DIGITS,
                );
                if let Some(f) = reference {
                    let want = f(v, class);
                    let want = if t == 0 { want.0 } else { want.1 };
                    assert_shows(
                        &format!("{what}, against the reference"),
                        cell,
                        want,
                        1e-6 * want,
                        COMFORT_DIGITS,
                    );
                }
            }
        }
    }
}
