//! Ride comfort in a study: the ISO 2631-1 weighted RMS acceleration of one point on ISO 8608
//! roads at the step cases' speeds, with the table, the spectrum plot, the interpretation and
//! the JSON.
//!
//! [`compute`] calls [`mbody_core::comfort()`] once per speed, for the first road class, with
//! the inputs delayed as the step responses delay them ([`input_delays`]: the first input at 0,
//! the second `wheelbase / v` later). The other classes follow exactly: the ISO 8608 spectrum
//! is `G_d(n₀)` times one shape, so a class scales every density by its `G_d(n₀)` ratio and
//! `a_w` and the RMS by its square root (twice per class). The report gives `a_w` and the unweighted RMS per speed and
//! class, reads `a_w` against the comfort scale of ISO 2631-1 Annex C ([`scale_label`]), and
//! plots the weighted acceleration spectrum `W² |a|² S_u` of one class at every speed against a
//! logarithmic frequency axis.
//!
//! **The linear model's caveat.** The response is that of the linearization: a tire never
//! lifts off. To say where that matters, the contact deflections `d(q, u)` are linearized by
//! central differences (`D_q`, `D_u`), and their deviation per unit road height,
//! `D_q X(ω) + Σᵢ D_u eᵢ e^{−jωτᵢ}`, is integrated against the road spectrum over the road's own
//! band (ISO 8608's 0.011 to 2.83 cycles/m, at speed `v` that is `0.011 v` to `2.83 v` Hz: a
//! deflection depends on all of the road, not only on the comfort band) to the study's relative
//! accuracy: its RMS `σ` beside the static deflection `d(q0, u0)`. Where `σ` exceeds a
//! third of the static deflection, a Gaussian deflection leaves the ground more than 0.13 % of
//! the time (one-sided 3σ) and the linear values are not to be trusted.

use mbody_core::{
    AnalysisError, Comfort, ComfortOptions, Linearization, Model, PointJacobian, RoadClass, State,
    Weighting, band_integral, comfort, frequency_response, resonance_features,
};
use nalgebra::{Complex, DMatrix};
use serde_json::{Map, Value, json};

use super::steps::input_delays;
use super::{Study, StudyError};
use crate::report::{Block, Series, Table, TimePlot, plot::PALETTE, sig};

/// Width and height of the spectrum plot (px).
pub const PLOT_SIZE: (f64, f64) = (640.0, 340.0);

/// The file stem of the spectrum figure.
pub const FIGURE: &str = "comfort_spectrum";

/// The comfort scale of ISO 2631-1 Annex C: overlapping bands of `a_w` (m/s²) and their words.
pub const SCALE: [(f64, f64, &str); 6] = [
    (0.0, 0.315, "not uncomfortable"),
    (0.315, 0.63, "a little uncomfortable"),
    (0.5, 1.0, "fairly uncomfortable"),
    (0.8, 1.6, "uncomfortable"),
    (1.25, 2.5, "very uncomfortable"),
    (2.0, f64::INFINITY, "extremely uncomfortable"),
];

/// Above this ratio of the RMS tire deflection to the static one, lift-off is not rare
/// (one-sided 3σ of a Gaussian deviation).
pub const LIFT_OFF_RATIO: f64 = 1.0 / 3.0;

/// What the ride-comfort part of a study computes.
#[derive(Debug, Clone, PartialEq)]
pub struct ComfortStudy {
    /// The point whose vertical acceleration is weighted (a name of the model's points).
    pub point: String,
    /// The road classes, in the order of the table's columns.
    pub classes: Vec<RoadClass>,
    /// The weighting.
    pub weighting: Weighting,
    /// The frequency band (Hz).
    pub band: (f64, f64),
    /// Relative accuracy of the mean squares (of `a_w²`, the plain RMS² and each tire's σ²).
    pub tolerance: f64,
    /// Frequencies of the plotted spectrum.
    pub samples: usize,
}

