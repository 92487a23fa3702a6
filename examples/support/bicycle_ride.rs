//! One bicycle's ride over one random road, in the time domain (the linear and the nonlinear
//! model on the same road) and in the frequency domain (on the road's own lines and on its
//! continuous spectrum).
//!
//! **Road.** A sum of cosines of the surface's ISO 8608 class ([`random_road`]) of length `L`
//! (the paper's profiles are about 20 m), times `scale`, as the tires feel it: each amplitude
//! times the gain `sin(πnℓ)/(πnℓ)` of a tire's envelope ([`TireEnvelope`]) of contact length
//! `ℓ`, the mean of the two tires' chords `2√(2rδ − δ²)` at their static deflections
//! `δ = F_static / k_t` ([`contact_length`]; one length for both wheels, since both read one
//! profile). It is periodic in `L`; at speed `v` its lines lie at `v nₖ`, `nₖ = k / L` in the
//! standard's band 0.011–2.83 cycles/m.
//!
//! **Under the wheels.** The nonlinear model reads the road as terrain ([`Terrain`]): each tire
//! at its hub's current position along the road, `s = v t + d + x_hub(q) − x_hub(q_eq)` with
//! `d = 0` for the front hub and `−b` for the rear, `b` the hubs' horizontal distance at the
//! equilibrium, so that a swingarm's fore–aft travel and the frame's pitch move where each tire
//! meets the road; the road is the smooth sum itself, so the integrator never restarts for it.
//! The linear model reads the same road at the fixed offsets, `h(v t)` and `h(v t − b)`, each as
//! its linear interpolant between samples every 1 ms (`ROAD_EVERY` time samples).
//!
//! **Start.** Both models start from the linear model's periodic steady state on the road:
//! `δq(0) = Re Σ X(fₖ) Aₖ e^{jφₖ}`, `δq̇(0) = Re Σ j2πfₖ X(fₖ) Aₖ e^{jφₖ}` with `X` the
//! linearization's response per unit road height ([`frequency_response`], the rear wheel with
//! its lag), so that the linear run holds no start transient, and the nonlinear one only what
//! its nonlinearity changes of that state.
//!
//! **Grid.** Three road periods `L / v`, sampled at about 8 kHz (`ROAD_EVERY` samples per road
//! sample, a whole number of both per period), enough for the hand–arm weighting `Wh`
//! (5.4 kHz needed for a 1 % filter). The first two periods let the weighting filters and the
//! nonlinear run settle; every measure is taken over the last period, over which the lines are
//! orthogonal.
//!
//! **Readings.** The saddle (`frame.seat`) and handlebar (`frame.handlebar`) accelerations in
//! the ground's axes (the specific force less gravity); the saddle's vertical one weighted by
//! ISO 2631-1 `Wk`, the handlebar's vertical and fore–aft ones by ISO 5349-1 `Wh`, their
//! vector sum `a_hv = √(a_hw,x² + a_hw,y²)` (the plane's two axes of ISO 5349-1's three); each
//! with `a_w`, VDV, MTVV and crest factor over the last period, and the Welch spectrum of the
//! weighted history (Hann, half overlap, segments of 8192 samples, (m/s²)²/Hz).
//!
//! **Wheel loads.** Nonlinear: the tires' forces, never negative, and their lift-off and
//! clamped (deflected but not pushing) times. Linear: the contact law `F(δ, δ̇)` on the linear
//! model's motion, unclamped, so that it goes negative where a tire would have to pull: the
//! time it does is the linear model's "lift-off" time, the sign that the linear answer is
//! outside its validity.
//!
//! **Frequency domain.** On the road's lines, `a_w² = Σ |W(fₖ)|² |a(fₖ)|² Aₖ² / 2` with
//! `a(f)` the linearization's acceleration per unit road height, both wheels with the lag
//! ([`frequency_response`]), `Aₖ` the enveloped amplitudes; for the saddle also the
//! continuous-spectrum integral of [`comfort`] over the same band, `0.011 v` to `2.83 v` Hz,
//! of the class's point-follower density (no envelope: at most a few per cent above the
//! enveloped road for the saddle).

use std::f64::consts::PI;

