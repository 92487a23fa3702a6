//! The suspension's kinematic curves in a study: the bench of [`mbody_core::kinematics`] run
//! once about the static equilibrium, and its curves as a report part, plots, a table and JSON.
//!
//! **The sweep.** The frame body ([`KinematicOptions::frame`]) is held at its attitude of the
//! static equilibrium (the ground of the bench: "vertical" is world `y`, perpendicular to the
//! ground line), every carried coordinate keeps its equilibrium value, and the driving
//! coordinate moves through [`KinematicOptions::travel`] (its own values, SI: from top-out
//! towards bottom-out, say). At each position the loops are closed by Newton (see
//! [`Bench`]), and the curves are taken against the wheel travel `w`, the axle's rise from the
//! first position:
//!
//! * the **axle path**: the axle's horizontal displacement `x − x₀` against `w` (negative:
//!   rearwards, the bike facing `+x`);
//! * the **leverage ratio** `−dw/ds` (wheel travel per shock stroke) and its reciprocal the
//!   **motion ratio** `−ds/dw`, with `s` the distance between the shock's eyes, both from the
//!   exact derivatives of the sweep;
//! * the **wheel rate** `k (ds/dw)² + F_s d²s/dw²` of the shock's linear coil `F_s = k (s − s₀)`
//!   (its rate `k` and free length `s₀` named by parameters), the stiffness the wheel feels;
//! * per gear, when [`KinematicOptions::chain`] is given: the **anti-squat** by the standard
//!   construction, the **chain growth** `ℓ − ℓ₀` of the upper run and the **pedal kickback**
//!   ([`mbody_core::kinematics::chain`]).
//!
//! The anti-squat's centre of mass is that of the bodies named in [`ChainOptions`], with their
//! mass parameters, at the equilibrium.
//!
//! The **sag** is the wheel travel at the driver's equilibrium value (linear interpolation
//! between positions), when the equilibrium lies within the travel.
//!
//! Names that do not exist (the frame, the driver, a point, a parameter) make the study fail
//! with an option error that lists the valid names; a sweep that cannot be done at these
//! parameters (a toggle within the travel, a curve that does not move) is kept as
//! [`KinematicAnalysis::not_computed`], with the reason, and every other part of the study
//! stands.

use mbody_core::kinematics::{
    AntiSquat, Bench, Curve, Drivetrain, KinematicsError, PointPath, SuspensionRatios, Travel,
};
use mbody_core::{Model, ModelInfo, Parameters};
use serde_json::{Value, json};

use super::{Study, StudyError};
use crate::report::drawing;
use crate::report::plot::PALETTE;
use crate::report::{Block, Series, Table, TimePlot, sig};

/// The size of a kinematic plot (px).
pub const PLOT_SIZE: (f64, f64) = (560.0, 320.0);

/// What the kinematic sweep of a study moves and reads (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct KinematicOptions {
    /// The body held as the bench's ground (its own coordinates held).
    pub frame: String,
    /// The driving coordinate.
    pub driver: String,
    /// The driver's values (its own units, SI) and the number of positions.
    pub travel: Travel,
    /// The rear axle: a point of the model.
    pub axle: String,
    /// The shock.
    pub shock: ShockSpring,
    /// The drivetrain, for anti-squat, chain growth and pedal kickback.
    pub chain: Option<ChainOptions>,
}

/// The shock: its eyes and the parameters of its linear coil.
#[derive(Debug, Clone, PartialEq)]
pub struct ShockSpring {
    /// The two eyes (points of the model).
    pub eyes: (String, String),
    /// The parameter of the spring rate `k` (N/m).
    pub rate: String,
    /// The parameter of the free length `s₀` (m).
    pub free_length: String,
}

