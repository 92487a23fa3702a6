//! `POST /api/compute`: the form's values in, the study's results out, as JSON.
//!
//! The request body is one JSON object:
//!
//! ```text
//! {"parameters": {"k_sus": "1.2e5", ...},   // text or numbers, SI; missing ones keep defaults
//!  "step_height": "0.1", "speeds": "1, 5, 10",   // the step case (text, or number / array)
//!  "signal": "y_f"}                             // the step-response signal to plot
//! ```
//!
//! A body that is not such an object (not JSON, a key or parameter name that does not exist, a
//! value that is neither text nor a number) is malformed: `400` with a message. Values that
//! are wrong for the model (not a number, not finite, a mass or moment of inertia that is not
//! positive or a mass matrix that is not positive definite, by [`validate_parameters`] as on
//! the command line; a speed that is not positive) and analyses that fail (an equilibrium that
//! does not converge) give `422` with `field_errors` (by field) and `result_errors` (by result:
//! `equilibrium`, `modes`, `steps`, `general`). Success is `200` with the results (see
//! [`Api::compute`]). Both carry `server_ms`, the time the request took on the server.

use std::time::Instant;

use mbody_core::validate::check_parameter;
use mbody_core::{AnalysisError, Model, Parameters, validate_parameters};
use serde_json::{Map, Value, json};

use super::animate::mode_animation;
use super::http::Response;
use super::{Compute, ServeOptions, WITHOUT_NONLINEAR};
pub(super) use crate::study::display_unit;
use crate::study::kinematics::PLOT_SIZE as KINEMATICS_PLOT;
use crate::study::sensitivity::CHART_WIDTH as SENSITIVITY_CHART;
use crate::study::{
    Nonlinear, PoleNumbers, Study, StudyError, StudyOptions, mode_frequency, mode_kind_name,
    step_plot,
};

/// Most step speeds in one request.
pub const MAX_SPEEDS: usize = 8;

/// The computing side of the server: the model, its default study and how a study is computed.
pub struct Api<'m, M: Model> {
    model: &'m M,
    defaults: StudyOptions,
    compute: Compute<M>,
}

/// A parsed request: parameters and study options, or what is wrong with them.
struct Input<P> {
    params: P,
    options: StudyOptions,
    signal: Option<String>,
    field_errors: Map<String, Value>,
}

/// A malformed request body: the `400` message.
struct Malformed(String);

/// A number from a JSON text or number value: `Ok(Err(message))` when the value is text that
/// is not a finite number, `Err` when it is neither text nor a number.
fn number(v: &Value) -> Result<Result<f64, String>, Malformed> {
    let x = match v {
        Value::Number(x) => x.as_f64().ok_or_else(|| "not a number".to_string()),
        Value::String(s) => match s.trim().parse::<f64>() {
            Ok(x) => Ok(x),
            Err(_) if s.trim().is_empty() => Err("a value is needed".to_string()),
            Err(_) => Err(format!("`{}` is not a number", s.trim())),
        },
        other => {
            return Err(Malformed(format!(
                "a value must be text or a number, got {other}"
            )));
        }
    };
    Ok(x.and_then(|x| {
        if x.is_finite() {
            Ok(x)
        } else {
            Err(format!("{x} is not a finite number"))
        }
    }))
}

/// The speeds of a `"1, 5, 10"` text or a number array.
fn speeds(v: &Value) -> Result<Result<Vec<f64>, String>, Malformed> {
    let items: Vec<Value> = match v {
        Value::String(s) => s
            .split([',', ' ', ';'])
            .filter(|t| !t.trim().is_empty())
            .map(|t| Value::String(t.to_string()))
            .collect(),
        Value::Array(a) => a.clone(),
        Value::Number(_) => vec![v.clone()],
        other => {
            return Err(Malformed(format!(
                "`speeds` must be text or an array of numbers, got {other}"
            )));
        }
    };
    if items.len() > MAX_SPEEDS {
        return Ok(Err(format!(
            "at most {MAX_SPEEDS} speeds, got {}",
            items.len()
        )));
    }
    let mut out = Vec::new();
    for item in &items {
        match number(item)? {
            Ok(x) if x > 0.0 => out.push(x),
            Ok(x) => return Ok(Err(format!("a speed must be positive, got {x} m/s"))),
            Err(e) => return Ok(Err(e)),
        }
    }
    Ok(Ok(out))
}