use mbody::core::{
    Comfort, ComfortOptions, Complex, CosineSum, Linearization, Model, Outcome, Parameters,
    PointJacobian, Profile, ProfileInput, RandomRoadOptions, ResponseOptions, RoadClass, RoadInput,
    RoadProfile, SampleGrid, SensorAxes, SimulationOptions, Spectrum, State, Surface, Terrain,
    TimeHistory, TireEnvelope, VibrationMeasures, Weighting, comfort, frequency_response,
    linear_response, linear_specific_force, random_road, simulate, specific_force,
    vibration_measures, welch,
};
use mbody::core::{FrequencyWeighting, WeightingFilter};

/// Time samples per road sample.
pub const ROAD_EVERY: usize = 8;
/// The road sample interval aimed at (s).
pub const ROAD_DT: f64 = 1e-3;
/// Road periods simulated: two to settle, one measured.
pub const PERIODS: usize = 3;
/// Welch segment length (samples).
pub const SEGMENT: usize = 8192;
/// The running RMS's integration time for the MTVV (s), ISO 2631-1's.
pub const TAU: f64 = 1.0;
/// The saddle and handlebar points.
pub const SADDLE: &str = "frame.seat";
pub const HANDLEBAR: &str = "frame.handlebar";
/// The tire contacts, front then rear.
pub const TIRES: [&str; 2] = ["front_tire", "rear_tire"];
/// The hubs (the wheels' centres), front then rear: the terrain's contact points.
pub const HUBS: [&str; 2] = ["front_wheel", "rear_wheel"];
/// The tires' stiffness and radius parameters, front then rear.
const TIRE_PARAMS: [(&str, &str); 2] = [("k_ft", "r_fw"), ("k_rt", "r_rw")];

/// The envelope's contact length (m): the mean of the tires' chords `2√(2rδ − δ²)` at their
/// static deflections `δ = load / k_t`, the tires linear springs at rest.
pub fn contact_length(p: &impl Parameters, static_loads: [f64; 2]) -> Result<f64, String> {
    let mut sum = 0.0;
    for ((k, r), load) in TIRE_PARAMS.iter().zip(static_loads) {
        let (k, r) = (
            p.get(k).map_err(err("parameter"))?,
            p.get(r).map_err(err("parameter"))?,
        );
        let tire = TireEnvelope::from_deflection(r, load / k).map_err(err("tire envelope"))?;
        sum += tire.contact_length();
    }
    Ok(sum / 2.0)
}

/// The road of one ride.
pub struct Road {
    pub surface: Surface,
    pub speed: f64,
    pub length: f64,
    pub seed: u64,
    pub scale: f64,
    /// The class's road, unscaled.
    pub cosines: CosineSum,
    /// The envelope's contact length `ℓ` (m).
    pub contact_length: f64,
    /// What the tires feel: the road times `scale`, each line times the envelope's gain.
    pub felt: CosineSum,
}

impl Road {
    pub fn new(
        surface: Surface,
        speed: f64,
        length: f64,
        seed: u64,
        scale: f64,
        contact_length: f64,
    ) -> Result<Road, String> {
        let cosines = random_road(&RandomRoadOptions {
            class: surface.class(),
            length,
            band: RoadClass::SPATIAL_BAND,
            seed,
        })
        .map_err(|e| e.to_string())?;
        let scaled = CosineSum::new(
            length,
            cosines.first_harmonic(),
            cosines.amplitudes().iter().map(|a| a * scale).collect(),
            cosines.phases().to_vec(),
        )
        .map_err(err("road"))?;
        let envelope = TireEnvelope::new(contact_length).map_err(err("tire envelope"))?;
        let felt = envelope
            .apply(&RoadProfile::cosines(scaled))
            .map_err(err("tire envelope"))?
            .as_cosines()
            .cloned()
            .ok_or("the envelope of a cosine sum is a cosine sum")?;
        Ok(Road {
            surface,
            speed,
            length,
            seed,
            scale,
            cosines,
            contact_length,
            felt,
        })
    }

    /// The RMS height over the length (m): `scale √(Σ Aₖ²/2)`.
    pub fn rms_height(&self) -> f64 {
        self.scale * self.cosines.variance().sqrt()
    }
}

/// The sample grid of a ride.
#[derive(Clone, Copy)]
pub struct Grid {
    pub dt: f64,
    pub per_period: usize,
    pub samples: usize,
}

