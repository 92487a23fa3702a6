//! The page: HTML built from the model's metadata, and its script and style sheet (compiled in
//! from `page.js` and `page.css` beside this file; written for this project, no library).
//!
//! The form has one field per parameter, grouped by kind of quantity (masses and inertias,
//! lengths, angles, stiffnesses, damping, accelerations, others; declaration order inside a
//! group), each with its name, SI unit, doc and default, and an error slot. When the model has
//! inputs, a step-case group holds the step height and the speeds. The result sections are
//! empty slots that the script fills from `POST /api/compute`; the ride-comfort section is
//! there when the model has inputs and the study options name a comfort point, the
//! suspension-kinematics section when they ask for a kinematic sweep; the parameter-sensitivity
//! section is always there (the study always ranks them, or says why not). A hidden
//! section above the results holds the errors of a live model's files when it has them.

use mbody_core::{ModelInfo, Symbol};

use super::api::display_unit;
use crate::report::svg::escape;
use crate::study::StudyOptions;

/// The page's script.
pub const SCRIPT: &str = include_str!("page.js");
/// The page's style sheet.
pub const STYLE: &str = include_str!("page.css");
/// The page's content security policy: its own script and style only.
pub const CSP: &str = "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self'; \
                       connect-src 'self'; base-uri 'none'; form-action 'none'; \
                       frame-ancestors 'none'";

/// The parameter groups in page order.
const GROUPS: [&str; 7] = [
    "Masses and inertias",
    "Lengths and positions",
    "Angles",
    "Stiffnesses",
    "Damping",
    "Accelerations",
    "Other",
];

/// The group of a parameter, from its unit.
fn group(s: &Symbol) -> &'static str {
    match (s.si_unit.trim(), s.unit.trim()) {
        ("kg" | "kg m^2", _) => GROUPS[0],
        ("m", _) => GROUPS[1],
        ("1", "rad" | "deg") => GROUPS[2],
        ("N/m" | "N/m^2" | "N/m^3" | "J", _) => GROUPS[3],
        ("N s/m" | "N m s" | "kg/s", _) => GROUPS[4],
        ("m/s^2", _) => GROUPS[5],
        _ => GROUPS[6],
    }
}

/// One labelled text field with its unit, doc, default and error slot.
fn field(id: &str, label: &str, unit: &str, doc: &str, value: &str, kind: &str) -> String {
    let (id, label, unit, doc, value) = (
        escape(id),
        escape(label),
        escape(unit),
        escape(doc),
        escape(value),
    );
    format!(
        "<div class=\"field\" data-field=\"{id}\">\n<label for=\"f-{id}\"><code>{label}</code> \
         <span class=\"unit\">{unit}</span></label>\n<input id=\"f-{id}\" name=\"{id}\" \
         data-kind=\"{kind}\" data-default=\"{value}\" value=\"{value}\" inputmode=\"decimal\" \
         autocomplete=\"off\" spellcheck=\"false\" aria-describedby=\"d-{id} e-{id}\">\n<div \
         class=\"doc\" id=\"d-{id}\">{doc} <span class=\"default\">(default {value})</span></div>\n\
         <div class=\"error\" id=\"e-{id}\" role=\"alert\"></div>\n</div>\n"
    )
}

