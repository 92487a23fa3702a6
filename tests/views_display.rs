//! The text of results (`mbody_core::display`): every number that `Display` prints for an
//! equilibrium, undamped modes, damped poles and the stability verdicts is read back from the
//! text and compared with the value it shows, to half a unit of its last shown digit, and with
//! independent references where there are closed forms (the quarter car's two frequencies from
//! its 2 × 2 eigenproblem). Unstable and overdamped poles are said so; units come from the
//! model's symbols (`rad` for an angle coordinate, `N m/rad` for a torsion stiffness).

use mbody::core::display::{force_unit, significant, unit};
use mbody::core::{
    DynamicVerdict, EquilibriumOptions, Linearization, ModeKind, Model, Parameters, StaticVerdict,
    damped_mode_shapes, damped_modes, dynamic_stability, find_equilibrium, static_stability,
    undamped_modes,
};
use mbody_compiler::EvaluatedModel;

fn model(file: &str) -> EvaluatedModel {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("models")
        .join(file);
    EvaluatedModel::compile(&std::fs::read_to_string(path).expect("model text")).expect("compiles")
}

/// The place value of the last digit of a number's text (`0.0123` → 1e-4, `1.50e-7` → 1e-9).
fn last_place(text: &str) -> f64 {
    let (mantissa, exponent) = match text.split_once('e') {
        Some((m, e)) => (m, e.parse::<i32>().expect("exponent")),
        None => (text, 0),
    };
    let decimals = mantissa.split_once('.').map_or(0, |(_, f)| f.len()) as i32;
    10f64.powi(exponent - decimals)
}

/// Significant digits in a number's text.
fn shown_digits(text: &str) -> usize {
    let mantissa = text.split('e').next().unwrap_or("");
    let digits: String = mantissa.chars().filter(char::is_ascii_digit).collect();
    digits.trim_start_matches('0').len().max(1)
}

/// Asserts that `text` shows `value` with at least `digits` significant digits, correctly
/// rounded (within half its last place, and a rounding error of the reading).
fn assert_shows(what: &str, text: &str, value: f64, digits: usize) {
    let shown: f64 = text
        .parse()
        .unwrap_or_else(|_| panic!("{what}: `{text}` is not a number"));
    let half = 0.5 * last_place(text);
    assert!(
        (shown - value).abs() <= half * (1.0 + 1e-9) + 1e-15 * value.abs(),
        "{what}: `{text}` does not show {value:e}"
    );
    if value != 0.0 {
        assert!(
            shown_digits(text) >= digits,
            "{what}: `{text}` has fewer than {digits} digits"
        );
    }
}

/// The words of the row of `table` whose first word is `key`.
fn row<'a>(table: &'a str, key: &str) -> Vec<&'a str> {
    table
        .lines()
        .map(|l| l.split_whitespace().collect::<Vec<_>>())
        .find(|w| w.first() == Some(&key))
        .unwrap_or_else(|| panic!("no row `{key}` in\n{table}"))
}