impl Grid {
    pub fn of(road: &Road) -> Grid {
        let period = road.length / road.speed;
        let road_samples = ((period / ROAD_DT).round() as usize).max(1);
        let per_period = road_samples * ROAD_EVERY;
        Grid {
            dt: period / per_period as f64,
            per_period,
            samples: PERIODS * per_period,
        }
    }

    pub fn rate(&self) -> f64 {
        1.0 / self.dt
    }

    /// The first sample of the measured window (the last period).
    pub fn first(&self) -> usize {
        self.samples - self.per_period
    }

    /// The measured window's samples: one whole period, the grid's last sample (the start of
    /// the next period) left out.
    pub fn window(&self) -> std::ops::Range<usize> {
        self.first()..self.samples
    }

    pub fn sample_grid(&self) -> SampleGrid {
        SampleGrid {
            t_end: self.samples as f64 * self.dt,
            dt: self.dt,
        }
    }
}

/// Front and rear road inputs at the fixed offsets, sampled every `ROAD_EVERY` time samples:
/// the linear model's.
pub fn road_input(road: &Road, grid: &Grid, wheelbase: f64) -> Result<RoadInput, String> {
    let count = grid.samples / ROAD_EVERY + 1;
    let distance: Vec<f64> = (0..count)
        .map(|j| road.speed * ((j * ROAD_EVERY) as f64 * grid.dt))
        .collect();
    let height = |offset: f64| -> Vec<f64> {
        distance
            .iter()
            .map(|&s| road.felt.eval(s - offset).0)
            .collect()
    };
    let channel = |offset: f64| Profile::Sampled {
        start: 0.0,
        speed: road.speed,
        distance: distance.clone(),
        height: height(offset),
    };
    RoadInput::new(vec![channel(0.0), channel(wheelbase)]).map_err(|e| e.to_string())
}

/// The road as terrain under the hubs (the nonlinear model's), `q_ref` the equilibrium: the
/// felt sum continued over every distance a hub reaches in the run.
pub fn terrain(road: &Road, grid: &Grid, wheelbase: f64, q_ref: &[f64]) -> Result<Terrain, String> {
    let end = road.speed * grid.sample_grid().t_end;
    let margin = 1.0 + wheelbase;
    let profile = RoadProfile::cosines_over(road.felt.clone(), -margin, end + margin)
        .map_err(err("road profile"))?;
    let input =
        ProfileInput::new(profile, road.speed, vec![0.0, -wheelbase]).map_err(err("road input"))?;
    Terrain::new(input, HUBS.map(String::from).to_vec(), q_ref.to_vec()).map_err(err("terrain"))
}

/// The linear model's periodic steady state on the felt road at `t = 0`: `(δq, δq̇)` (see the
/// module docs).
pub fn steady_start(
    lin: &Linearization,
    road: &Road,
    wheelbase: f64,
) -> Result<(Vec<f64>, Vec<f64>), String> {
    let n = lin.dof();
    let (mut dq, mut dqd) = (vec![0.0; n], vec![0.0; n]);
    let delays = [0.0, wheelbase / road.speed];
    let lines = road.felt.frequencies();
    let terms = lines
        .iter()
        .zip(road.felt.amplitudes())
        .zip(road.felt.phases());
    for ((&line, &a), &phase) in terms {
        let f = road.speed * line;
        let x = frequency_response(lin, &delays, f).map_err(err("frequency response"))?;
        let c = Complex::from_polar(a, phase);
        let jw = Complex::new(0.0, 2.0 * PI * f);
        for i in 0..n {
            dq[i] += (x[i] * c).re;
            dqd[i] += (jw * x[i] * c).re;
        }
    }
    Ok((dq, dqd))
}

/// One wheel's load over the measured window.
pub struct WheelLoad {
    pub static_load: f64,
    pub mean: f64,
    /// The RMS of `F − F_static` over the static load.
    pub rms_variation: f64,
    pub min: f64,
    pub max: f64,
    /// Nonlinear: time off the ground; linear: time the law would pull (s).
    pub lift_off_time: f64,
    /// Nonlinear only: time deflected but not pushing (s).
    pub clamped_time: f64,
}

