//! The bicycle study's outputs: the printed summary, the JSON object (one key per bicycle) and
//! the HTML report with its SVG figures (spectra of the weighted saddle and handlebar
//! accelerations, wheel loads over the roughest road).

use std::path::{Path, PathBuf};

use mbody::core::{Spectrum, Surface, VibrationMeasures};
use mbody::report::html::{Block, HtmlReport};
use mbody::report::plot::{Interval, Series, TimePlot};
use mbody::report::table::Table;
use mbody::report::{sig, write_file};
use serde_json::{Value, json};

use super::bicycle_ride::{Response, Ride, WheelLoad};
use super::bicycle_study::BikeStudy;

/// What every reader of the numbers should know.
pub const NOTES: [&str; 6] = [
    "Weighted accelerations are ISO 2631-1:1997 Wk (saddle, vertical) and ISO 5349-1 Wh \
     (handlebar, vertical and fore-aft, a_hv their vector sum), in the ground's axes, gravity \
     removed. The paper's K-values (ISO 2631:1985, VDI 2057:1987 weightings) are not reproduced: \
     no public definition of those weightings was found, and no scaling is invented.",
    "Roads: seeded sums of cosines of ISO 8608 classes over 0.011-2.83 cycles/m (old asphalt B, \
     concrete and brick pavement C, cobblestones D: a judgement, the paper publishes no spectra), \
     as long as the paper's measured profiles (20 m), run three times over; measures over the \
     last pass. Speeds: the middle of the paper's ranges.",
    "The tires feel the road through a tire envelope (a moving average over the contact length, \
     the mean of the two tires' static contact chords). The nonlinear model reads it as terrain: \
     each tire at its hub's current position along the road, so that the swingarms' fore-aft \
     travel and the frame's pitch move where the tires meet it; the linear model at the fixed \
     offsets (the front hub, the rear a wheelbase behind). The suspension springs are linear \
     with Table 3's tangent stiffness; the Radical's dampers are linear (its measured curves are \
     figures only), the Ostrad's elastomers damp by friction, 0.05 (front) and 0.15 (rear) \
     times the spring force with its preload (Table 2), regularized as tanh(v / 1 mm/s). The \
     linear analyses leave friction out (it would lock the suspension), so the Ostrad's linear \
     suspension is undamped; the nonlinear model has it.",
    "Linear: the model linearized at its equilibrium, exact for the road's piecewise-linear \
     interpolant every 1 ms; its \
     tire law is not clamped, so its 'lift-off' time is the time the tire would have to pull. \
     Nonlinear: the model itself, tires that only push and leave the ground; the wheels' spin \
     stays rolling with the hub while a tire is off the ground.",
    "Frequency domain: 'lines' sums the linearization's weighted response over the road's own \
     cosines (equal to the linear time domain up to the road's 1 ms interpolation and the \
     digital filters); 'spectrum' integrates the class's continuous ISO 8608 density over the \
     same band, without the envelope (the 20 m road's lines stand for it only coarsely below \
     0.05 cycles/m).",
    "Both models start from the linear model's periodic steady state on the road (its response \
     on each of the road's lines at t = 0), so the linear run holds no start transient. The \
     nonlinear run starts from that state too, and holds what its nonlinearity changes of it: \
     'start transient left' is e^(-σ t) at the start of the measured pass, σ the decay rate of \
     the linear model's slowest motion, the fraction of that difference left where the model \
     is nearly linear (the Ostrad Adagio, whose suspension has no damper here, keeps much).",
];

/// The key of a surface on the command line and in the JSON.
pub fn surface_key(s: Surface) -> &'static str {
    match s {
        Surface::OldAsphalt => "old_asphalt",
        Surface::ConcretePavement => "concrete",
        Surface::BrickPavement => "brick",
        Surface::Cobblestones => "cobblestones",
    }
}

fn s3(x: f64) -> String {
    sig(x, 3)
}

