//! One of the paper's bicycles studied: its equilibrium and static loads (Table 3), the
//! section 3.4.1 estimates, its undamped modes (Table 4) and its rides over the paper's four
//! surfaces ([`super::bicycle_ride`]).
//!
//! - **Static loads**: the tire laws `F(δ, 0)` at the equilibrium (the rolling coordinate `x_cf`
//!   held at its reference value, every other free).
//! - **Spring deflection**: the mounting holes' distance at the equilibrium less their distance
//!   in the reference configuration (the spring's free length in both model files).
//! - **Motion ratio** `i = −dℓ/dy_hub` with the frame held: central differences of the model's
//!   points in the swingarm angle (±1e-5 rad); `dy_hub/dφ` is the horizontal pivot–hub distance
//!   `l`.
//! - **Section 3.4.1**: [`body_frequency`] and [`hop_frequency`] with `k_w = k i` (the paper's
//!   "stiffness at the wheel") and with the physical `k_w = k i²`, from the model (its `k`, `i`,
//!   load and `l` at the equilibrium) and from Table 3's printed inputs.
//! - **Speeds**: the middle of each range the paper's Figs. 6 and 7 give.

use mbody::core::{
    Equilibrium, EquilibriumOptions, Linearization, Model, Parameters, PointJacobian, State,
    Surface, UndampedModes, damped_modes, find_equilibrium, horizontal_distance, undamped_modes,
};

use super::bicycle_paper::{PaperBike, body_frequency, hop_frequency};
use super::bicycle_ride::{Linear, Ride, Road, TIRES, contact_length, ride};

/// Which bicycle, by the names of the command line, the JSON and the paper.
pub struct Bike {
    /// The key of `--bike` and of the JSON.
    pub key: &'static str,
    /// The paper's name.
    pub name: &'static str,
    pub paper: &'static PaperBike,
}

/// What the ride runs are asked for.
pub struct RideChoice {
    pub surfaces: Vec<Surface>,
    pub length: f64,
    pub seed: u64,
    pub scale: f64,
}

/// Table 3 and section 3.4.1 for one wheel.
pub struct WheelStatics {
    pub load: f64,
    /// `ℓ − L` (m), negative when compressed.
    pub spring_deflection: f64,
    pub spring_stiffness: f64,
    pub motion_ratio: f64,
    pub pivot_hub: f64,
    /// `(body, hop)` in Hz with `k i` and with `k i²`, from the model.
    pub model_estimates: [(f64, f64); 2],
    /// The same from Table 3's printed `k`, `i`, load and `l`.
    pub table_estimates: [(f64, f64); 2],
}

/// One bicycle's study.
pub struct BikeStudy {
    pub bike: &'static Bike,
    pub weight: f64,
    pub equilibrium: Equilibrium,
    pub coordinates: Vec<String>,
    pub wheels: [WheelStatics; 2],
    pub modes: UndampedModes,
    /// The linear model's slowest decaying motion: its decay rate `σ = −Re λ` (1/s) and, for an
    /// oscillatory pair, its natural frequency (Hz) and damping ratio (0 Hz, 1 for a real pole).
    pub slowest: (f64, f64, f64),
    pub wheelbase: f64,
    pub rides: Vec<Ride>,
}

impl BikeStudy {
    /// The fraction of a start transient in the slowest motion left at `t` (s): `e^(−σ t)`.
    pub fn transient_left(&self, t: f64) -> f64 {
        (-self.slowest.0 * t).exp()
    }
}

/// The speed the ride on `surface` is run at: the middle of the paper's range, to 0.01 m/s.
pub fn speed(paper: &PaperBike, surface: Surface) -> f64 {
    let i = Surface::ALL.iter().position(|s| *s == surface).unwrap_or(0);
    let (lo, hi) = paper.speeds[i];
    (50.0 * (lo + hi)).round() / 100.0
}

fn err<E: std::fmt::Display>(what: &str) -> impl Fn(E) -> String + '_ {
    move |e| format!("{what}: {e}")
}

fn points<M: Model>(model: &M, p: &M::Params, q: &[f64]) -> Result<Vec<f64>, String> {
    let mut out = vec![0.0; 2 * model.info().points.len()];
    model
        .points(p, &State::configuration(q), &mut model.scratch(), &mut out)
        .map_err(err("points"))?;
    Ok(out)
}

fn point(model: &impl Model, all: &[f64], name: &str) -> Result<[f64; 2], String> {
    let k = model
        .info()
        .point_index(name)
        .ok_or_else(|| format!("the model has no point {name}"))?;
    Ok([all[2 * k], all[2 * k + 1]])
}

fn distance(model: &impl Model, all: &[f64], a: &str, b: &str) -> Result<f64, String> {
    let (pa, pb) = (point(model, all, a)?, point(model, all, b)?);
    Ok((pa[0] - pb[0]).hypot(pa[1] - pb[1]))
}

fn coordinate(model: &impl Model, name: &str) -> Result<usize, String> {
    model
        .info()
        .coordinate_index(name)
        .ok_or_else(|| format!("the model has no coordinate {name}"))
}

/// The tire loads `F(δ, 0)` at rest at `q`.
pub fn tire_loads<M: Model>(model: &M, p: &M::Params, q: &[f64]) -> Result<[f64; 2], String> {
    let info = model.info();
    let nc = info.contacts.len();
    let mut out = vec![0.0; 3 * nc];
    let (qd, u) = (vec![0.0; q.len()], vec![0.0; info.inputs.len()]);
    model
        .contact_laws(
            p,
            &State::new(0.0, q, &qd, &u, &u),
            &mut model.scratch(),
            &mut out,
        )
        .map_err(err("contact laws"))?;
    let mut loads = [0.0; 2];
    for (w, tire) in TIRES.iter().enumerate() {
        let i = info
            .contacts
            .iter()
            .position(|c| c == tire)
            .ok_or_else(|| format!("the model has no contact {tire}"))?;
        loads[w] = out[i];
    }
    Ok(loads)
}