impl ComfortStudy {
    /// The comfort of `point` on the road `classes` with `weighting`, over the default band,
    /// accuracy and plot grid of [`ComfortOptions`] (0.5 to 80 Hz, 1e-9, 801 frequencies).
    pub fn new(point: &str, classes: &[RoadClass], weighting: Weighting) -> Self {
        let d = ComfortOptions::default();
        ComfortStudy {
            point: point.to_string(),
            classes: classes.to_vec(),
            weighting,
            band: d.band,
            tolerance: d.tolerance,
            samples: d.samples,
        }
    }

    /// The class whose spectrum is plotted: B (a good road) when it is studied, else the first.
    pub fn plot_class(&self) -> Option<RoadClass> {
        self.classes
            .iter()
            .copied()
            .find(|c| *c == RoadClass::B)
            .or(self.classes.first().copied())
    }
}

/// The RMS deviation of one contact's deflection at one speed.
#[derive(Debug, Clone, PartialEq)]
pub struct TireDeflection {
    /// The contact.
    pub contact: String,
    /// Its deflection at equilibrium (m).
    pub static_deflection: f64,
    /// The RMS deviation from it on each road class of the study, in its order (m).
    pub rms: Vec<f64>,
}

/// The comfort at one speed.
#[derive(Debug, Clone, PartialEq)]
pub struct ComfortCase {
    /// Speed (m/s).
    pub speed: f64,
    /// The delay of each input (s).
    pub delays: Vec<f64>,
    /// The result per road class, in the study's order.
    pub results: Vec<(RoadClass, Comfort)>,
    /// The tire deflections (empty for a model without contacts).
    pub tires: Vec<TireDeflection>,
}

/// The ride comfort of a study.
#[derive(Debug, Clone, PartialEq)]
pub struct ComfortAnalysis {
    /// What was asked.
    pub options: ComfortStudy,
    /// One case per speed (empty when not computed).
    pub cases: Vec<ComfortCase>,
    /// Why nothing was computed (no inputs, no wheelbase for the second input, no speeds).
    pub not_computed: Option<String>,
}

/// The letter of a road class.
pub fn class_name(c: RoadClass) -> &'static str {
    match c {
        RoadClass::A => "A",
        RoadClass::B => "B",
        RoadClass::C => "C",
        RoadClass::D => "D",
        RoadClass::E => "E",
    }
}

/// The name of a weighting.
pub fn weighting_name(w: Weighting) -> &'static str {
    match w {
        Weighting::Wk => "Wk",
        Weighting::Wd => "Wd",
    }
}

/// The words of ISO 2631-1 Annex C for `a_w` (m/s²): one band, or the two overlapping bands it
/// lies in (`fairly uncomfortable to uncomfortable`).
pub fn scale_label(a_w: f64) -> String {
    let bands: Vec<&str> = SCALE
        .iter()
        .filter(|(lo, hi, _)| a_w >= *lo && a_w < *hi)
        .map(|(_, _, w)| *w)
        .collect();
    match bands.as_slice() {
        [] => "not on the scale".into(),
        [one] => one.to_string(),
        [first, .., last] => match (first.strip_suffix(" uncomfortable"), last) {
            (Some(short), l) if l.ends_with("uncomfortable") => format!("{short} to {l}"),
            _ => format!("{first} to {last}"),
        },
    }
}

/// The contact deflections at `(q, u)`.
fn deflections<M: Model>(
    model: &M,
    p: &M::Params,
    q: &[f64],
    u: &[f64],
    scratch: &mut M::Scratch,
) -> Result<Vec<f64>, StudyError> {
    let mut d = vec![0.0; model.info().contacts.len()];
    model
        .contact_deflections(p, &State::at_rest(0.0, q, u), scratch, &mut d)
        .map_err(AnalysisError::from)?;
    Ok(d)
}