fn s4(x: f64) -> String {
    sig(x, 4)
}

/// Table 3 beside the paper.
fn table3(st: &BikeStudy) -> Table {
    let mut t = Table::new(
        &format!("{}: Table 3 (static load)", st.bike.name),
        &["", "paper front", "model front", "paper rear", "model rear"],
    );
    let p = &st.bike.paper.wheels;
    let w = &st.wheels;
    let rows: [(&str, [f64; 4]); 6] = [
        (
            "wheel load (N)",
            [p[0].load, w[0].load, p[1].load, w[1].load],
        ),
        (
            "spring deflection (mm)",
            [
                p[0].spring_deflection_mm,
                -1e3 * w[0].spring_deflection,
                p[1].spring_deflection_mm,
                -1e3 * w[1].spring_deflection,
            ],
        ),
        (
            "spring deflection per wheel elevation i",
            [
                p[0].motion_ratio,
                w[0].motion_ratio,
                p[1].motion_ratio,
                w[1].motion_ratio,
            ],
        ),
        (
            "'stiffness at the wheel' k i (kN/m)",
            [
                p[0].wheel_stiffness,
                w[0].spring_stiffness * w[0].motion_ratio / 1e3,
                p[1].wheel_stiffness,
                w[1].spring_stiffness * w[1].motion_ratio / 1e3,
            ],
        ),
        (
            "physical wheel rate k i² (kN/m)",
            [
                p[0].spring_stiffness * p[0].motion_ratio.powi(2) / 1e3,
                w[0].spring_stiffness * w[0].motion_ratio.powi(2) / 1e3,
                p[1].spring_stiffness * p[1].motion_ratio.powi(2) / 1e3,
                w[1].spring_stiffness * w[1].motion_ratio.powi(2) / 1e3,
            ],
        ),
        (
            "horizontal distance pivot-hub (m)",
            [
                p[0].pivot_hub,
                w[0].pivot_hub,
                p[1].pivot_hub,
                w[1].pivot_hub,
            ],
        ),
    ];
    for (label, v) in rows {
        t.row(std::iter::once(label.to_string()).chain(v.map(s4)));
    }
    t
}

/// Section 3.4.1 beside the paper.
fn estimates(st: &BikeStudy) -> Table {
    let mut t = Table::new(
        &format!("{}: section 3.4.1 estimates (Hz)", st.bike.name),
        &[
            "",
            "paper",
            "Table 3 inputs, k i",
            "Table 3 inputs, k i²",
            "model, k i",
            "model, k i²",
        ],
    );
    for (w, side) in ["front", "rear"].iter().enumerate() {
        let (p, m) = (&st.bike.paper.wheels[w], &st.wheels[w]);
        t.row([
            format!("{side} body"),
            s3(p.body_hz),
            s4(m.table_estimates[0].0),
            s4(m.table_estimates[1].0),
            s4(m.model_estimates[0].0),
            s4(m.model_estimates[1].0),
        ]);
        t.row([
            format!("{side} swingarm hop"),
            s3(p.hop_hz),
            s4(m.table_estimates[0].1),
            s4(m.table_estimates[1].1),
            s4(m.model_estimates[0].1),
            s4(m.model_estimates[1].1),
        ]);
    }
    t
}

fn shape(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:+.2}"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Table 4 beside the paper, each list in its own ascending order.
fn modes(st: &BikeStudy) -> Table {
    let mut t = Table::new(
        &format!(
            "{}: Table 4 (undamped modes, shapes scaled to their largest entry: {})",
            st.bike.name,
            st.coordinates.join(" ")
        ),
        &["paper (Hz)", "paper shape", "model (Hz)", "model shape"],
    );
    for (r, (pf, ps)) in st.bike.paper.modes.iter().enumerate() {
        let (mf, msh) = st
            .modes
            .modes
            .get(r)
            .map_or((String::new(), String::new()), |m| {
                (sig(m.frequency_hz, 4), shape(&m.shape_unit_max))
            });
        t.row([sig(*pf, 4), shape(ps), mf, msh]);
    }
    t
}