/// The page of a model, with `study` giving the step case's defaults; `version` is the
/// model's version on a live server (the script compares it with the events' version).
pub fn render(info: &ModelInfo, study: &StudyOptions, version: u64) -> String {
    let mut form = String::new();
    for title in GROUPS {
        let members: Vec<&Symbol> = info.params.iter().filter(|s| group(s) == title).collect();
        if members.is_empty() {
            continue;
        }
        form += &format!("<fieldset>\n<legend>{}</legend>\n", escape(title));
        for s in members {
            let mut doc = if s.unit.trim() != display_unit(s) && !s.unit.trim().is_empty() {
                format!("{} (the model file writes it in {})", s.doc, s.unit.trim())
            } else {
                s.doc.to_string()
            };
            if let Some((lo, hi)) = s.range {
                doc += &format!(" (from {lo} to {hi} {})", display_unit(s));
            }
            form += &field(
                &s.name,
                &s.name,
                display_unit(s),
                &doc,
                &s.default.to_string(),
                "parameter",
            );
        }
        form += "</fieldset>\n";
    }
    if info.inputs.is_empty() {
        form += "<p class=\"hint\">This model has no inputs, so it has no step responses.</p>\n";
    } else {
        let names: Vec<&str> = info.inputs.iter().map(|s| s.name.as_str()).collect();
        let speeds: Vec<String> = study.speeds.iter().map(|v| v.to_string()).collect();
        form += "<fieldset>\n<legend>Step case</legend>\n";
        form += &field(
            "step_height",
            "step height",
            "m",
            &format!("height of the step in the inputs ({})", names.join(", ")),
            &study.step_height.to_string(),
            "step",
        );
        form += &field(
            "speeds",
            "speeds",
            "m/s",
            "speeds over the step, separated by commas",
            &speeds.join(", "),
            "step",
        );
        form += "</fieldset>\n";
    }
    let coordinates: Vec<&str> = info.coordinates.iter().map(|c| c.name.as_str()).collect();
    format!(
        r#"<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{name}: explore the model</title>
<link rel="stylesheet" href="/page.css">
<script src="/page.js" defer></script>
</head>
<body data-version="{version}">
<header>
<h1>{name}</h1>
<p class="description">{description}</p>
<p class="meta">{bodies} bodies, {dof} degrees of freedom ({coordinates}); source {source}</p>
</header>
<main>
<form id="parameters" novalidate>
<div class="buttons">
<button type="submit" id="recompute">Recompute</button>
<button type="button" id="reset">Reset to defaults</button>
</div>
<p class="hint">Values in SI units. Each change recomputes.</p>
{form}</form>
<div id="results">
<section id="diagnostics-section" class="diagnostics" hidden>
<h2>The model file has errors</h2>
<p class="hint">The results below are those of the last good model; saving a fixed file clears this.</p>
<div id="diagnostics" role="alert"></div>
</section>
<p id="status" class="status" role="status">Computing…</p>
<div class="error result-error" id="r-general" role="alert"></div>
<section id="equilibrium-section">
<h2>Equilibrium</h2>
<div class="error result-error" id="r-equilibrium" role="alert"></div>
<div id="equilibrium"></div>
</section>
<section id="stability-section">
<h2>Stability</h2>
<div id="stability"></div>
</section>
<section id="modes-section">
<h2>Modes</h2>
<div class="error result-error" id="r-modes" role="alert"></div>
<div id="modes"></div>
<div class="pictures">
<figure>
<label for="mode-select">Animate mode</label> <select id="mode-select"></select>
<div id="animation"></div>
</figure>
<figure>
<div id="configuration"></div>
</figure>
</div>
</section>
{kinematics}{comfort}<section id="sensitivities-section">
<h2>Parameter sensitivities</h2>
<div id="sensitivities"></div>
</section>
<section id="steps-section">
<h2>Step responses</h2>
<div class="error result-error" id="r-steps" role="alert"></div>
<p><label for="signal-select">Signal</label> <select id="signal-select"></select></p>
<div id="steps"></div>
</section>
</div>
</main>
</body>
</html>
"#,
        name = escape(&info.name),
        description = escape(&info.description),
        bodies = info.bodies.len(),
        dof = info.dof(),
        coordinates = escape(&coordinates.join(", ")),
        source = escape(&info.source),
        kinematics = if study.kinematics.is_none() {
            ""
        } else {
            "<section id=\"kinematics-section\">\n<h2>Suspension kinematics</h2>\n<div id=\"kinematics\"></div>\n</section>\n"
        },
        comfort = if info.inputs.is_empty() || study.comfort.is_none() {
            ""
        } else {
            "<section id=\"comfort-section\">\n<h2>Ride comfort</h2>\n<div id=\"comfort\"></div>\n</section>\n"
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn groups_follow_units() {
        let s = |si: &str, unit: &str| Symbol {
            name: "x".into(),
            unit: unit.into(),
            si_unit: si.into(),
            doc: String::new(),
            default: 1.0,
            range: None,
        };
        assert_eq!(group(&s("kg m^2", "kg*m^2")), "Masses and inertias");
        assert_eq!(group(&s("1", "deg")), "Angles");
        assert_eq!(group(&s("J", "N*m/rad")), "Stiffnesses");
        assert_eq!(group(&s("N s/m", "N*s/m")), "Damping");
        assert_eq!(group(&s("1", "")), "Other");
    }
}