#[test]
fn the_quarter_car_prints_its_equilibrium_and_modes() {
    let qc = model("quarter_car.mbd");
    let p = qc.params();
    let eq = find_equilibrium(&qc, &p, &EquilibriumOptions::default()).unwrap();
    let text = eq.with_units(qc.info()).to_string();
    for (i, name) in eq.coordinates.iter().enumerate() {
        let w = row(&text, name);
        assert_eq!(w[1], "=", "{text}");
        assert_shows(name, w[2], eq.q[i], 6);
        assert_eq!(w[3], "m", "{name} is a length: {text}");
    }
    let residual = text
        .split("residual |∂V/∂q| ")
        .nth(1)
        .and_then(|r| r.split_whitespace().next())
        .expect("the residual");
    assert_shows("residual", residual, eq.residual, 3);
    assert!(text.contains(&format!("after {} Newton", eq.iterations)));
    // Without units, the same numbers; with a precision, that many digits.
    let plain = eq.to_string();
    assert_eq!(row(&plain, "z_s").len(), 3, "{plain}");
    let precise = format!("{:.10}", eq.with_units(qc.info()));
    assert_shows("z_s", row(&precise, "z_s")[2], eq.q[0], 10);

    let lin = Linearization::at_equilibrium(&qc, &p, &eq).unwrap();
    let modes = undamped_modes(&lin).unwrap();
    let table = modes.to_string();
    // The closed form: det(K − ω² M) = 0 with M = diag(m_s, m_u), K = [[k_s, −k_s], [−k_s,
    // k_s + k_t]] (the tire closed at rest).
    let v = |n: &str| p.get(n).unwrap();
    let (ms, mu, ks, kt) = (v("m_s"), v("m_u"), v("k_s"), v("k_t"));
    let b = ks * mu + (ks + kt) * ms;
    let disc = (b * b - 4.0 * ms * mu * ks * kt).sqrt();
    let w2 = [(b - disc) / (2.0 * ms * mu), (b + disc) / (2.0 * ms * mu)];
    for (r, m) in modes.modes.iter().enumerate() {
        let w = row(&table, &(r + 1).to_string());
        assert_eq!(w[1], "elastic");
        let closed_hz = w2[r].sqrt() / std::f64::consts::TAU;
        assert_shows("f", w[2], m.frequency_hz, 6);
        assert_shows("f (closed form)", w[2], closed_hz, 6);
        assert_shows("ω", w[3], w2[r].sqrt(), 6);
        assert_shows("ζ", w[4], m.damping_ratio.unwrap(), 3);
        assert_eq!(w[5], m.direction.components[0].0);
    }

    let damped = damped_modes(&lin).unwrap();
    let poles = damped.to_string();
    for (k, pole) in damped.oscillatory.iter().enumerate() {
        let w = row(&poles, &(k + 1).to_string());
        // `re ± imi ζ f_d f_n`
        assert_eq!(w[2], "±", "{poles}");
        assert_shows("Re λ", w[1], pole.eigenvalue.re, 6);
        assert_shows("Im λ", w[3].trim_end_matches('i'), pole.eigenvalue.im, 6);
        assert_shows("ζ", w[4], -pole.eigenvalue.re / pole.eigenvalue.norm(), 3);
        assert_shows("f_d", w[5], pole.eigenvalue.im / std::f64::consts::TAU, 6);
        assert_shows(
            "f_n",
            w[6],
            pole.eigenvalue.norm() / std::f64::consts::TAU,
            6,
        );
        assert_eq!(w.len(), 7, "a decaying pair has no note: {poles}");
    }
    let shapes = damped_mode_shapes(&lin, &modes, &damped).unwrap();
    let shape_table = shapes.to_string();
    for (k, s) in shapes.modes.iter().enumerate() {
        let w = row(&shape_table, &(k + 1).to_string());
        assert_shows("Re λ", w[1], s.eigenvalue.re, 6);
        let paired = s.paired_mode.expect("paired") + 1;
        assert_eq!(w[w.len() - 2], paired.to_string(), "{shape_table}");
        assert_shows("MAC", w[w.len() - 1].trim_matches(['(', ')']), s.mac, 3);
    }

    let verdict = static_stability(&lin).unwrap();
    assert_eq!(verdict.verdict, StaticVerdict::Stable);
    let text = verdict.to_string();
    assert!(text.starts_with("statically stable"), "{text}");
    let values: Vec<&str> = text.split("(SI): ").nth(1).unwrap().split(", ").collect();
    assert_eq!(values.len(), verdict.eigenvalues.len());
    for (t, &l) in values.iter().zip(&verdict.eigenvalues) {
        assert_shows("eigenvalue of K", t.trim(), l, 6);
    }
    let dynamic = dynamic_stability(&lin).unwrap();
    let text = dynamic.to_string();
    assert!(text.starts_with("asymptotically stable"), "{text}");
    let largest = text
        .split("poles: ")
        .nth(1)
        .unwrap()
        .split(' ')
        .next()
        .unwrap();
    assert_shows("max Re", largest, dynamic.max_real_part, 6);
}

#[test]
fn an_overdamped_pole_is_said_so() {
    let qc = model("quarter_car.mbd");
    let mut p = qc.params();
    // A damper far stronger than critical: the body's motion on the suspension has real poles.
    p.set("c_s", 1e6).unwrap();
    let eq = find_equilibrium(&qc, &p, &EquilibriumOptions::default()).unwrap();
    let lin = Linearization::at_equilibrium(&qc, &p, &eq).unwrap();
    let damped = damped_modes(&lin).unwrap();
    assert!(!damped.overdamped.is_empty());
    let text = damped.to_string();
    let rows: Vec<Vec<&str>> = text
        .lines()
        .map(|l| l.split_whitespace().collect::<Vec<_>>())
        .filter(|w| w.last() == Some(&"overdamped"))
        .collect();
    assert_eq!(rows.len(), damped.overdamped.len(), "{text}");
    for (w, &re) in rows.iter().zip(&damped.overdamped) {
        assert!(re < 0.0);
        assert_shows("real pole", w[1], re, 6);
        assert_shows("ζ of a decaying real pole", w[2], 1.0, 3);
        assert_eq!(w[3], "-", "no damped frequency: {text}");
        assert_shows("f_n", w[4], re.abs() / std::f64::consts::TAU, 6);
    }
}