/// Which result an analysis error concerns.
fn result_of(e: &StudyError) -> &'static str {
    match e {
        StudyError::Analysis(
            AnalysisError::NoConvergence { .. }
            | AnalysisError::LoopEquilibriumNotFound { .. }
            | AnalysisError::SingularStiffness { .. },
        ) => "equilibrium",
        StudyError::Analysis(
            AnalysisError::MassMatrixNotPositiveDefinite { .. }
            | AnalysisError::EigenNoConvergence { .. },
        ) => "modes",
        StudyError::Option(_) => "steps",
        _ => "general",
    }
}

/// The ride comfort of the page: `null` when the study has none or the model no inputs, else
/// the study's `comfort` JSON with the two tables as rows of text.
fn comfort_json(study: &Study) -> Value {
    let Some(c) = study
        .comfort
        .as_ref()
        .filter(|_| !study.info.inputs.is_empty())
    else {
        return Value::Null;
    };
    let mut v = c.to_json();
    for (key, weighted) in [("table", true), ("unweighted", false)] {
        let t = c.table(weighted);
        v[key] = json!({"title": t.title, "header": t.header, "rows": t.rows});
    }
    v
}

/// The parameter sensitivities of the page: the study's `sensitivities` JSON (the same values)
/// with each ranking's tornado chart as SVG (`chart`, `null` for a ranking of no parameter).
fn sensitivities_json(study: &Study) -> Result<Value, String> {
    let s = &study.sensitivities;
    let mut v = s.to_json(&study.info, &study.parameters, &study.modes);
    if let Some(rankings) = v["rankings"].as_array_mut() {
        for (json, r) in rankings.iter_mut().zip(&s.rankings) {
            let title = s.title(&study.modes, r);
            json["chart"] = match s.chart(&study.info, &title, r) {
                Some(c) => Value::String(
                    c.to_svg(SENSITIVITY_CHART)
                        .map_err(|e| format!("sensitivity chart `{title}`: {e}"))?
                        .finish(),
                ),
                None => Value::Null,
            };
        }
    }
    Ok(v)
}

/// The suspension kinematics of the page: `null` when the study has none, else the reason it
/// was not computed, or its sentences, its table as rows of text and its plots as SVG.
fn kinematics_json(study: &Study) -> Result<Value, String> {
    let Some(k) = &study.kinematics else {
        return Ok(Value::Null);
    };
    let Some(c) = &k.curves else {
        return Ok(json!({ "not_computed": k.not_computed }));
    };
    let t = c.table();
    let mut plots = Vec::new();
    for (_, caption, plot) in c.plots() {
        let svg = plot
            .to_svg(KINEMATICS_PLOT.0, KINEMATICS_PLOT.1)
            .map_err(|e| format!("kinematic plot `{}`: {e}", plot.title))?;
        plots.push(json!({ "svg": svg.finish(), "caption": caption }));
    }
    Ok(json!({
        "not_computed": Value::Null,
        "sentences": c.sentences(),
        "table": {"title": t.title, "header": t.header, "rows": t.rows},
        "plots": plots,
    }))
}

impl<'m, M: Model> Api<'m, M> {
    /// The API of `model` with the default study of `options` (without the nonlinear
    /// simulation unless [`ServeOptions::nonlinear`] asks for it), computed by `compute`.
    pub fn new(model: &'m M, options: &ServeOptions, compute: Compute<M>) -> Self {
        let mut defaults = options.study.clone();
        if !options.nonlinear && defaults.step.nonlinear == Nonlinear::Simulate {
            defaults.step.nonlinear = Nonlinear::LeftOut(WITHOUT_NONLINEAR.into());
        }
        Api {
            model,
            defaults,
            compute,
        }
    }