/// The drivetrain and the anti-squat construction's data; radii are named by parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainOptions {
    /// The chainring's centre (the bottom bracket, a point of the frame).
    pub chainring: String,
    /// The parameter of the chainring's pitch radius.
    pub chainring_radius: String,
    /// The parameters of the cogs' pitch radii, one gear each.
    pub cogs: Vec<String>,
    /// A second point of the link that carries the axle (the axle is the first).
    pub axle_link: String,
    /// The parameter of the rear tire's radius.
    pub rear_radius: String,
    /// A point straight above the front contact (the front axle).
    pub front_contact: String,
    /// The bodies of bike and rider, each with the parameter of its mass: their centre of
    /// mass at the equilibrium is the anti-squat's reference height.
    pub centre_of_mass: Vec<(String, String)>,
}

/// The curves of one gear.
#[derive(Debug, Clone, PartialEq)]
pub struct GearCurves {
    /// The cog's parameter.
    pub cog: String,
    /// Its pitch radius (m).
    pub cog_radius: f64,
    /// Anti-squat (%).
    pub anti_squat: Vec<f64>,
    /// Chain growth (m).
    pub chain_growth: Curve,
    /// Pedal kickback (rad).
    pub kickback: Curve,
}

/// The curves of the sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct KinematicCurves {
    /// The driver's values.
    pub driver: Vec<f64>,
    /// The wheel travel `w` (m).
    pub travel: Curve,
    /// The axle's world path (m).
    pub axle: PointPath,
    /// The shock's length, motion and leverage ratios.
    pub ratios: SuspensionRatios,
    /// The wheel rate (N/m).
    pub wheel_rate: Vec<f64>,
    /// The force at the wheel that balances the coil (N).
    pub wheel_force: Vec<f64>,
    /// Per gear.
    pub gears: Vec<GearCurves>,
    /// The largest loop residual `|Φ|∞` over the sweep.
    pub max_residual: f64,
    /// The wheel travel at the driver's equilibrium value, when it lies within the travel (m).
    pub sag: Option<f64>,
}

/// The kinematic part of a study.
#[derive(Debug, Clone, PartialEq)]
pub struct KinematicAnalysis {
    /// What was asked.
    pub options: KinematicOptions,
    /// The curves, or `None` when the sweep could not be done.
    pub curves: Option<KinematicCurves>,
    /// Why the sweep could not be done.
    pub not_computed: Option<String>,
}

/// The names of `options` checked against `info` and the parameters: an option error naming
/// what is valid.
fn check_names<P: Parameters>(
    info: &ModelInfo,
    p: &P,
    o: &KinematicOptions,
) -> Result<(), StudyError> {
    let list = |v: Vec<&str>| v.join(", ");
    if !info.bodies.iter().any(|b| b.name == o.frame) {
        return Err(StudyError::Option(format!(
            "kinematics: no body is named `{}`; the bodies are: {}",
            o.frame,
            list(info.bodies.iter().map(|b| b.name.as_str()).collect())
        )));
    }
    if info.coordinate_index(&o.driver).is_none() {
        return Err(StudyError::Option(format!(
            "kinematics: no coordinate is named `{}`; the coordinates are: {}",
            o.driver,
            list(info.coordinates.iter().map(|c| c.name.as_str()).collect())
        )));
    }
    let mut points = vec![&o.axle, &o.shock.eyes.0, &o.shock.eyes.1];
    let mut params = vec![&o.shock.rate, &o.shock.free_length];
    if let Some(c) = &o.chain {
        points.extend([&c.chainring, &c.axle_link, &c.front_contact]);
        params.extend([&c.chainring_radius, &c.rear_radius]);
        params.extend(&c.cogs);
        for (body, mass) in &c.centre_of_mass {
            points.push(body);
            params.push(mass);
        }
    }
    for name in points {
        if info.point_index(name).is_none() {
            return Err(StudyError::Option(format!(
                "kinematics: no point is named `{name}`; the points are: {}",
                list(info.points.iter().map(|p| p.name.as_str()).collect())
            )));
        }
    }
    for name in params {
        if p.get(name).is_err() {
            return Err(StudyError::Option(format!(
                "kinematics: no parameter is named `{name}`; the parameters are: {}",
                list(info.params.iter().map(|s| s.name.as_str()).collect())
            )));
        }
    }
    Ok(())
}