impl WheelLoad {
    fn of(force: &[f64], static_load: f64, lift_off_time: f64, clamped_time: f64) -> WheelLoad {
        let n = force.len() as f64;
        let mean = force.iter().sum::<f64>() / n;
        let var = force.iter().map(|f| (f - static_load).powi(2)).sum::<f64>() / n;
        WheelLoad {
            static_load,
            mean,
            rms_variation: var.sqrt() / static_load,
            min: force.iter().copied().fold(f64::INFINITY, f64::min),
            max: force.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            lift_off_time,
            clamped_time,
        }
    }
}

/// What one model (linear or nonlinear) gives on the road.
pub struct Response {
    pub saddle: VibrationMeasures,
    pub handlebar: VibrationMeasures,
    pub handlebar_x: VibrationMeasures,
    /// `√(a_hw,x² + a_hw,y²)` (m/s²).
    pub handlebar_hv: f64,
    pub saddle_spectrum: Spectrum,
    pub handlebar_spectrum: Spectrum,
    pub wheels: [WheelLoad; 2],
    /// The wheel loads over the window, for the plots.
    pub loads: [Vec<f64>; 2],
}

/// The frequency-domain values of one ride.
pub struct FrequencyDomain {
    /// Saddle `Wk` on the road's lines.
    pub saddle_lines: f64,
    /// Handlebar vertical `Wh` on the road's lines.
    pub handlebar_lines: f64,
    /// Saddle `Wk` on the class's continuous spectrum over the same band.
    pub saddle_continuous: Comfort,
}

/// One ride.
pub struct Ride {
    pub road: Road,
    pub grid: Grid,
    pub wheelbase: f64,
    pub linear: Response,
    pub nonlinear: Response,
    pub frequency: FrequencyDomain,
    /// The nonlinear run's lift-off intervals in the window, per tire, for the plots.
    pub lift_off: [Vec<(f64, f64)>; 2],
    /// The other contacts (a backrest) of the nonlinear run: name, time off and time clamped in
    /// the window (s).
    pub other_contacts: Vec<(String, f64, f64)>,
    /// Contact switches located in the nonlinear run.
    pub events: usize,
    /// The nonlinear run's warnings, as text.
    pub warnings: Vec<String>,
}

/// The linearization at the equilibrium, with what the rides need of it.
pub struct Linear<'a> {
    pub lin: &'a Linearization,
    pub points: &'a PointJacobian,
    pub static_loads: [f64; 2],
    pub wheelbase: f64,
}

fn err<E: std::fmt::Display>(what: &str) -> impl Fn(E) -> String + '_ {
    move |e| format!("{what}: {e}")
}

/// The time in `[t0, t1]` covered by `intervals` (an open end runs to `t1`).
fn covered(intervals: &[(f64, Option<f64>)], t0: f64, t1: f64) -> f64 {
    intervals
        .iter()
        .map(|&(a, b)| (b.unwrap_or(t1).min(t1) - a.max(t0)).max(0.0))
        .sum()
}

/// Weighted measures and spectrum of `a` over the window.
fn weighted(
    a: &[f64],
    weighting: FrequencyWeighting,
    grid: &Grid,
) -> Result<(VibrationMeasures, Spectrum), String> {
    let filter = WeightingFilter::new(weighting, grid.rate()).map_err(err("weighting"))?;
    let w = filter.apply(a);
    let window = &w[grid.window()];
    let measures = vibration_measures(window, grid.rate(), TAU).map_err(err("measures"))?;
    let spectrum = welch(window, grid.rate(), Some(SEGMENT)).map_err(err("spectrum"))?;
    Ok((measures, spectrum))
}

/// The readings of a history's specific forces (ground axes, gravity removed).
fn response(
    saddle_y: &[f64],
    bar: (&[f64], &[f64]),
    grid: &Grid,
    wheels: [WheelLoad; 2],
    loads: [Vec<f64>; 2],
) -> Result<Response, String> {
    let (saddle, saddle_spectrum) = weighted(saddle_y, FrequencyWeighting::Wk, grid)?;
    let (handlebar, handlebar_spectrum) = weighted(bar.1, FrequencyWeighting::Wh, grid)?;
    let (handlebar_x, _) = weighted(bar.0, FrequencyWeighting::Wh, grid)?;
    Ok(Response {
        handlebar_hv: handlebar.rms.hypot(handlebar_x.rms),
        saddle,
        handlebar,
        handlebar_x,
        saddle_spectrum,
        handlebar_spectrum,
        wheels,
        loads,
    })
}