/// The static contact deflections, `D_q` and `D_u`.
type DeflectionJacobians = (Vec<f64>, DMatrix<f64>, DMatrix<f64>);

/// The static contact deflections and their derivatives `D_q`, `D_u` at the equilibrium, by
/// central differences.
fn deflection_jacobians<M: Model>(
    model: &M,
    p: &M::Params,
    lin: &Linearization,
) -> Result<DeflectionJacobians, StudyError> {
    let (q0, u0) = (lin.q0.as_slice(), lin.u0.as_slice());
    let mut scratch = model.scratch();
    let d0 = deflections(model, p, q0, u0, &mut scratch)?;
    let c = d0.len();
    let mut column = |x: &[f64], i: usize, is_q: bool| -> Result<Vec<f64>, StudyError> {
        let h = 1e-6 * x[i].abs().max(1.0);
        let (mut plus, mut minus) = (x.to_vec(), x.to_vec());
        plus[i] += h;
        minus[i] -= h;
        let (a, b) = if is_q {
            (
                deflections(model, p, &plus, u0, &mut scratch)?,
                deflections(model, p, &minus, u0, &mut scratch)?,
            )
        } else {
            (
                deflections(model, p, q0, &plus, &mut scratch)?,
                deflections(model, p, q0, &minus, &mut scratch)?,
            )
        };
        Ok(a.iter().zip(&b).map(|(a, b)| (a - b) / (2.0 * h)).collect())
    };
    let mut dq = DMatrix::zeros(c, q0.len());
    for i in 0..q0.len() {
        dq.set_column(i, &nalgebra::DVector::from_vec(column(q0, i, true)?));
    }
    let mut du = DMatrix::zeros(c, u0.len());
    for k in 0..u0.len() {
        du.set_column(k, &nalgebra::DVector::from_vec(column(u0, k, false)?));
    }
    Ok((d0, dq, du))
}