/// The sweep of `o` about the equilibrium `q_eq` (see the module docs).
pub(super) fn compute<M: Model>(
    model: &M,
    p: &M::Params,
    q_eq: &[f64],
    o: &KinematicOptions,
) -> Result<KinematicAnalysis, StudyError> {
    let info = model.info();
    check_names(info, p, o)?;
    let (curves, not_computed) = match curves(model, p, q_eq, o) {
        Ok(c) => (Some(c), None),
        Err(e) => (None, Some(e.to_string())),
    };
    Ok(KinematicAnalysis {
        options: o.clone(),
        curves,
        not_computed,
    })
}

/// A parameter's value; the names were checked.
fn param<P: Parameters>(p: &P, name: &str) -> Result<f64, KinematicsError> {
    p.get(name).map_err(|e| {
        KinematicsError::Analysis(mbody_core::AnalysisError::InvalidOption {
            option: "parameter",
            value: format!("`{name}`: {e}"),
            expected: "a parameter of the model",
        })
    })
}

fn curves<M: Model>(
    model: &M,
    p: &M::Params,
    q_eq: &[f64],
    o: &KinematicOptions,
) -> Result<KinematicCurves, KinematicsError> {
    let bench = Bench::holding_body(model.info(), &o.frame, &o.driver)?;
    let sweep = bench.sweep(model, p, q_eq, &o.travel)?;
    let travel = sweep.wheel_travel(&o.axle)?;
    let shock = sweep.distance(&o.shock.eyes.0, &o.shock.eyes.1)?;
    let ratios = SuspensionRatios::new(&sweep, &shock, &travel)?;
    let (k, rest) = (param(p, &o.shock.rate)?, param(p, &o.shock.free_length)?);
    let spring = |s: f64| (k * (s - rest), k);
    let mut gears = Vec::new();
    if let Some(c) = &o.chain {
        let chainring_radius = param(p, &c.chainring_radius)?;
        let rear_radius = param(p, &c.rear_radius)?;
        let centre_of_mass = centre_of_mass(model, p, q_eq, &c.centre_of_mass)?;
        for cog in &c.cogs {
            let drivetrain = Drivetrain {
                chainring: c.chainring.clone(),
                chainring_radius,
                cog: o.axle.clone(),
                cog_radius: param(p, cog)?,
            };
            let anti = sweep.anti_squat(&AntiSquat {
                drivetrain: drivetrain.clone(),
                axle_link: (o.axle.clone(), c.axle_link.clone()),
                rear_radius,
                front_contact: c.front_contact.clone(),
                centre_of_mass,
            })?;
            gears.push(GearCurves {
                cog: cog.clone(),
                cog_radius: drivetrain.cog_radius,
                anti_squat: anti.iter().map(|a| a.percent).collect(),
                chain_growth: sweep.chain_growth(&drivetrain)?,
                kickback: sweep.pedal_kickback(&drivetrain)?,
            });
        }
    }
    let driver = sweep.driver_values();
    let sag = sag(&driver, &travel.value, q_eq[sweep.driver]);
    Ok(KinematicCurves {
        wheel_rate: ratios.wheel_rate(spring),
        wheel_force: ratios.wheel_force(spring),
        axle: sweep.point(&o.axle)?,
        max_residual: sweep.max_residual(),
        driver,
        travel,
        ratios,
        gears,
        sag,
    })
}