/// The rides' weighted accelerations and wheel loads.
fn rides(st: &BikeStudy) -> Table {
    let mut t = Table::new(
        &format!(
            "{}: rides (a_w in m/s²; wheel load variation RMS / static; lift-off s per pass)",
            st.bike.name
        ),
        &[
            "surface (class)",
            "v (m/s)",
            "saddle Wk lin",
            "nonlin",
            "lines",
            "spectrum",
            "bar Wh lin",
            "nonlin",
            "lines",
            "a_hv lin",
            "nonlin",
            "load var F lin",
            "nonlin",
            "R lin",
            "nonlin",
            "lift-off F",
            "R",
        ],
    );
    for r in &st.rides {
        let (l, n) = (&r.linear, &r.nonlinear);
        t.row([
            format!("{} ({:?})", r.road.surface.name(), r.road.surface.class()),
            sig(r.road.speed, 3),
            s3(l.saddle.rms),
            s3(n.saddle.rms),
            s3(r.frequency.saddle_lines),
            s3(r.frequency.saddle_continuous.weighted_rms),
            s3(l.handlebar.rms),
            s3(n.handlebar.rms),
            s3(r.frequency.handlebar_lines),
            s3(l.handlebar_hv),
            s3(n.handlebar_hv),
            s3(l.wheels[0].rms_variation),
            s3(n.wheels[0].rms_variation),
            s3(l.wheels[1].rms_variation),
            s3(n.wheels[1].rms_variation),
            s3(n.wheels[0].lift_off_time),
            s3(n.wheels[1].lift_off_time),
        ]);
    }
    t
}

/// The nonlinear saddle measures beyond `a_w`.
fn doses(st: &BikeStudy) -> Table {
    let mut t = Table::new(
        &format!(
            "{}: nonlinear saddle Wk over one pass (VDV m/s^1.75, MTVV m/s², crest factor) and the linear tire's pulling time (s)",
            st.bike.name
        ),
        &[
            "surface",
            "VDV",
            "MTVV",
            "crest",
            "linear pulls F",
            "R",
            "min load F (N) nonlin",
            "R",
            "other contacts off / clamped (s)",
            "start transient left",
        ],
    );
    for r in &st.rides {
        let n = &r.nonlinear;
        t.row([
            r.road.surface.name().to_string(),
            s3(n.saddle.vdv),
            s3(n.saddle.mtvv),
            s3(n.saddle.crest_factor),
            s3(r.linear.wheels[0].lift_off_time),
            s3(r.linear.wheels[1].lift_off_time),
            s4(n.wheels[0].min),
            s4(n.wheels[1].min),
            others(r),
            s3(st.transient_left(r.grid.first() as f64 * r.grid.dt)),
        ]);
    }
    t
}

fn others(r: &Ride) -> String {
    r.other_contacts
        .iter()
        .map(|(name, off, clamped)| format!("{name} {} / {}", s3(*off), s3(*clamped)))
        .collect::<Vec<_>>()
        .join(", ")
}

fn tables(st: &BikeStudy) -> Vec<Table> {
    let mut all = vec![table3(st), estimates(st), modes(st)];
    if !st.rides.is_empty() {
        all.push(rides(st));
        all.push(doses(st));
    }
    all
}

fn headline(st: &BikeStudy) -> String {
    format!(
        "{}: weight {} N (tire loads add up to {} N), wheelbase {} m; slowest linear motion: \
         {} Hz, damping ratio {}, decay rate {} 1/s",
        st.bike.name,
        sig(st.weight, 6),
        sig(st.wheels[0].load + st.wheels[1].load, 6),
        sig(st.wheelbase, 4),
        sig(st.slowest.1, 3),
        sig(st.slowest.2, 3),
        sig(st.slowest.0, 3)
    )
}