#[test]
fn the_inverted_cart_pendulum_is_unstable_in_every_text() {
    let cart = model("cart_pendulum_inverted.mbd");
    let p = cart.params();
    let eq = find_equilibrium(&cart, &p, &EquilibriumOptions::default()).unwrap();
    let text = eq.with_units(cart.info()).to_string();
    assert_eq!(row(&text, "th")[3], "rad", "an angle in rad: {text}");
    assert_eq!(row(&text, "x")[3], "m", "{text}");
    let lin = Linearization::at_equilibrium(&cart, &p, &eq).unwrap();
    let modes = undamped_modes(&lin).unwrap();
    let table = modes.to_string();
    let (r, m) = modes
        .modes
        .iter()
        .enumerate()
        .find(|(_, m)| m.kind == ModeKind::Unstable)
        .expect("a divergent mode");
    let w = row(&table, &(r + 1).to_string());
    assert_eq!(w[1], "UNSTABLE", "{table}");
    let omega2 = table
        .lines()
        .find(|l| l.contains("ω² = "))
        .and_then(|l| l.split("ω² = ").nth(1))
        .and_then(|l| l.split_whitespace().next())
        .expect("ω² of the divergent mode");
    assert_shows("ω²", omega2, m.omega_squared, 6);
    assert!(m.omega_squared < 0.0);

    let verdict = static_stability(&lin).unwrap();
    let StaticVerdict::Unstable { negative, .. } = verdict.verdict else {
        panic!("unstable: {verdict}");
    };
    assert!(verdict.to_string().starts_with(&format!(
        "statically UNSTABLE: K has {negative} negative eigenvalue(s)"
    )));
    let dynamic = dynamic_stability(&lin).unwrap();
    let DynamicVerdict::Unstable { pole } = dynamic.verdict else {
        panic!("unstable: {dynamic}");
    };
    let text = dynamic.to_string();
    let shown = text
        .split("the pole ")
        .nth(1)
        .and_then(|t| t.split_whitespace().next())
        .expect("the pole");
    assert_shows("unstable pole", shown, pole.re, 6);
    assert!(pole.re > 0.0);
    let damped = damped_modes(&lin).unwrap();
    let poles = damped.to_string();
    let growing = poles.lines().filter(|l| l.contains("UNSTABLE")).count();
    let positive = damped.overdamped.iter().filter(|&&r| r > 0.0).count()
        + damped
            .oscillatory
            .iter()
            .filter(|p| p.eigenvalue.re > 0.0)
            .count();
    assert!(positive > 0);
    assert_eq!(growing, positive, "{poles}");
}

#[test]
fn the_pinned_mud_bike_shows_its_pin_and_angles_per_radian() {
    let bike = model("mudbike.mbd");
    let p = bike.params();
    let eq = find_equilibrium(&bike, &p, &EquilibriumOptions::default().pin("th_tF")).unwrap();
    let text = eq.with_units(bike.info()).to_string();
    let pin = &eq.pinned[0];
    let w = row(&text, "th_tF");
    assert_shows("pinned value", w[2], pin.value, 6);
    assert_eq!(w[3], "rad");
    assert_eq!(w[4], "(pinned;", "{text}");
    assert_shows("pin residual", w[8], pin.residual, 3);
    assert_eq!(w[9].trim_end_matches(')'), "N", "{text}");
    assert_eq!(w[10].trim_end_matches(')'), "m", "a moment: {text}");
    for (i, c) in bike.info().coordinates.iter().enumerate() {
        let w = row(&text, &c.name);
        assert_shows(&c.name, w[2], eq.q[i], 6);
        let expected = if c.unit == "rad" { "rad" } else { "m" };
        assert_eq!(w[3], expected, "{text}");
    }
    // A torsion stiffness per radian, not J; its generalized force a moment.
    let hip = bike
        .info()
        .params
        .iter()
        .find(|s| s.unit.contains("rad") && s.si_unit == "J");
    if let Some(hip) = hip {
        assert_eq!(unit(hip), "N m/rad");
    }
    let th = &bike.info().coordinates[bike.info().coordinate_index("th_f").unwrap()];
    assert_eq!(unit(th), "rad");
    assert_eq!(force_unit(th), "N m");
}

#[test]
fn significant_reads_back_on_many_values() {
    let mut x = 1.234_567_890_123e-12_f64;
    while x < 1e15 {
        for v in [x, -x, x * 0.999_999_9, x * 1.000_000_5] {
            for digits in 1..=9 {
                let text = significant(v, digits);
                assert_shows("significant", &text, v, digits);
            }
        }
        x *= 3.7;
    }
}