/// The centre of mass `Σ mᵢ cᵢ / Σ mᵢ` of `bodies` (centre point, mass parameter) at `q`.
fn centre_of_mass<M: Model>(
    model: &M,
    p: &M::Params,
    q: &[f64],
    bodies: &[(String, String)],
) -> Result<[f64; 2], KinematicsError> {
    let config = drawing::configuration(model, p, q, &mut model.scratch())
        .map_err(|e| bad_centre(&e.to_string()))?;
    let (mut m, mut x, mut y) = (0.0, 0.0, 0.0);
    for (body, mass) in bodies {
        let i = model
            .info()
            .point_index(body)
            .ok_or_else(|| bad_centre(body))?;
        let mass = param(p, mass)?;
        m += mass;
        x += mass * config.points[i].0;
        y += mass * config.points[i].1;
    }
    if m.is_nan() || m <= 0.0 {
        return Err(mbody_core::AnalysisError::InvalidOption {
            option: "centre_of_mass",
            value: format!("a total mass of {m} kg"),
            expected: "bodies whose masses add up to a positive number",
        }
        .into());
    }
    Ok([x / m, y / m])
}

fn bad_centre(what: &str) -> KinematicsError {
    mbody_core::AnalysisError::InvalidOption {
        option: "centre_of_mass",
        value: what.to_string(),
        expected: "bodies of the model, drawn at the equilibrium",
    }
    .into()
}

/// `w` at the driver value `e` by linear interpolation, or `None` outside the travel.
fn sag(driver: &[f64], w: &[f64], e: f64) -> Option<f64> {
    driver.windows(2).zip(w.windows(2)).find_map(|(d, w)| {
        let (lo, hi) = (d[0].min(d[1]), d[0].max(d[1]));
        (lo <= e && e <= hi).then(|| w[0] + (w[1] - w[0]) * (e - d[0]) / (d[1] - d[0]))
    })
}

/// `v` scaled by `f`.
fn scaled(v: &[f64], f: f64) -> Vec<f64> {
    v.iter().map(|x| x * f).collect()
}

impl KinematicCurves {
    fn series(&self, name: &str, y: Vec<f64>, i: usize) -> Series {
        Series {
            name: name.into(),
            t: scaled(&self.travel.value, 1e3),
            y,
            colour: Some(PALETTE[i % PALETTE.len()].to_string()),
            dashed: false,
        }
    }

    fn plot(&self, title: &str, y_label: &str, series: Vec<Series>) -> TimePlot {
        TimePlot {
            title: title.into(),
            x_label: "wheel travel w (mm)".into(),
            y_label: y_label.into(),
            series,
            ..TimePlot::default()
        }
    }

    /// The plots: file stem, caption and plot, in the report's order.
    pub fn plots(&self) -> Vec<(&'static str, String, TimePlot)> {
        let x0 = self.axle.x.value[0];
        let axle: Vec<f64> = self.axle.x.value.iter().map(|x| 1e3 * (x - x0)).collect();
        let mut out = vec![
            (
                "kinematics_axle_path",
                "The axle path: the rear axle's horizontal displacement against its rise, the \
                 frame held (negative: rearwards)."
                    .to_string(),
                self.plot(
                    "Axle path",
                    "x − x₀ (mm)",
                    vec![self.series("axle", axle, 0)],
                ),
            ),
            (
                "kinematics_leverage_ratio",
                "The leverage ratio −dw/ds, wheel travel per shock stroke (falling: progressive)."
                    .to_string(),
                self.plot(
                    "Leverage ratio",
                    "−dw/ds",
                    vec![self.series("leverage ratio", self.ratios.leverage_ratio.clone(), 0)],
                ),
            ),
            (
                "kinematics_wheel_rate",
                "The wheel rate k (ds/dw)² + F_s d²s/dw² of the shock's coil.".to_string(),
                self.plot(
                    "Wheel rate",
                    "N/mm",
                    vec![self.series("wheel rate", scaled(&self.wheel_rate, 1e-3), 0)],
                ),
            ),
        ];
        if !self.gears.is_empty() {
            let each = |f: &dyn Fn(&GearCurves) -> Vec<f64>| -> Vec<Series> {
                self.gears
                    .iter()
                    .enumerate()
                    .map(|(i, g)| self.series(&g.cog, f(g), i))
                    .collect()
            };
            out.push((
                "kinematics_anti_squat",
                "Anti-squat per gear: the anti-squat line's height at the front contact over \
                 the centre of mass's height (100 %: the chain's pull balances the load \
                 transfer)."
                    .to_string(),
                self.plot("Anti-squat", "%", each(&|g| g.anti_squat.clone())),
            ));
            out.push((
                "kinematics_chain_growth",
                "Chain growth per gear: the upper run's lengthening from the first position."
                    .to_string(),
                self.plot(
                    "Chain growth",
                    "mm",
                    each(&|g| scaled(&g.chain_growth.value, 1e3)),
                ),
            ));
        }
        out
    }