/// The printed summary.
pub fn summary(studies: &[BikeStudy]) -> String {
    let mut s = String::new();
    for st in studies {
        s += &format!("\n== {} ==\n", headline(st));
        for t in tables(st) {
            s += "\n";
            s += &t.to_text();
        }
    }
    s += "\nNotes:\n";
    for n in NOTES {
        s += &format!("- {n}\n");
    }
    s
}

fn measures(m: &VibrationMeasures) -> Value {
    json!({
        "a_w": m.rms,
        "vdv": m.vdv,
        "mtvv": m.mtvv,
        "crest_factor": m.crest_factor,
        "peak": m.peak,
    })
}

fn wheel_load(w: &WheelLoad) -> Value {
    json!({
        "static_N": w.static_load,
        "mean_N": w.mean,
        "rms_variation": w.rms_variation,
        "min_N": w.min,
        "max_N": w.max,
        "lift_off_s": w.lift_off_time,
        "clamped_s": w.clamped_time,
    })
}

fn response(r: &Response) -> Value {
    json!({
        "saddle_wk": measures(&r.saddle),
        "handlebar_wh_vertical": measures(&r.handlebar),
        "handlebar_wh_fore_aft": measures(&r.handlebar_x),
        "handlebar_a_hv": r.handlebar_hv,
        "wheels": {"front": wheel_load(&r.wheels[0]), "rear": wheel_load(&r.wheels[1])},
    })
}

fn ride(st: &BikeStudy, r: &Ride) -> Value {
    json!({
        "surface": surface_key(r.road.surface),
        "name": r.road.surface.name(),
        "class": format!("{:?}", r.road.surface.class()),
        "speed_m_s": r.road.speed,
        "road": {
            "length_m": r.road.length,
            "seed": r.road.seed,
            "scale": r.road.scale,
            "rms_height_m": r.road.rms_height(),
            "contact_length_m": r.road.contact_length,
        },
        "wheelbase_m": r.wheelbase,
        "sample_interval_s": r.grid.dt,
        "samples": r.grid.samples,
        "window_samples": r.grid.per_period,
        "linear": response(&r.linear),
        "nonlinear": response(&r.nonlinear),
        "frequency_domain": {
            "saddle_wk_lines": r.frequency.saddle_lines,
            "handlebar_wh_vertical_lines": r.frequency.handlebar_lines,
            "saddle_wk_spectrum": r.frequency.saddle_continuous.weighted_rms,
        },
        "contact_events": r.events,
        "other_contacts": r.other_contacts.iter().map(|(name, off, clamped)| {
            (name.clone(), json!({"lift_off_s": off, "clamped_s": clamped}))
        }).collect::<serde_json::Map<String, Value>>(),
        "warnings": r.warnings,
        "start_transient_left": st.transient_left(r.grid.first() as f64 * r.grid.dt),
    })
}