/// The ride comfort at `speeds` (see the module docs). An option that cannot work (no class, a
/// class twice, an unknown point, a band or grid [`mbody_core::comfort()`] refuses) is an error;
/// a model whose inputs have no delays (none, or two without a wheelbase) gives an analysis that
/// says why it is empty.
pub fn compute<M: Model>(
    model: &M,
    p: &M::Params,
    lin: &Linearization,
    speeds: &[f64],
    wheelbase: Option<f64>,
    options: &ComfortStudy,
) -> Result<ComfortAnalysis, StudyError> {
    if options.classes.is_empty() {
        return Err(StudyError::Option(
            "the ride comfort needs at least one road class".into(),
        ));
    }
    if let Some((_, c)) = options
        .classes
        .iter()
        .enumerate()
        .find(|(i, c)| options.classes[..*i].contains(c))
    {
        return Err(StudyError::Option(format!(
            "the road class {} is given twice",
            class_name(*c)
        )));
    }
    let empty = |why: String| ComfortAnalysis {
        options: options.clone(),
        cases: Vec::new(),
        not_computed: Some(why),
    };
    if speeds.is_empty() {
        return Ok(empty("no speeds are given".into()));
    }
    let points = PointJacobian::of(model, p, lin.q0.as_slice())?;
    if !points.points.contains(&options.point) {
        return Err(AnalysisError::UnknownPoint {
            name: options.point.clone(),
            valid: points.points.clone(),
        }
        .into());
    }
    let (d0, dq, du) = deflection_jacobians(model, p, lin)?;
    let contacts = &model.info().contacts;
    let mut cases = Vec::new();
    for &speed in speeds {
        let delays = match input_delays(lin.inputs.len(), wheelbase.map(|w| w / speed)) {
            Ok(d) => d,
            Err(why) => return Ok(empty(why)),
        };
        let first = options.classes[0];
        let o = ComfortOptions {
            point: options.point.clone(),
            road: first,
            speed,
            delays: delays.clone(),
            weighting: options.weighting,
            band: options.band,
            tolerance: options.tolerance,
            samples: options.samples,
        };
        let base = comfort(lin, &points, &o)?;
        // The road spectrum is G_d(n0) times a shape, so every other class scales the densities
        // by its G_d(n0) ratio and the RMS values by its square root.
        let results: Vec<(RoadClass, Comfort)> = options
            .classes
            .iter()
            .map(|&road| {
                let ratio = road.reference_density() / first.reference_density();
                let s = ratio.sqrt();
                let c = Comfort {
                    weighted_rms: base.weighted_rms * s,
                    rms: base.rms * s,
                    weighted_density: base.weighted_density.iter().map(|d| d * ratio).collect(),
                    ..base.clone()
                };
                (road, c)
            })
            .collect();
        // The deflection deviations per unit road height, |d(f)|², integrated against the
        // first class's spectrum over the road's band; the other classes scale by G_d(n0).
        let features = resonance_features(lin)?;
        let band = RoadClass::time_band(speed);
        let mut tires = Vec::with_capacity(contacts.len());
        for (c, (name, d)) in contacts.iter().zip(&d0).enumerate() {
            let density = |f: f64| -> Result<f64, AnalysisError> {
                let x = frequency_response(lin, &delays, f)?;
                let w = 2.0 * std::f64::consts::PI * f;
                let mut dev: Complex<f64> = (0..x.len()).map(|i| x[i] * dq[(c, i)]).sum();
                for (k, tau) in delays.iter().enumerate() {
                    dev += Complex::from_polar(du[(c, k)], -w * tau);
                }
                Ok(dev.norm_sqr() * first.time_density(f, speed))
            };
            let sigma2 = band_integral(band, &features, options.tolerance, density)?.value;
            tires.push(TireDeflection {
                contact: name.clone(),
                static_deflection: *d,
                rms: options
                    .classes
                    .iter()
                    .map(|road| {
                        (sigma2 * road.reference_density() / first.reference_density()).sqrt()
                    })
                    .collect(),
            });
        }
        cases.push(ComfortCase {
            speed,
            delays,
            results,
            tires,
        });
    }
    Ok(ComfortAnalysis {
        options: options.clone(),
        cases,
        not_computed: None,
    })
}

impl ComfortCase {
    /// The largest ratio of RMS to static deflection over the contacts on class number `k`
    /// (contacts not touching at equilibrium left out), and its contact.
    pub fn worst_tire(&self, k: usize) -> Option<(&str, f64)> {
        self.tires
            .iter()
            .filter(|t| t.static_deflection > 0.0)
            .filter_map(|t| Some((t.contact.as_str(), t.rms.get(k)? / t.static_deflection)))
            .max_by(|a, b| a.1.total_cmp(&b.1))
    }
}

impl ComfortAnalysis {
    /// The table of `a_w` (`weighted`) or the unweighted RMS: rows speeds, columns classes.
    pub fn table(&self, weighted: bool) -> Table {
        let o = &self.options;
        let title = if weighted {
            format!(
                "Ride comfort: {}-weighted RMS acceleration a_w of `{}` (m/s²), ISO 8608 roads",
                weighting_name(o.weighting),
                o.point
            )
        } else {
            format!(
                "Unweighted RMS acceleration of `{}` over {}–{} Hz (m/s²)",
                o.point,
                sig(o.band.0, 3),
                sig(o.band.1, 3)
            )
        };
        let mut header = vec!["speed (m/s)".to_string()];
        header.extend(
            o.classes
                .iter()
                .map(|c| format!("class {}", class_name(*c))),
        );
        let header: Vec<&str> = header.iter().map(String::as_str).collect();
        let mut t = Table::new(&title, &header);
        for c in &self.cases {
            let mut row = vec![sig(c.speed, 4)];
            row.extend(
                c.results
                    .iter()
                    .map(|(_, r)| sig(if weighted { r.weighted_rms } else { r.rms }, 3)),
            );
            t.row(row);
        }
        t
    }