    /// The table at eleven positions (every tenth of the travel).
    pub fn table(&self) -> Table {
        let mut header: Vec<String> = [
            "w (mm)",
            "driver",
            "axle x − x₀ (mm)",
            "shock (mm)",
            "leverage ratio",
            "motion ratio",
            "wheel rate (N/mm)",
        ]
        .map(String::from)
        .to_vec();
        for g in &self.gears {
            let n = &g.cog;
            header.push(format!("anti-squat {n} (%)"));
            header.push(format!("chain growth {n} (mm)"));
            header.push(format!("kickback {n} (deg)"));
        }
        let refs: Vec<&str> = header.iter().map(String::as_str).collect();
        let mut t = Table::new("Suspension kinematics over the travel", &refs);
        let n = self.driver.len();
        let mut rows: Vec<usize> = (0..=10).map(|i| (i * (n - 1) + 5) / 10).collect();
        rows.dedup();
        let x0 = self.axle.x.value[0];
        for k in rows {
            let mut row = vec![
                sig(1e3 * self.travel.value[k], 4),
                sig(self.driver[k], 6),
                sig(1e3 * (self.axle.x.value[k] - x0), 4),
                sig(1e3 * self.ratios.shock_length[k], 5),
                sig(self.ratios.leverage_ratio[k], 4),
                sig(self.ratios.motion_ratio[k], 4),
                sig(1e-3 * self.wheel_rate[k], 4),
            ];
            for g in &self.gears {
                row.push(sig(g.anti_squat[k], 4));
                row.push(sig(1e3 * g.chain_growth.value[k], 4));
                row.push(sig(g.kickback.value[k].to_degrees(), 4));
            }
            t.row(row);
        }
        t
    }

    /// What the curves say, in sentences.
    pub fn sentences(&self) -> Vec<String> {
        let last = self.driver.len() - 1;
        let r = &self.ratios;
        let stroke = r.shock_length[0] - r.shock_length[last];
        let (lr0, lr1) = (r.leverage_ratio[0], r.leverage_ratio[last]);
        let progression = 100.0 * (lr0 - lr1) / lr0;
        let mut s = vec![format!(
            "Over the travel the axle rises {} mm while the shock strokes {} mm (mean leverage \
             ratio {}); the leverage ratio goes from {} to {}, {} % {}; the wheel rate from {} \
             to {} N/mm. The loops close to |Φ| ≤ {:.1e} at every position.",
            sig(1e3 * self.travel.value[last], 4),
            sig(1e3 * stroke, 4),
            sig(self.travel.value[last] / stroke, 4),
            sig(lr0, 4),
            sig(lr1, 4),
            sig(progression.abs(), 3),
            if progression >= 0.0 {
                "progressive"
            } else {
                "regressive"
            },
            sig(1e-3 * self.wheel_rate[0], 4),
            sig(1e-3 * self.wheel_rate[last], 4),
            self.max_residual,
        )];
        if let Some(sag) = self.sag {
            s.push(format!(
                "At the static equilibrium the wheel sits {} mm into its travel ({} %).",
                sig(1e3 * sag, 4),
                sig(100.0 * sag / self.travel.value[last], 3)
            ));
        }
        for g in &self.gears {
            s.push(format!(
                "With the cog `{}` ({} mm pitch radius): anti-squat {} % at the top of the \
                 travel, {} % at the end; the chain grows {} mm and the pedals kick back {}°.",
                g.cog,
                sig(1e3 * g.cog_radius, 4),
                sig(g.anti_squat[0], 4),
                sig(g.anti_squat[last], 4),
                sig(1e3 * g.chain_growth.value[last], 4),
                sig(g.kickback.value[last].to_degrees(), 4),
            ));
        }
        s
    }
}