fn minus_gravity(v: &[f64], g: f64) -> Vec<f64> {
    v.iter().map(|x| x - g).collect()
}

/// The tire laws `F(δ, δ̇)` (unclamped) of a history, per tire and sample of the window.
fn tire_laws<M: Model>(
    model: &M,
    p: &M::Params,
    h: &TimeHistory,
    window: std::ops::Range<usize>,
) -> Result<[Vec<f64>; 2], String> {
    let info = model.info();
    let nc = info.contacts.len();
    let idx = TIRES.map(|t| info.contacts.iter().position(|c| c == t));
    let [Some(f), Some(r)] = idx else {
        return Err(format!("the model needs the contacts {TIRES:?}"));
    };
    let mut scratch = model.scratch();
    let mut out = vec![0.0; 3 * nc];
    let (mut front, mut rear) = (Vec::new(), Vec::new());
    for k in window {
        let q: Vec<f64> = h.q.column(k).iter().copied().collect();
        let qd: Vec<f64> = h.qd.column(k).iter().copied().collect();
        let u: Vec<f64> = h.u.column(k).iter().copied().collect();
        let ud: Vec<f64> = h.ud.column(k).iter().copied().collect();
        model
            .contact_laws(
                p,
                &State::new(h.t[k], &q, &qd, &u, &ud),
                &mut scratch,
                &mut out,
            )
            .map_err(err("contact laws"))?;
        front.push(out[f]);
        rear.push(out[r]);
    }
    Ok([front, rear])
}

/// `Σ |W|² |a|² Aₖ²/2` on the road's lines for the vertical acceleration of `point`.
fn line_sum(
    lin: &Linearization,
    points: &PointJacobian,
    road: &Road,
    wheelbase: f64,
    point: &str,
    weighting: FrequencyWeighting,
) -> Result<f64, String> {
    let k = points
        .points
        .iter()
        .position(|p| p == point)
        .ok_or_else(|| format!("no point {point}"))?;
    let jy = points.jacobian.row(2 * k + 1);
    let delays = [0.0, wheelbase / road.speed];
    let mut sum = 0.0;
    for (&n, &a) in road.felt.frequencies().iter().zip(road.felt.amplitudes()) {
        let f = road.speed * n;
        let x = frequency_response(lin, &delays, f).map_err(err("frequency response"))?;
        let w = 2.0 * PI * f;
        let acc = jy
            .iter()
            .zip(x.iter())
            .map(|(j, xi)| *xi * *j)
            .sum::<Complex<f64>>()
            * (w * w);
        sum += (weighting.gain(f) * acc.norm() * a).powi(2) / 2.0;
    }
    Ok(sum.sqrt())
}