    /// `a_w` read against the comfort scale, and how it grows with the road and the speed, in
    /// sentences drawn from the numbers.
    pub fn interpretation(&self) -> Vec<String> {
        let mut out = Vec::new();
        let Some(first) = self.cases.first() else {
            return out;
        };
        let scale: Vec<String> = SCALE
            .iter()
            .map(|(lo, hi, w)| match (*lo, *hi) {
                (0.0, h) => format!("below {} {w}", sig(h, 3)),
                (l, h) if h.is_infinite() => format!("above {} {w}", sig(l, 3)),
                (l, h) => format!("{}–{} {w}", sig(l, 3), sig(h, 3)),
            })
            .collect();
        let per_speed: Vec<String> = self
            .cases
            .iter()
            .map(|c| {
                let parts: Vec<String> = c
                    .results
                    .iter()
                    .map(|(road, r)| {
                        format!(
                            "class {} {} m/s² ({})",
                            class_name(*road),
                            sig(r.weighted_rms, 3),
                            scale_label(r.weighted_rms)
                        )
                    })
                    .collect();
                format!("at {} m/s {}", sig(c.speed, 3), parts.join(", "))
            })
            .collect();
        out.push(format!(
            "Against the comfort scale of ISO 2631-1 Annex C (a_w in m/s²: {}), the point {} of \
             the linear model finds: {}.",
            scale.join("; "),
            self.options.point,
            per_speed.join("; ")
        ));
        let all: Vec<(f64, RoadClass, f64)> = self
            .cases
            .iter()
            .flat_map(|c| c.results.iter().map(|(r, x)| (c.speed, *r, x.weighted_rms)))
            .collect();
        let case = |(v, r, a): (f64, RoadClass, f64)| {
            format!(
                "class {} at {} m/s ({} m/s²)",
                class_name(r),
                sig(v, 3),
                sig(a, 3)
            )
        };
        let calm: Vec<String> = all
            .iter()
            .filter(|x| x.2 < SCALE[0].1)
            .map(|x| case(*x))
            .collect();
        let mut text = if calm.is_empty() {
            format!(
                "No case is below {} m/s² (not uncomfortable).",
                sig(SCALE[0].1, 3)
            )
        } else {
            format!("Not uncomfortable: {}.", calm.join(", "))
        };
        if let (Some(lo), Some(hi)) = (
            all.iter().min_by(|a, b| a.2.total_cmp(&b.2)),
            all.iter().max_by(|a, b| a.2.total_cmp(&b.2)),
        ) {
            text += &format!(
                " The smoothest ride is {}, the roughest {}.",
                case(*lo),
                case(*hi)
            );
        }
        if let [(r0, a), (r1, b), ..] = first.results.as_slice() {
            text += &format!(
                " From class {} to class {} a_w grows {}× (the road spectrum is 4× larger per \
                 class and the model linear)",
                class_name(*r0),
                class_name(*r1),
                sig(b.weighted_rms / a.weighted_rms, 3)
            );
            if let (Some(slow), Some(fast)) = (self.cases.first(), self.cases.last())
                && self.cases.len() > 1
            {
                text += &format!(
                    "; from {} to {} m/s on class {} it grows {}×",
                    sig(slow.speed, 3),
                    sig(fast.speed, 3),
                    class_name(*r0),
                    sig(
                        fast.results[0].1.weighted_rms / slow.results[0].1.weighted_rms,
                        3
                    )
                );
            }
            text += ".";
        }
        out.push(text);
        out
    }