/// One bicycle as JSON.
pub fn to_json(st: &BikeStudy) -> Value {
    let wheel = |w: usize| {
        let (m, p) = (&st.wheels[w], &st.bike.paper.wheels[w]);
        let pair = |(body, hop): (f64, f64)| json!({"body_hz": body, "hop_hz": hop});
        json!({
            "load_N": m.load,
            "spring_deflection_m": m.spring_deflection,
            "spring_stiffness_N_m": m.spring_stiffness,
            "motion_ratio": m.motion_ratio,
            "pivot_hub_m": m.pivot_hub,
            "estimates": {
                "model_k_i": pair(m.model_estimates[0]),
                "model_k_i2": pair(m.model_estimates[1]),
                "table3_k_i": pair(m.table_estimates[0]),
                "table3_k_i2": pair(m.table_estimates[1]),
            },
            "paper": {
                "load_N": p.load,
                "spring_deflection_mm": p.spring_deflection_mm,
                "spring_stiffness_N_m": p.spring_stiffness,
                "motion_ratio": p.motion_ratio,
                "wheel_stiffness_kN_m": p.wheel_stiffness,
                "pivot_hub_m": p.pivot_hub,
                "body_hz": p.body_hz,
                "hop_hz": p.hop_hz,
            },
        })
    };
    let coords: serde_json::Map<String, Value> = st
        .coordinates
        .iter()
        .zip(&st.equilibrium.q)
        .map(|(n, q)| (n.clone(), json!(q)))
        .collect();
    json!({
        "name": st.bike.name,
        "weight_N": st.weight,
        "wheelbase_m": st.wheelbase,
        "equilibrium": coords,
        "wheels": {"front": wheel(0), "rear": wheel(1)},
        "modes": st.modes.modes.iter().map(|m| json!({
            "frequency_hz": m.frequency_hz,
            "shape": m.shape_unit_max,
        })).collect::<Vec<_>>(),
        "paper_modes": st.bike.paper.modes.iter().map(|(f, s)| json!({
            "frequency_hz": f,
            "shape": s,
        })).collect::<Vec<_>>(),
        "slowest_motion": {
            "decay_rate_per_s": st.slowest.0,
            "natural_frequency_hz": st.slowest.1,
            "damping_ratio": st.slowest.2,
        },
        "rides": st.rides.iter().map(|r| ride(st, r)).collect::<Vec<_>>(),
    })
}

/// Up to 50 Hz, as the paper's Figs. 8 and 9.
fn spectrum_series(name: &str, s: &Spectrum, dashed: bool) -> Series {
    let (t, y) = s
        .frequencies
        .iter()
        .zip(&s.density)
        .filter(|(f, _)| **f <= 50.0)
        .map(|(f, d)| (*f, *d))
        .unzip();
    Series {
        name: name.into(),
        t,
        y,
        colour: None,
        dashed,
    }
}

fn figure(plot: &TimePlot) -> Result<String, String> {
    Ok(plot
        .to_svg(720.0, 360.0)
        .map_err(|e| e.to_string())?
        .finish())
}