/// One wheel's statics and estimates at the equilibrium `q`.
fn wheel<M: Model>(
    model: &M,
    p: &M::Params,
    paper: &PaperBike,
    q: &[f64],
    load: f64,
    front: bool,
) -> Result<WheelStatics, String> {
    let (side, letter) = if front { ("front", "f") } else { ("rear", "r") };
    let arm = format!("{side}_arm");
    let (mount, frame_mount, hub) = (
        format!("{arm}.mount"),
        format!("frame.{side}_mount"),
        format!("{side}_wheel"),
    );
    let get = |name: String| p.get(&name).map_err(err("parameter"));
    let k = get(format!("k_{letter}sp"))?;
    let k_t = get(format!("k_{letter}t"))?;
    let g = get("g".into())?;
    let (m, inertia) = (get(format!("m_{letter}s"))?, get(format!("I_{letter}s"))?);
    let (dx, dz) = (
        get(format!("x_{letter}g_s"))?,
        get(format!("z_{letter}g_s"))?,
    );
    let about_pivot = inertia + m * (dx * dx + dz * dz);

    let reference: Vec<f64> = model.info().coordinates.iter().map(|c| c.default).collect();
    let free = distance(model, &points(model, p, &reference)?, &mount, &frame_mount)?;
    let here = distance(model, &points(model, p, q)?, &mount, &frame_mount)?;

    let phi = coordinate(model, &format!("phi_{letter}s"))?;
    let h = 1e-5;
    let eval = |s: f64| -> Result<(f64, f64), String> {
        let mut qs = q.to_vec();
        qs[phi] += s;
        let all = points(model, p, &qs)?;
        Ok((
            distance(model, &all, &mount, &frame_mount)?,
            point(model, &all, &hub)?[1],
        ))
    };
    let (plus, minus) = (eval(h)?, eval(-h)?);
    let motion_ratio = -(plus.0 - minus.0) / (plus.1 - minus.1);
    let pivot_hub = ((plus.1 - minus.1) / (2.0 * h)).abs();

    let estimates = |k: f64, i: f64, load: f64, l: f64| {
        [k * i, k * i * i].map(|k_w| {
            (
                body_frequency(k_w, k_t, load, g),
                hop_frequency(k_w, k_t, l, about_pivot),
            )
        })
    };
    let pw = &paper.wheels[if front { 0 } else { 1 }];
    Ok(WheelStatics {
        load,
        spring_deflection: here - free,
        spring_stiffness: k,
        motion_ratio,
        pivot_hub,
        model_estimates: estimates(k, motion_ratio, load, pivot_hub),
        table_estimates: estimates(pw.spring_stiffness, pw.motion_ratio, pw.load, pw.pivot_hub),
    })
}

/// The whole study of `bike` (the model `model` with its file's parameters).
pub fn study<M: Model>(
    model: &M,
    bike: &'static Bike,
    choice: &RideChoice,
) -> Result<BikeStudy, String> {
    let p = model.params();
    let info = model.info();
    let equilibrium = find_equilibrium(
        model,
        &p,
        &EquilibriumOptions {
            pinned: vec!["x_cf".into()],
            ..EquilibriumOptions::default()
        },
    )
    .map_err(err("equilibrium"))?;
    let q = equilibrium.q.clone();
    let lin = Linearization::at_equilibrium(model, &p, &equilibrium).map_err(err("linearize"))?;
    let modes = undamped_modes(&lin).map_err(err("modes"))?;
    let damped = damped_modes(&lin).map_err(err("damped modes"))?;
    let slowest = damped
        .oscillatory
        .iter()
        .map(|m| (-m.eigenvalue.re, m.natural_frequency_hz, m.damping_ratio))
        .chain(damped.overdamped.iter().map(|&l| (-l, 0.0, 1.0)))
        .fold(
            (f64::INFINITY, 0.0, 0.0),
            |a, b| if b.0 < a.0 { b } else { a },
        );
    let jacobian = PointJacobian::of(model, &p, &q).map_err(err("point Jacobian"))?;
    let loads = tire_loads(model, &p, &q)?;
    let wheels = [
        wheel(model, &p, bike.paper, &q, loads[0], true)?,
        wheel(model, &p, bike.paper, &q, loads[1], false)?,
    ];
    let g = p.get("g").map_err(err("parameter"))?;
    let mut mass = 0.0;
    for name in ["m_r", "m_cf", "m_fs", "m_rs"] {
        mass += p.get(name).map_err(err("parameter"))?;
    }
    let weight = g * mass;
    let wheelbase = horizontal_distance(model, &p, &q, "front_wheel", "rear_wheel")
        .map_err(err("wheelbase"))?;
    let ell = contact_length(&p, loads)?;
    let linear = Linear {
        lin: &lin,
        points: &jacobian,
        static_loads: loads,
        wheelbase,
    };
    let rides = choice
        .surfaces
        .iter()
        .map(|&surface| {
            let road = Road::new(
                surface,
                speed(bike.paper, surface),
                choice.length,
                choice.seed,
                choice.scale,
                ell,
            )?;
            ride(model, &p, &q, &linear, road)
        })
        .collect::<Result<Vec<_>, String>>()?;
    Ok(BikeStudy {
        bike,
        weight,
        coordinates: info.coordinates.iter().map(|c| c.name.clone()).collect(),
        equilibrium,
        wheels,
        modes,
        slowest,
        wheelbase,
        rides,
    })
}