    /// Parses a request body (see the module docs).
    fn parse(&self, body: &[u8]) -> Result<Input<M::Params>, Malformed> {
        let info = self.model.info();
        let value: Value = serde_json::from_slice(body)
            .map_err(|e| Malformed(format!("the request body is not JSON: {e}")))?;
        let Value::Object(object) = value else {
            return Err(Malformed("the request body must be a JSON object".into()));
        };
        let mut input = Input {
            params: self.model.params(),
            options: self.defaults.clone(),
            signal: None,
            field_errors: Map::new(),
        };
        for (key, v) in &object {
            match key.as_str() {
                "parameters" => {
                    let Value::Object(given) = v else {
                        return Err(Malformed("`parameters` must be an object".into()));
                    };
                    for (name, v) in given {
                        let Some(k) = info.params.iter().position(|s| s.name == *name) else {
                            let valid: Vec<&str> =
                                info.params.iter().map(|s| s.name.as_str()).collect();
                            return Err(Malformed(format!(
                                "no parameter is named `{name}`; the parameters are: {}",
                                valid.join(", ")
                            )));
                        };
                        let checked = number(v)?.and_then(|x| {
                            check_parameter(info, k, x)
                                .map(|()| x)
                                .map_err(|e| e.to_string())
                        });
                        match checked
                            .and_then(|x| input.params.set(name, x).map_err(|e| e.to_string()))
                        {
                            Ok(()) => {}
                            Err(e) => {
                                input.field_errors.insert(name.clone(), Value::String(e));
                            }
                        }
                    }
                }
                "step_height" => match number(v)? {
                    Ok(h) => input.options.step_height = h,
                    Err(e) => {
                        input.field_errors.insert(key.clone(), Value::String(e));
                    }
                },
                "speeds" => match speeds(v)? {
                    Ok(s) => input.options.speeds = s,
                    Err(e) => {
                        input.field_errors.insert(key.clone(), Value::String(e));
                    }
                },
                "signal" => match v {
                    Value::String(s) => input.signal = Some(s.clone()),
                    Value::Null => {}
                    other => {
                        return Err(Malformed(format!("`signal` must be text, got {other}")));
                    }
                },
                other => {
                    return Err(Malformed(format!(
                        "unknown key `{other}`; the keys are parameters, step_height, speeds, \
                         signal"
                    )));
                }
            }
        }
        Ok(input)
    }

    /// Answers one compute request (see the module docs). The `200` body holds `equilibrium`,
    /// `stability`, `modes` (with modal and exact damping ratios), `animations` (one SVG per
    /// mode), `configuration` (SVG), `steps` and `server_ms`.
    pub fn compute(&self, body: &[u8]) -> Response {
        let start = Instant::now();
        let ms = |start: Instant| start.elapsed().as_secs_f64() * 1e3;
        let input = match self.parse(body) {
            Ok(i) => i,
            Err(Malformed(m)) => {
                return Response::json(400, &json!({ "error": m, "server_ms": ms(start) }));
            }
        };
        let failure = |fields: Map<String, Value>, results: Map<String, Value>| {
            Response::json(
                422,
                &json!({
                    "ok": false,
                    "field_errors": fields,
                    "result_errors": results,
                    "server_ms": ms(start),
                }),
            )
        };
        if !input.field_errors.is_empty() {
            return failure(input.field_errors, Map::new());
        }
        if let Err(e) = validate_parameters(self.model, &input.params) {
            // The same check as the command line's: by field where it names a parameter.
            let (mut fields, mut results) = (Map::new(), Map::new());
            match &e {
                AnalysisError::NonPhysicalParameter { name, .. } => {
                    fields.insert(name.to_string(), Value::String(e.to_string()));
                }
                AnalysisError::NotFinite { name, .. } => {
                    fields.insert(name.clone(), Value::String(e.to_string()));
                }
                _ => {
                    results.insert("modes".into(), Value::String(e.to_string()));
                }
            }
            return failure(fields, results);
        }
        let study = match (self.compute)(self.model, &input.params, &input.options) {
            Ok(s) => s,
            Err(e) => {
                let mut results = Map::new();
                results.insert(result_of(&e).into(), Value::String(e.to_string()));
                return failure(Map::new(), results);
            }
        };
        let analyses_ms = ms(start);
        let mut out = match self.results(&input.params, &study, input.signal.as_deref()) {
            Ok(v) => v,
            Err(e) => {
                let mut results = Map::new();
                results.insert("general".into(), Value::String(e));
                return failure(Map::new(), results);
            }
        };
        out["analyses_ms"] = json!(analyses_ms);
        out["server_ms"] = json!(ms(start));
        Response::json(200, &out)
    }