/// The figures of one bicycle: name, SVG, caption.
fn figures(st: &BikeStudy) -> Result<Vec<(String, String, String)>, String> {
    let mut out = Vec::new();
    for r in &st.rides {
        let key = surface_key(r.road.surface);
        let c = &r.frequency.saddle_continuous;
        let (t, y) = c
            .frequencies
            .iter()
            .zip(&c.weighted_density)
            .filter(|(f, _)| **f <= 50.0)
            .map(|(f, d)| (*f, *d))
            .unzip();
        let plot = TimePlot {
            title: format!(
                "{}, {} at {} m/s: saddle, Wk-weighted",
                st.bike.name,
                r.road.surface.name(),
                r.road.speed
            ),
            x_label: "frequency (Hz)".into(),
            y_label: "PSD ((m/s²)²/Hz)".into(),
            series: vec![
                spectrum_series("linear (Welch)", &r.linear.saddle_spectrum, false),
                spectrum_series("nonlinear (Welch)", &r.nonlinear.saddle_spectrum, false),
                Series {
                    name: "class spectrum (frequency domain)".into(),
                    t,
                    y,
                    colour: None,
                    dashed: true,
                },
            ],
            ..TimePlot::default()
        };
        out.push((
            format!("{}_{key}_saddle", st.bike.key),
            figure(&plot)?,
            format!(
                "Saddle: weighted acceleration spectra on the {} (Welch, Hann, 8192 samples, half overlap, over the last pass)",
                r.road.surface.name()
            ),
        ));
        let plot = TimePlot {
            title: format!(
                "{}, {} at {} m/s: handlebar, Wh-weighted (vertical)",
                st.bike.name,
                r.road.surface.name(),
                r.road.speed
            ),
            x_label: "frequency (Hz)".into(),
            y_label: "PSD ((m/s²)²/Hz)".into(),
            series: vec![
                spectrum_series("linear (Welch)", &r.linear.handlebar_spectrum, false),
                spectrum_series("nonlinear (Welch)", &r.nonlinear.handlebar_spectrum, false),
            ],
            ..TimePlot::default()
        };
        out.push((
            format!("{}_{key}_handlebar", st.bike.key),
            figure(&plot)?,
            format!(
                "Handlebar: weighted acceleration spectra on the {}",
                r.road.surface.name()
            ),
        ));
    }
    if let Some(r) = st.rides.last() {
        let t0 = r.grid.first() as f64 * r.grid.dt;
        let t: Vec<f64> = (0..r.grid.per_period)
            .map(|k| t0 + k as f64 * r.grid.dt)
            .collect();
        let mut series = Vec::new();
        for (w, side) in ["front", "rear"].iter().enumerate() {
            series.push(Series {
                name: format!("{side}, nonlinear"),
                t: t.clone(),
                y: r.nonlinear.loads[w].clone(),
                colour: None,
                dashed: false,
            });
            series.push(Series {
                name: format!("{side}, linear (unclamped)"),
                t: t.clone(),
                y: r.linear.loads[w].clone(),
                colour: None,
                dashed: true,
            });
        }
        let intervals = r
            .lift_off
            .iter()
            .flatten()
            .map(|&(start, end)| Interval {
                start,
                end,
                label: "a tire off the ground (nonlinear)".into(),
                colour: "#f4c7c3".into(),
            })
            .collect();
        let plot = TimePlot {
            title: format!(
                "{}, {} at {} m/s: wheel loads over the last pass",
                st.bike.name,
                r.road.surface.name(),
                r.road.speed
            ),
            x_label: "t (s)".into(),
            y_label: "tire force (N)".into(),
            series,
            intervals,
            ..TimePlot::default()
        };
        out.push((
            format!("{}_wheel_loads", st.bike.key),
            figure(&plot)?,
            format!(
                "Wheel loads on the {}: the nonlinear tires never pull; the linear law goes negative where a tire would have to",
                r.road.surface.name()
            ),
        ));
    }
    Ok(out)
}

/// Writes `report.html`, `summary.txt`, `study.json` and the SVG figures to `dir`; returns
/// the paths.
pub fn write_files(
    studies: &[BikeStudy],
    json: &Value,
    dir: &Path,
) -> Result<Vec<PathBuf>, String> {
    let io = |e: mbody::report::ReportError| e.to_string();
    let mut files = Vec::new();
    let mut html = HtmlReport::new("The 2002 paper's bicycles: ride comfort and wheel loads");
    html.push(Block::Paragraph(
        "Waechter, Riess and Zacharias (2002), Vehicle System Dynamics 37, 3-28: the Ostrad \
         Adagio recumbent and the Radical city bicycle (models/ostrad_adagio.mbd, \
         models/radical.mbd), their static loads, natural frequencies and rides over the \
         paper's four surfaces."
            .into(),
    ));
    for n in NOTES {
        html.push(Block::Note(n.into()));
    }
    for st in studies {
        html.heading(1, &headline(st));
        for t in tables(st) {
            html.push(Block::Table(t));
        }
        let mut gallery = Vec::new();
        for (name, svg, caption) in figures(st)? {
            let path = dir.join(format!("{name}.svg"));
            write_file(&path, svg.as_bytes()).map_err(io)?;
            files.push(path);
            gallery.push((svg, caption));
        }
        html.push(Block::Gallery(gallery));
    }
    for (name, text) in [
        ("report.html", html.to_html()),
        ("summary.txt", summary(studies)),
        ("study.json", format!("{json:#}\n")),
    ] {
        let path = dir.join(name);
        write_file(&path, text.as_bytes()).map_err(io)?;
        files.push(path);
    }
    Ok(files)
}