    /// The caveat of the linear model, with the tire deflections when the model has contacts.
    pub fn caveat(&self) -> String {
        let mut text = "These are the linear model's values: it keeps every tire on the ground \
                        and every spring in its linear range, however rough the road."
            .to_string();
        let classes = &self.options.classes;
        let mut doubtful = Vec::new();
        let mut worst: Option<(f64, String)> = None;
        for c in &self.cases {
            for (k, road) in classes.iter().enumerate() {
                if let Some((contact, ratio)) = c.worst_tire(k) {
                    let at = format!("class {} at {} m/s", class_name(*road), sig(c.speed, 3));
                    if ratio > LIFT_OFF_RATIO {
                        doubtful.push(format!("{at} ({contact}, {})", sig(ratio, 2)));
                    }
                    if worst.as_ref().is_none_or(|w| ratio > w.0) {
                        worst = Some((ratio, format!("{contact} on {at}")));
                    }
                }
            }
        }
        let Some((ratio, worst)) = worst else {
            return text;
        };
        text += &format!(
            " The RMS deviation of the tire deflections from their static values (the \
             linearized contact deflection on the same road) is at most {} of the static \
             deflection, for {worst}.",
            sig(ratio, 2)
        );
        if doubtful.is_empty() {
            text += " That is below a third everywhere, so lift-off is rare (less than 0.13 % \
                     of the time for a Gaussian deflection) and the linear values hold.";
        } else {
            text += &format!(
                " It exceeds a third of the static deflection, so that a Gaussian deflection \
                 leaves the ground more than 0.13 % of the time, for {}: there the tires would \
                 lift off and the values above are not a prediction.",
                doubtful.join(", ")
            );
        }
        text
    }

    /// The table of RMS over static tire deflection (the largest over the contacts).
    pub fn tire_table(&self) -> Option<Table> {
        if self.cases.iter().all(|c| c.tires.is_empty()) {
            return None;
        }
        let mut header = vec!["speed (m/s)".to_string()];
        header.extend(
            self.options
                .classes
                .iter()
                .map(|c| format!("class {}", class_name(*c))),
        );
        let header: Vec<&str> = header.iter().map(String::as_str).collect();
        let mut t = Table::new(
            "RMS tire deflection over static deflection (largest over the contacts)",
            &header,
        );
        for c in &self.cases {
            let mut row = vec![sig(c.speed, 4)];
            row.extend(
                (0..self.options.classes.len())
                    .map(|k| c.worst_tire(k).map_or("-".into(), |(_, r)| sig(r, 3))),
            );
            t.row(row);
        }
        Some(t)
    }

    /// The weighted acceleration spectrum of the plotted class at every speed, against a
    /// logarithmic frequency axis.
    pub fn spectrum_plot(&self) -> Option<TimePlot> {
        let class = self.options.plot_class()?;
        let series: Vec<Series> = self
            .cases
            .iter()
            .enumerate()
            .filter_map(|(i, c)| {
                let (_, r) = c.results.iter().find(|(k, _)| *k == class)?;
                Some(Series {
                    name: format!("{} m/s (a_w {})", sig(c.speed, 3), sig(r.weighted_rms, 3)),
                    t: r.frequencies.clone(),
                    y: r.weighted_density.clone(),
                    colour: Some(PALETTE[i % PALETTE.len()].to_string()),
                    dashed: false,
                })
            })
            .collect();
        if series.is_empty() {
            return None;
        }
        Some(TimePlot {
            title: format!(
                "{}-weighted acceleration spectrum of `{}`, class {} road",
                weighting_name(self.options.weighting),
                self.options.point,
                class_name(class)
            ),
            x_label: "f (Hz)".into(),
            y_label: "W² |a|² S_u ((m/s²)²/Hz)".into(),
            series,
            log_x: true,
            ..TimePlot::default()
        })
    }