    /// The results of a study as JSON.
    fn results(&self, p: &M::Params, study: &Study, signal: Option<&str>) -> Result<Value, String> {
        let info = &study.info;
        let eq = &study.equilibrium;
        let coordinates: Vec<Value> = info
            .coordinates
            .iter()
            .zip(&eq.q)
            .map(|(c, q)| {
                json!({
                    "name": c.name,
                    "unit": display_unit(c),
                    "doc": c.doc,
                    "value": q,
                    "reference": c.default,
                    "pinned": eq.pinned.iter().any(|pc| pc.name == c.name),
                })
            })
            .collect();
        let words = study.stability_words();
        let mut modes = Vec::new();
        let mut animations = Vec::new();
        for (r, m) in study.modes.modes.iter().enumerate() {
            let kind = mode_kind_name(m.kind);
            let shares = &study.energy_shares[r];
            let mut top: Vec<(usize, f64)> = shares.iter().copied().enumerate().collect();
            top.sort_by(|a, b| b.1.total_cmp(&a.1));
            let energy: Vec<Value> = top
                .iter()
                .take(3)
                .filter(|(_, s)| *s > 0.05)
                .map(|(i, s)| json!({ "coordinate": info.coordinates[*i].name, "share": s }))
                .collect();
            let moves: Vec<Value> = m
                .direction
                .components
                .iter()
                .take(3)
                .map(|(name, v)| json!({ "coordinate": name, "component": v }))
                .collect();
            let exact = study.shapes.pole_of(r).map(|l| {
                let n = PoleNumbers::of(l);
                json!({
                    "kind": n.kind.name(),
                    "re": l.re,
                    "im": l.im,
                    "zeta": n.damping_ratio,
                    "damped_frequency_hz": n.damped_frequency_hz,
                    "time_constant_s": n.time_constant_s,
                })
            });
            modes.push(json!({
                "number": r + 1,
                "kind": kind,
                "frequency_hz": mode_frequency(m.kind, m.frequency_hz),
                "omega": mode_frequency(m.kind, m.omega),
                "modal_zeta": m.damping_ratio,
                "exact": exact,
                "energy": energy,
                "moves": moves,
            }));
            let title = crate::study::mode_title(r, m);
            animations.push(
                mode_animation(self.model, p, &eq.q, &m.shape, &title)
                    .map_err(|e| format!("mode {}: {e}", r + 1))?,
            );
        }
        let configuration = study
            .figures
            .iter()
            .find(|f| f.0 == "configuration")
            .map(|f| f.2.finish());
        Ok(json!({
            "ok": true,
            "model": info.name,
            "equilibrium": {
                "coordinates": coordinates,
                "iterations": eq.iterations,
                "residual": eq.residual,
            },
            "stability": {
                "stable": study.is_stable(),
                "on_ground": eq.on_ground(),
                "ground": eq.ground_note(),
                "unstable": study.unstable_reason(),
                "static": words.statics,
                "dynamic": words.dynamics,
                "non_proportionality": study.modes.non_proportionality,
            },
            "modes": modes,
            "animations": animations,
            "configuration": configuration,
            "steps": self.steps_json(study, signal)?,
            "comfort": comfort_json(study),
            "kinematics": kinematics_json(study)?,
            "sensitivities": sensitivities_json(study)?,
        }))
    }

    /// The step cases and, for the chosen signal, one plot per computed case.
    fn steps_json(&self, study: &Study, signal: Option<&str>) -> Result<Value, String> {
        let mut signals: Vec<&str> = Vec::new();
        for h in study.steps.iter().flat_map(|c| &c.histories) {
            for (name, _) in &h.signals {
                if !signals.contains(&name.as_str()) {
                    signals.push(name);
                }
            }
        }
        let chosen = signal
            .filter(|s| signals.contains(s))
            .or(signals.first().copied());
        let mut cases = Vec::new();
        for case in &study.steps {
            let mut plot = Value::Null;
            if let Some(name) = chosen.filter(|_| !case.histories.is_empty()) {
                // The SVG keeps at most four points per pixel column of a series.
                let p = step_plot(case, name);
                plot = Value::String(
                    p.to_svg(640.0, 320.0)
                        .map_err(|e| format!("step plot at {} m/s: {e}", case.speed))?
                        .finish(),
                );
            }
            let mut warnings: Vec<String> = Vec::new();
            let mut notes: Vec<String> = Vec::new();
            let a = &case.analysis;
            notes.extend(a.not_computed.iter().map(|w| format!("Not computed: {w}.")));
            if let Some(nl) = &a.nonlinear {
                warnings.push(study.validity_sentence(case, nl));
            }
            warnings.extend(
                case.histories
                    .iter()
                    .flat_map(|h| h.warnings.iter().map(move |w| format!("{}: {w}", h.label))),
            );
            cases.push(json!({
                "speed": case.speed,
                "height": case.height,
                "delay": case.delay,
                "computed": !case.histories.is_empty(),
                "plot": plot,
                "warnings": warnings,
                "notes": notes,
            }));
        }
        Ok(json!({
            "applies": !study.info.inputs.is_empty(),
            "signals": signals,
            "signal": chosen,
            "cases": cases,
            "comparison": study.step_comparison(),
        }))
    }
}