impl KinematicAnalysis {
    /// The `kinematics` object of the JSON: every curve over the travel, SI.
    pub fn to_json(&self) -> Value {
        let o = &self.options;
        let mut v = json!({
            "frame": o.frame,
            "driver": o.driver,
            "axle": o.axle,
            "shock": [o.shock.eyes.0, o.shock.eyes.1],
            "not_computed": self.not_computed,
        });
        if let Some(c) = &self.curves {
            v["driver_values"] = json!(c.driver);
            v["wheel_travel"] = json!(c.travel.value);
            v["axle_x"] = json!(c.axle.x.value);
            v["axle_y"] = json!(c.axle.y.value);
            v["shock_length"] = json!(c.ratios.shock_length);
            v["motion_ratio"] = json!(c.ratios.motion_ratio);
            v["leverage_ratio"] = json!(c.ratios.leverage_ratio);
            v["wheel_rate"] = json!(c.wheel_rate);
            v["wheel_force"] = json!(c.wheel_force);
            v["max_residual"] = json!(c.max_residual);
            v["sag"] = json!(c.sag);
            v["gears"] = c
                .gears
                .iter()
                .map(|g| {
                    json!({
                        "cog": g.cog,
                        "cog_radius": g.cog_radius,
                        "anti_squat": g.anti_squat,
                        "chain_growth": g.chain_growth.value,
                        "pedal_kickback": g.kickback.value,
                    })
                })
                .collect();
        }
        v
    }
}

impl Study {
    /// The report's part on the suspension kinematics, when the options ask for it.
    pub(super) fn kinematics_part(&self) -> Vec<Block> {
        let Some(k) = &self.kinematics else {
            return Vec::new();
        };
        let o = &k.options;
        let mut b = vec![Block::Heading(1, "Suspension kinematics".into())];
        b.push(Block::Paragraph(format!(
            "The frame `{}` is held at its attitude of the static equilibrium and `{}` is moved \
             from {} to {} in {} positions; at each the loops Φ(q) = 0 are closed by Newton. \
             The wheel travel w is the rise of `{}` from the first position; s is the distance \
             between `{}` and `{}`, with exact derivatives along the path. The wheel rate is \
             k (ds/dw)² + F_s d²s/dw² with k = `{}` and F_s = k (s − `{}`).",
            o.frame,
            o.driver,
            sig(o.travel.from, 6),
            sig(o.travel.to, 6),
            o.travel.positions,
            o.axle,
            o.shock.eyes.0,
            o.shock.eyes.1,
            o.shock.rate,
            o.shock.free_length,
        )));
        let Some(c) = &k.curves else {
            b.push(Block::Note(format!(
                "The kinematic sweep is not computed: {}.",
                k.not_computed.as_deref().unwrap_or("no reason given")
            )));
            return b;
        };
        for s in c.sentences() {
            b.push(Block::Paragraph(s));
        }
        b.push(Block::Table(c.table()));
        for (_, caption, plot) in c.plots() {
            if let Ok(svg) = plot.to_svg(PLOT_SIZE.0, PLOT_SIZE.1) {
                b.push(Block::Figure {
                    svg: svg.finish(),
                    caption,
                });
            }
        }
        b
    }
}

#[cfg(test)]
mod tests {
    use super::sag;

    #[test]
    fn sag_interpolates_within_the_travel_and_is_none_outside() {
        let d = [0.0, -0.1, -0.2];
        let w = [0.0, 0.04, 0.1];
        assert_eq!(sag(&d, &w, -0.05), Some(0.02));
        assert_eq!(sag(&d, &w, -0.2), Some(0.1));
        assert_eq!(sag(&d, &w, 0.1), None);
        assert_eq!(sag(&d, &w, f64::NAN), None);
    }
}
