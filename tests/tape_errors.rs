//! The evaluated model on bad input: broken model text gives the compiler's located diagnostics
//! (never a panic), and bad parameters are refused with what would be right.

use mbody::core::validate::ParamKind;
use mbody::core::{AnalysisError, Model, ParamError, Parameters, State, validate_parameters};
use mbody_compiler::{EvaluatedModel, Function, Scratch, line_col};

const FILE: &str = "quarter_car.mbd";

fn quarter_car() -> String {
    let path = format!("{}/models/{FILE}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// `text` with the first `from` replaced by `to`, and the (line, column) where `to` starts.
fn edit(text: &str, from: &str, to: &str) -> (String, (usize, usize)) {
    let at = text
        .find(from)
        .unwrap_or_else(|| panic!("`{from}` not in the text"));
    let edited = format!("{}{to}{}", &text[..at], &text[at + from.len()..]);
    let before = &edited[..at];
    let line = before.matches('\n').count() + 1;
    let col = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
    (edited, (line, col))
}

fn errors(text: &str) -> Vec<mbody_compiler::Diagnostic> {
    match EvaluatedModel::compile(text) {
        Ok(_) => panic!("a broken model compiled"),
        Err(e) => e,
    }
}

#[test]
fn an_unknown_unit_is_located() {
    let (text, (line, col)) = edit(
        &quarter_car(),
        "N/m    \"suspension stiffness\"",
        "furlong \"x\"",
    );
    let errs = errors(&text);
    let e = errs
        .iter()
        .find(|e| e.message.contains("furlong"))
        .expect("an error naming the unit");
    assert_eq!(line_col(&text, e.span.start), (line, col));
    let shown = e.render(FILE, &text);
    assert!(
        shown.starts_with(&format!("{FILE}:{line}:{col}: ")),
        "{shown}"
    );
    assert!(shown.contains("param k_s = 20e3  furlong"), "{shown}");
}

#[test]
fn an_unknown_name_is_located() {
    let (text, (line, col)) = edit(&quarter_car(), "mass m_s", "mass m_x");
    let errs = errors(&text);
    let e = errs
        .iter()
        .find(|e| e.message.contains("m_x"))
        .expect("an error naming `m_x`");
    assert_eq!(line_col(&text, e.span.start), (line, col + "mass ".len()));
}

#[test]
fn a_syntax_error_is_located_inside_the_text() {
    let (text, _) = edit(&quarter_car(), "pose free(0, z_s)", "pose free(0, z_s");
    let errs = errors(&text);
    let lines = text.lines().count();
    for e in &errs {
        assert!(
            e.span.start <= e.span.end && e.span.end <= text.len(),
            "{e:?}"
        );
        let (line, _) = line_col(&text, e.span.start);
        assert!((1..=lines).contains(&line), "{e:?}");
        assert!(
            e.render(FILE, &text)
                .starts_with(&format!("{FILE}:{line}:"))
        );
    }
}

/// Every prefix of the mud bike's text, cut at a character boundary every few bytes: compiled
/// tapes or located errors, never a panic; whatever compiles evaluates.
#[test]
fn every_truncation_of_the_mud_bike_is_answered() {
    let path = format!("{}/models/mudbike.mbd", env!("CARGO_MANIFEST_DIR"));
    let full = std::fs::read_to_string(path).unwrap();
    let mut scratch = Scratch::default();
    for cut in (0..full.len())
        .step_by(41)
        .filter(|&c| full.is_char_boundary(c))
    {
        let text = &full[..cut];
        match EvaluatedModel::compile(text) {
            Ok(m) => {
                let q: Vec<f64> = m.info().coordinates.iter().map(|c| c.default).collect();
                let mut out = vec![0.0; m.output_len(Function::MassMatrix)];
                m.mass_matrix(
                    &m.params(),
                    &State::configuration(&q),
                    &mut scratch,
                    &mut out,
                )
                .unwrap();
            }
            Err(errs) => {
                assert!(!errs.is_empty(), "cut at {cut}: no diagnostic");
                for e in &errs {
                    assert!(e.span.end <= text.len(), "cut at {cut}: {e:?}");
                    let shown = e.render("mudbike.mbd", text);
                    let (line, col) = line_col(text, e.span.start);
                    assert!(shown.starts_with(&format!("mudbike.mbd:{line}:{col}: ")));
                }
            }
        }
    }
    assert!(EvaluatedModel::compile(&full).is_ok());
}

#[test]
fn bad_parameters_are_refused() {
    let m = EvaluatedModel::compile(&quarter_car()).unwrap();
    let mut p = m.params();
    assert_eq!(p.get("k_s"), Ok(20e3));
    match p.set("k_z", 1.0) {
        Err(ParamError::Unknown { name, valid }) => {
            assert_eq!(name, "k_z");
            let names: Vec<String> = m.info().params.iter().map(|v| v.name.clone()).collect();
            assert_eq!(valid, names);
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        p.set("k_s", f64::NAN),
        Err(ParamError::NotFinite { .. })
    ));
    assert!(matches!(
        p.set("k_s", f64::INFINITY),
        Err(ParamError::NotFinite { .. })
    ));
    assert_eq!(p.get("k_s"), Ok(20e3), "a refused value changes nothing");
    p.set("k_s", 25e3).unwrap();
    assert_eq!(p.get("k_s"), Ok(25e3));
    assert!(
        ParamError::Unknown {
            name: "k_z".into(),
            valid: vec!["k_s".into()]
        }
        .to_string()
        .contains("k_s")
    );
}

fn model_file(file: &str) -> EvaluatedModel {
    let path = format!("{}/models/{file}", env!("CARGO_MANIFEST_DIR"));
    EvaluatedModel::compile(&std::fs::read_to_string(&path).unwrap()).unwrap()
}

/// The parameter kinds that the zoo's declarations fix, by name.
fn kinds(m: &EvaluatedModel) -> Vec<(String, Option<ParamKind>)> {
    let info = m.info();
    (0..info.params.len())
        .map(|k| (info.params[k].name.clone(), info.param_kind(k)))
        .collect()
}

/// What the spring, damper, contact and body declarations make of the parameters: the quarter
/// car's stiffnesses and dampings (the tire's through its contact law's units), its masses, and
/// nothing for lengths or gravity; the mud bike's ring, torsion and cubic contact stiffness.
#[test]
fn the_declarations_say_what_a_parameter_is() {
    use ParamKind::*;
    let qc = model_file("quarter_car.mbd");
    let want = [
        ("m_s", Some(Mass)),
        ("m_u", Some(Mass)),
        ("k_s", Some(Stiffness)),
        ("c_s", Some(Damping)),
        ("k_t", Some(Stiffness)),
        ("c_t", Some(Damping)),
        ("L_s", None),
        ("r", None),
        ("g", None),
    ];
    let got = kinds(&qc);
    assert_eq!(got.len(), want.len());
    for ((name, kind), (wn, wk)) in got.iter().zip(want) {
        assert_eq!((name.as_str(), *kind), (wn, wk));
    }
    let mb = kinds(&model_file("mudbike.mbd"));
    let kind = |n: &str| mb.iter().find(|(m, _)| m == n).unwrap().1;
    for n in ["k_tire", "k_pel", "k_cont0", "k_cont2", "k_sus", "k_arm"] {
        assert_eq!(kind(n), Some(Stiffness), "{n}");
    }
    for n in ["c_cont", "c_sus", "c_arm"] {
        assert_eq!(kind(n), Some(Damping), "{n}");
    }
    for n in ["X4", "Y4", "r_tire"] {
        assert_eq!(kind(n), None, "{n}");
    }
}

/// A negative stiffness or damping and a non-positive mass are refused on every zoo model that
/// has them, naming the parameter and the value; zero stiffness and damping are accepted.
#[test]
fn validation_refuses_the_sign_the_physics_excludes() {
    let dir = format!("{}/models", env!("CARGO_MANIFEST_DIR"));
    let mut checked = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let file = entry.unwrap().file_name().to_string_lossy().into_owned();
        let m = model_file(&file);
        assert!(validate_parameters(&m, &m.params()).is_ok(), "{file}");
        for (k, (name, kind)) in kinds(&m).into_iter().enumerate() {
            let Some(kind) = kind else { continue };
            let bad = if matches!(kind, ParamKind::Mass | ParamKind::Inertia) {
                0.0
            } else {
                -1.0
            };
            let mut p = m.params();
            p.set(&name, bad).unwrap();
            match validate_parameters(&m, &p) {
                Err(AnalysisError::NonPhysicalParameter {
                    name: n,
                    value,
                    requirement,
                    ..
                }) => {
                    assert_eq!((n.as_str(), value), (name.as_str(), bad), "{file}");
                    assert_eq!(requirement, kind.requirement());
                }
                other => panic!("{file}: {name} = {bad}: {other:?}"),
            }
            if matches!(kind, ParamKind::Stiffness | ParamKind::Damping) {
                p.set(&name, 0.0).unwrap();
                assert!(
                    validate_parameters(&m, &p).is_ok(),
                    "{file}: {name} = 0 is a physical value"
                );
            }
            assert_eq!(m.info().param_kinds[k], Some(kind));
            checked += 1;
        }
    }
    assert!(checked >= 30, "{checked} parameters with a sign rule");
    let e = AnalysisError::NonPhysicalParameter {
        name: "k_s".into(),
        value: -1.0,
        unit: "N/m".into(),
        requirement: ParamKind::Stiffness.requirement(),
    };
    let text = e.to_string();
    assert!(
        text.contains("k_s") && text.contains("-1") && text.contains("must not be negative"),
        "{text}"
    );
}

/// A declared range still applies on top of the sign rule.
#[test]
fn a_declared_range_still_applies() {
    let text = quarter_car().replacen(
        "param k_s = 20e3  N/m ",
        "param k_s = 20e3  N/m in [1e4, 5e4] ",
        1,
    );
    assert!(text.contains("in [1e4, 5e4]"));
    let m = EvaluatedModel::compile(&text).unwrap();
    let mut p = m.params();
    p.set("k_s", 6e4).unwrap();
    assert!(matches!(
        validate_parameters(&m, &p),
        Err(AnalysisError::OutOfRange { name, .. }) if name == "k_s"
    ));
    p.set("k_s", -1.0).unwrap();
    assert!(validate_parameters(&m, &p).is_err());
    p.set("k_s", 3e4).unwrap();
    assert!(validate_parameters(&m, &p).is_ok());
}