    /// The `comfort` object of the JSON.
    pub fn to_json(&self) -> Value {
        let o = &self.options;
        let mut by_speed = Map::new();
        let mut tires = Map::new();
        let mut delays = Map::new();
        for c in &self.cases {
            let key = c.speed.to_string();
            let classes: Map<String, Value> = c
                .results
                .iter()
                .map(|(road, r)| {
                    (
                        class_name(*road).to_string(),
                        json!({"weighted_rms": r.weighted_rms, "rms": r.rms,
                               "scale": scale_label(r.weighted_rms)}),
                    )
                })
                .collect();
            by_speed.insert(key.clone(), Value::Object(classes));
            let t: Map<String, Value> = c
                .tires
                .iter()
                .map(|t| {
                    (
                        t.contact.to_string(),
                        json!({"static": t.static_deflection,
                               "rms": o.classes.iter().zip(&t.rms)
                                   .map(|(road, x)| (class_name(*road).to_string(), json!(x)))
                                   .collect::<Map<_, _>>()}),
                    )
                })
                .collect();
            tires.insert(key.clone(), Value::Object(t));
            delays.insert(key, json!(c.delays));
        }
        json!({
            "point": o.point,
            "weighting": weighting_name(o.weighting),
            "classes": o.classes.iter().map(|c| class_name(*c)).collect::<Vec<_>>(),
            "band_hz": [o.band.0, o.band.1],
            "tolerance": o.tolerance,
            "samples": o.samples,
            "by_speed": by_speed,
            "delays": delays,
            "tire_deflection": tires,
            "interpretation": self.interpretation(),
            "caveat": self.caveat(),
            "not_computed": self.not_computed,
        })
    }
}

impl Study {
    /// The ride-comfort section of the report (nothing when the study has none).
    pub(super) fn comfort_part(&self) -> Vec<Block> {
        let Some(c) = &self.comfort else {
            return Vec::new();
        };
        let o = &c.options;
        let mut b = vec![Block::Heading(1, "Ride comfort on random roads".into())];
        if let Some(why) = &c.not_computed {
            b.push(Block::Note(format!(
                "The ride comfort is not computed: {why}."
            )));
            return b;
        }
        b.push(Block::Paragraph(format!(
            "The road is an ISO 8608 random road, G_d(n) = G_d(n0) (n/n0)^-2 with n0 = 0.1 \
             cycles/m and G_d(n0) = 16e-6·4^k m³ for class A, B, C, … (k = 0, 1, 2, …); at speed \
             v the height under a wheel has the spectrum S_u(f) = G_d(f/v)/v, each input \
             delayed as in the step responses ({}). The linearized model answers a road height \
             U e^(jωt) with δq = X(ω) U, (K − ω²M + jωC) X = Σ (B_u + jω B_ud) e_i e^(−jωτ_i), \
             and `{}` accelerates vertically by −ω² J_y X U. Weighted by ISO 2631-1 {} and \
             integrated over {}–{} Hz to a relative accuracy of {:e} (adaptive Gauss–Kronrod \
             in ln f, the band split at every damped resonance): a_w = √∫ W² |a|² S_u df.",
            if self.linearization.inputs.len() == 2 {
                "the second input wheelbase / v after the first"
            } else {
                "one input"
            },
            o.point,
            weighting_name(o.weighting),
            sig(o.band.0, 3),
            sig(o.band.1, 3),
            o.tolerance
        )));
        b.push(Block::Table(c.table(true)));
        b.push(Block::Table(c.table(false)));
        for s in c.interpretation() {
            b.push(Block::Paragraph(s));
        }
        if let Some(t) = c.tire_table() {
            b.push(Block::Table(t));
        }
        b.push(Block::Note(c.caveat()));
        if let Some(plot) = c.spectrum_plot()
            && let Ok(svg) = plot.to_svg(PLOT_SIZE.0, PLOT_SIZE.1)
        {
            b.push(Block::Figure {
                svg: svg.finish(),
                caption: format!(
                    "{}: the weighted acceleration spectral density at each speed; a_w² is the \
                     area under each curve (against f, not log f).",
                    plot.title
                ),
            });
        }
        b
    }
}