/// The ride of `model` (linearized as `linear` at its equilibrium `q0`) over `road`.
pub fn ride<M: Model>(
    model: &M,
    p: &M::Params,
    q0: &[f64],
    linear: &Linear,
    road: Road,
) -> Result<Ride, String> {
    let g = p.get("g").map_err(err("parameter"))?;
    let grid = Grid::of(&road);
    let input = road_input(&road, &grid, linear.wheelbase)?;
    let (dq, dqd) = steady_start(linear.lin, &road, linear.wheelbase)?;
    let first = grid.first();
    let (t0, t1) = (first as f64 * grid.dt, grid.samples as f64 * grid.dt);

    // The linear model.
    let h = linear_response(
        linear.lin,
        &input,
        Some(linear.points),
        &ResponseOptions {
            grid: grid.sample_grid(),
            initial: Some((dq.clone(), dqd.clone())),
        },
    )
    .map_err(err("linear response"))?;
    let sf = |point: &str| {
        linear_specific_force(
            model.info(),
            linear.lin,
            linear.points,
            &h,
            point,
            g,
            SensorAxes::Ground,
        )
        .map_err(err("specific force"))
    };
    let (saddle, bar) = (sf(SADDLE)?, sf(HANDLEBAR)?);
    let laws = tire_laws(model, p, &h, grid.window())?;
    let wheels = [0, 1].map(|w| {
        let pulling = laws[w].iter().filter(|f| **f < 0.0).count() as f64 * grid.dt;
        WheelLoad::of(&laws[w], linear.static_loads[w], pulling, 0.0)
    });
    let linear_response = response(
        &minus_gravity(&saddle.y, g),
        (&bar.x, &minus_gravity(&bar.y, g)),
        &grid,
        wheels,
        laws,
    )?;

    // The nonlinear model on the same road under its moving hubs, from the same start.
    let start: Vec<f64> = q0.iter().zip(&dq).map(|(q, d)| q + d).collect();
    let under_hubs = terrain(&road, &grid, linear.wheelbase, q0)?;
    let run = simulate(
        model,
        p,
        &start,
        &dqd,
        &under_hubs,
        &SimulationOptions {
            grid: grid.sample_grid(),
            ..SimulationOptions::default()
        },
    )
    .map_err(err("simulation"))?;
    if !matches!(run.outcome, Outcome::Completed) {
        return Err(format!("the nonlinear run: {}", run.outcome));
    }
    let sf = |point: &str| {
        specific_force(model, p, &run.history, point, g, SensorAxes::Ground)
            .map_err(err("specific force"))
    };
    let (saddle, bar) = (sf(SADDLE)?, sf(HANDLEBAR)?);
    let contact = |name: &str| {
        run.contacts
            .iter()
            .find(|c| c.name == name)
            .ok_or_else(|| format!("no contact {name}"))
    };
    let tires = [contact(TIRES[0])?, contact(TIRES[1])?];
    let loads = tires.map(|c| c.force[grid.window()].to_vec());
    let wheels = [0, 1].map(|w| {
        WheelLoad::of(
            &loads[w],
            linear.static_loads[w],
            covered(&tires[w].lift_off, t0, t1),
            covered(&tires[w].clamped, t0, t1),
        )
    });
    let lift_off = tires.map(|c| {
        c.lift_off
            .iter()
            .map(|&(a, b)| (a.max(t0), b.unwrap_or(t1).min(t1)))
            .filter(|(a, b)| b > a)
            .collect()
    });
    let other_contacts = run
        .contacts
        .iter()
        .filter(|c| !TIRES.contains(&c.name.as_str()))
        .map(|c| {
            (
                c.name.clone(),
                covered(&c.lift_off, t0, t1),
                covered(&c.clamped, t0, t1),
            )
        })
        .collect();
    let nonlinear = response(
        &minus_gravity(&saddle.y, g),
        (&bar.x, &minus_gravity(&bar.y, g)),
        &grid,
        wheels,
        loads,
    )?;

    // The frequency domain.
    let saddle_lines = line_sum(
        linear.lin,
        linear.points,
        &road,
        linear.wheelbase,
        SADDLE,
        FrequencyWeighting::Wk,
    )?;
    let handlebar_lines = line_sum(
        linear.lin,
        linear.points,
        &road,
        linear.wheelbase,
        HANDLEBAR,
        FrequencyWeighting::Wh,
    )?;
    let mut saddle_continuous = comfort(
        linear.lin,
        linear.points,
        &ComfortOptions {
            point: SADDLE.into(),
            road: road.surface.class(),
            speed: road.speed,
            delays: vec![0.0, linear.wheelbase / road.speed],
            weighting: Weighting::Wk,
            band: RoadClass::time_band(road.speed),
            tolerance: 1e-9,
            samples: 400,
        },
    )
    .map_err(err("comfort"))?;
    // The class's spectrum scales with the heights squared.
    saddle_continuous.weighted_rms *= road.scale;
    saddle_continuous.rms *= road.scale;
    for d in &mut saddle_continuous.weighted_density {
        *d *= road.scale * road.scale;
    }

    Ok(Ride {
        wheelbase: linear.wheelbase,
        grid,
        linear: linear_response,
        nonlinear,
        frequency: FrequencyDomain {
            saddle_lines,
            handlebar_lines,
            saddle_continuous,
        },
        lift_off,
        other_contacts,
        events: run.stats.events,
        warnings: run.warnings.iter().map(|w| w.to_string()).collect(),
        road,
    })
}
