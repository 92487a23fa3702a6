//! The step responses in the report, the summary and the JSON: per speed the plots of every
//! coordinate, the rate jumps, the extremes and the warnings; then the comparison of the
//! speeds, a table and sentences made from the numbers.

use serde_json::{Map, Value, json};

use super::steps::{ENVELOPED, Extremes, IDEAL, NONLINEAR, StepAnalysis};
use super::{StepCase, Study};
use crate::report::{Block, Interval, Marker, Series, Table, TimePlot, plot::PALETTE, sig};

/// Fill colours of the shaded intervals, one per distinct label.
const SHADES: [&str; 3] = ["#ff9900", "#9467bd", "#17becf"];

/// Width and height of a step plot (px).
pub const PLOT_SIZE: (f64, f64) = (560.0, 300.0);

/// `a, b and c`.
fn and_list(items: &[String]) -> String {
    match items {
        [] => String::new(),
        [a] => a.clone(),
        [rest @ .., last] => format!("{} and {last}", rest.join(", ")),
    }
}

impl Study {
    /// `mode 3 (4.14 Hz, strain energy mostly in th_f)`.
    pub fn mode_label(&self, r: usize) -> String {
        let Some(m) = self.modes.modes.get(r) else {
            return format!("mode {}", r + 1);
        };
        let mostly = self
            .energy_shares
            .get(r)
            .and_then(|s| {
                s.iter()
                    .enumerate()
                    .max_by(|a, b| a.1.total_cmp(b.1))
                    .map(|(i, _)| i)
            })
            .and_then(|i| self.linearization.coordinates.get(i));
        match mostly {
            Some(c) => format!("mode {} ({} Hz, mostly {c})", r + 1, sig(m.frequency_hz, 3)),
            None => format!("mode {} ({} Hz)", r + 1, sig(m.frequency_hz, 3)),
        }
    }

    /// The exact pole of undamped mode `r` by the MAC pairing ([`mbody_core::pairing`]):
    /// `(Re λ, damped Hz)`.
    fn pole_of(&self, r: usize) -> Option<(f64, f64)> {
        self.shapes
            .pole_of(r)
            .map(|l| (l.re, l.im.abs() / (2.0 * std::f64::consts::PI)))
    }

    fn unit_of(&self, i: usize) -> &'static str {
        match self.info.coordinates.get(i).map(|c| c.si_unit.trim()) {
            Some("m") => "m",
            Some("1") => "rad",
            _ => "SI",
        }
    }

    /// The step-response section of the report.
    pub(super) fn step_part(&self) -> Vec<Block> {
        let mut b = vec![Block::Heading(1, "Step responses".into())];
        let inputs = &self.linearization.inputs;
        let grid = self.options.step.grid;
        if inputs.is_empty() {
            b.push(Block::Note(
                "The model has no inputs, so it has no step responses.".into(),
            ));
            return b;
        }
        let input_text = if inputs.len() == 2 {
            format!(
                "reaches the first input ({}) at t = 0 and the second ({}) t0 = wheelbase / v \
                 later",
                inputs[0], inputs[1]
            )
        } else {
            format!("reaches the input ({}) at t = 0", inputs.join(", "))
        };
        let radius = self.options.step.tire_radius.as_deref();
        b.push(Block::Paragraph(format!(
            "A step of height Y {input_text}. For every speed and every coordinate the plots \
             show the deviation from equilibrium δq(t) over {} s: the exact linear response to \
             the ideal step (solid; exact on the {} s grid by the \
             matrix exponential with a first-order hold, which is exact for a step), {}. The \
             dashed vertical line is t0. Through a damper on the input the ideal step is an \
             impulse: the rates jump by Δq̇ = M⁻¹ B_ud e_j Y at each step. The settled state \
             is solved from K δq = B_u Y {}, independently of the time response.",
            sig(grid.t_end, 4),
            sig(grid.dt, 3),
            match radius {
                Some(r) => format!(
                    "the linear response to the enveloped step (dashed: the path of the centre \
                     of a tire of radius {r} rolling over the edge, rate finite) and the \
                     nonlinear simulation with the same enveloped input (dashed), lift-off \
                     shaded"
                ),
                None => "no enveloped step or nonlinear simulation (no tire radius named)".into(),
            },
            if self.equilibrium.zero_stiffness.is_empty() {
                "directly (K is regular)"
            } else {
                "on the complement of the zero-stiffness directions (momentum fixes the rolling \
                 direction)"
            }
        )));
        let mut t = Table::new(
            "Step cases",
            &[
                "speed (m/s)",
                "step (m)",
                "rear delay t0 = wheelbase/v (s)",
                "responses",
            ],
        );
        for c in &self.steps {
            t.row([
                sig(c.speed, 4),
                sig(c.height, 4),
                c.delay.map_or("-".into(), |d| sig(d, 6)),
                if c.histories.is_empty() {
                    "not computed".to_string()
                } else {
                    c.histories
                        .iter()
                        .map(|h| h.label.clone())
                        .collect::<Vec<_>>()
                        .join("; ")
                },
            ]);
        }
        b.push(Block::Table(t));
        for c in &self.steps {
            b.extend(self.case_blocks(c, &c.analysis));
        }
        b.extend(self.comparison_blocks());
        b
    }

    fn case_blocks(&self, c: &StepCase, a: &StepAnalysis) -> Vec<Block> {
        let names = &self.linearization.coordinates;
        let v = sig(c.speed, 4);
        let mut b = vec![Block::Heading(
            2,
            format!("{v} m/s, step {} m", sig(c.height, 3)),
        )];
        for why in &a.not_computed {
            b.push(Block::Note(format!("{v} m/s: not computed: {why}.")));
        }
        if a.ideal.is_empty() {
            if let Some(nl) = &a.nonlinear {
                b.push(Block::Note(self.validity_sentence(c, nl)));
                b.push(Block::Gallery(gallery(c)));
            }
            return b;
        }
        let mut jumps = Vec::new();
        for j in &a.rate_jumps {
            let big = j.rates.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
            let moved: Vec<String> = j
                .rates
                .iter()
                .enumerate()
                .filter(|(_, x)| x.abs() > 1e-6 * big && big > 0.0)
                .map(|(i, x)| format!("{} by {} {}/s", names[i], sig(*x, 4), self.unit_of(i)))
                .collect();
            if !moved.is_empty() {
                jumps.push(format!(
                    "at t = {} s ({} steps) {}",
                    sig(j.time, 4),
                    j.input,
                    and_list(&moved)
                ));
            }
        }
        if !jumps.is_empty() {
            b.push(Block::Paragraph(format!(
                "Ideal step, rate jumps (the impulse of the input dampers): {}.",
                jumps.join("; ")
            )));
        }
        if !a.tension.is_empty() {
            let parts: Vec<String> = a
                .tension
                .iter()
                .map(|(label, contact, first, total)| {
                    format!(
                        "`{contact}` in the {label} response from {} s ({} s in all)",
                        sig(*first, 3),
                        sig(*total, 3)
                    )
                })
                .collect();
            b.push(Block::Note(format!(
                "{v} m/s: the linear model holds contacts with a negative deflection (the \
                 contact pulls): {}. A real contact lifts off there, so the linear answers are \
                 not physical then.",
                and_list(&parts)
            )));
        }
        if let Some(nl) = &a.nonlinear {
            b.push(Block::Note(self.validity_sentence(c, nl)));
            if !nl.warnings.is_empty() {
                let mut text = format!("{v} m/s, warnings of the {NONLINEAR} simulation:\n");
                for w in &nl.warnings {
                    text += &format!("  - {w}\n");
                }
                b.push(Block::Pre(text));
            }
        }
        b.push(Block::Gallery(gallery(c)));
        let mut header = vec![
            "coordinate",
            "ideal max",
            "ideal min",
            "ideal at t_end",
            "settled (exact)",
        ];
        if a.enveloped.is_some() {
            header.extend(["enveloped max", "enveloped min"]);
        }
        if a.nonlinear.is_some() {
            header.extend(["nonlinear max", "nonlinear min"]);
        }
        let mut t = Table::new(
            &format!(
                "Deviations from equilibrium at {v} m/s over {} s (m, rad)",
                sig(self.options.step.grid.t_end, 3)
            ),
            &header,
        );
        for (i, e) in a.ideal.iter().enumerate() {
            let mut row = vec![
                names[i].to_string(),
                sig(e.max, 4),
                sig(e.min, 4),
                sig(e.last, 4),
                a.settled
                    .as_ref()
                    .map_or("-".into(), |s| sig(clean(s[i], c.height), 4)),
            ];
            for ex in [
                a.enveloped.as_ref(),
                a.nonlinear.as_ref().map(|n| &n.extremes),
            ]
            .into_iter()
            .flatten()
            {
                if let Some(x) = ex.get(i) {
                    row.extend([sig(x.max, 4), sig(x.min, 4)]);
                }
            }
            t.row(row);
        }
        b.push(Block::Table(t));
        b
    }

    /// Whether the nonlinear run stayed within its limits, as a sentence.
    pub fn validity_sentence(&self, c: &StepCase, nl: &super::steps::NonlinearRun) -> String {
        let loops = nl.constraint_residual.map_or(String::new(), |r| {
            format!(
                " The loops stay closed to {r:.1e} (the largest row-scaled constraint residual of \
                 the samples, m or rad)."
            )
        });
        self.validity(c, nl) + &loops
    }

    fn validity(&self, c: &StepCase, nl: &super::steps::NonlinearRun) -> String {
        let v = sig(c.speed, 4);
        if let Some((t, reason)) = &nl.stopped {
            return format!(
                "{v} m/s: the nonlinear simulation DIVERGED and was stopped at t = {} s: {reason}; \
                 its curves end there.",
                sig(*t, 4)
            );
        }
        match nl.first_warning {
            None => format!(
                "{v} m/s: the nonlinear simulation stays within every limit (no lift-off, no \
                 penetration beyond the limit, no distance or angle out of range): it is inside \
                 the model's range of validity."
            ),
            Some(t) => {
                let offs = nl.lift_off.len();
                let lift = if offs > 0 {
                    let rolling = crate::core::simulate::rolling_note(&self.info)
                        .map_or(String::new(), |n| format!(" {n}"));
                    format!(
                        " Contacts lift off {offs} time(s) in all; a contact that lets go is taken \
                         to recover its shape at once (the energy it held counts as \
                         dissipated).{rolling}"
                    )
                } else {
                    String::new()
                };
                format!(
                    "{v} m/s: the nonlinear model is OUTSIDE its range of validity from {} s on: \
                     {}.{lift} Its curves after that describe the equations, not the real system; the \
                     enveloped linear response beside them is no better there (it assumes every \
                     contact holds).",
                    sig(t, 3),
                    and_list(&nl.kinds)
                )
            }
        }
    }

    /// The analysed cases with their analyses.
    fn analysed(&self) -> Vec<(&StepCase, &StepAnalysis)> {
        self.steps
            .iter()
            .map(|c| (c, &c.analysis))
            .filter(|(_, a)| !a.ideal.is_empty())
            .collect()
    }

    fn comparison_blocks(&self) -> Vec<Block> {
        let cases = self.analysed();
        if cases.is_empty() {
            return Vec::new();
        }
        let names = &self.linearization.coordinates;
        let mut b = vec![Block::Heading(2, "Comparison of the speeds".into())];
        let mut header = vec!["speed (m/s)".to_string()];
        header.extend(names.iter().map(|n| format!("max|δ{n}|")));
        let header_ref: Vec<&str> = header.iter().map(String::as_str).collect();
        let mut t = Table::new(
            "Peaks of the ideal-step linear response (m, rad)",
            &header_ref,
        );
        for (c, a) in &cases {
            let mut row = vec![sig(c.speed, 4)];
            row.extend(a.ideal.iter().map(|e| sig(e.peak(), 3)));
            t.row(row);
        }
        b.push(Block::Table(t));
        let mut t = Table::new(
            "Settling, dominant modes and the nonlinear run",
            &[
                "speed (m/s)",
                "t0 (s)",
                "settling time (s)",
                "heights off, last fifth (m)",
                "most energy at the steps",
                "still ringing at t_end",
                "t0 in periods of it",
                "nonlinear",
            ],
        );
        for (c, a) in &cases {
            let (impact, lasting) = dominant_modes(a);
            let t0 = a
                .input_times
                .last()
                .copied()
                .filter(|_| a.input_times.len() > 1);
            let periods = match (t0, lasting) {
                (Some(t0), Some(r)) => sig(t0 * self.modes.modes[r].frequency_hz, 3),
                _ => "-".into(),
            };
            t.row([
                sig(c.speed, 4),
                t0.map_or("-".into(), |t| sig(t, 4)),
                settling_text(a),
                off_at_end(a).map_or("-".into(), |x| sig(x, 3)),
                impact.map_or("-".into(), |r| self.mode_label(r)),
                lasting.map_or("-".into(), |r| self.mode_label(r)),
                periods,
                a.nonlinear.as_ref().map_or("not computed".into(), |n| {
                    if let Some((t, _)) = &n.stopped {
                        format!("DIVERGED (stopped at {} s)", sig(*t, 3))
                    } else if n.first_warning.is_some() {
                        format!("OUT OF RANGE ({} lift-offs)", n.lift_off.len())
                    } else {
                        "within limits".into()
                    }
                }),
            ]);
        }
        b.push(Block::Table(t));
        for s in self.step_comparison() {
            b.push(Block::Paragraph(s));
        }
        b
    }

    /// The comparison of the speeds in sentences, each drawn from the numbers.
    pub fn step_comparison(&self) -> Vec<String> {
        let cases = self.analysed();
        let names = &self.linearization.coordinates;
        let mut out = Vec::new();
        if cases.is_empty() {
            return out;
        }
        let speeds = |c: &StepCase| format!("{} m/s", sig(c.speed, 3));
        // Peaks: for the coordinates with the largest peaks relative to their smallest.
        let n = names.len();
        let mut spreads: Vec<(usize, usize, usize, f64)> = (0..n)
            .filter_map(|i| {
                let peaks: Vec<f64> = cases.iter().map(|(_, a)| a.ideal[i].peak()).collect();
                let (hi, _) = peaks.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1))?;
                let (lo, _) = peaks.iter().enumerate().min_by(|a, b| a.1.total_cmp(b.1))?;
                (peaks[lo] > 0.0).then(|| (i, hi, lo, peaks[hi] / peaks[lo]))
            })
            .collect();
        if cases.len() > 1 {
            spreads.sort_by(|a, b| b.3.total_cmp(&a.3));
            let parts: Vec<String> = spreads
                .iter()
                .take(3)
                .map(|&(i, hi, lo, ratio)| {
                    format!(
                        "{} (largest {} {} at {}, {}× the {} at {})",
                        names[i],
                        sig(cases[hi].1.ideal[i].peak(), 3),
                        self.unit_of(i),
                        speeds(cases[hi].0),
                        sig(ratio, 3),
                        sig(cases[lo].1.ideal[i].peak(), 3),
                        speeds(cases[lo].0)
                    )
                })
                .collect();
            let steady: Vec<String> = spreads
                .iter()
                .rev()
                .take(2)
                .map(|&(i, _, _, ratio)| format!("{} ({}×)", names[i], sig(ratio, 3)))
                .collect();
            out.push(format!(
                "Peaks: the speed matters most for {}; least for {}, whose peaks are nearly the \
                 same at every speed.",
                and_list(&parts),
                and_list(&steady)
            ));
        }
        // Timing of the rear step against the mode that rings longest.
        let timing: Vec<String> = cases
            .iter()
            .filter_map(|(c, a)| {
                let (_, lasting) = dominant_modes(a);
                let r = lasting?;
                let t0 = a.input_times.get(1)?;
                let [before, after, alone] = a.modal_around_last_step.as_ref()?;
                let (e0, e1, eb) = (before.get(r)?, after.get(r)?, alone.get(r)?);
                let f = self.modes.modes[r].frequency_hz;
                // E1 = E0 + Eb + 2 √(E0 Eb) cos φ, φ the phase between the two motions.
                let cos = (e1 - e0 - eb) / (2.0 * (e0 * eb).sqrt()).max(f64::MIN_POSITIVE);
                let how = if cos > 0.5 {
                    "it reinforces the motion the first step started"
                } else if cos < -0.5 {
                    "it partly cancels the motion the first step started"
                } else {
                    "the two motions are about a quarter period apart and neither reinforce \
                     nor cancel"
                };
                Some(format!(
                    "at {} t0 = {} s is {} periods of mode {}; the second step alone would give \
                     it {} J, and it takes it from {} J to {} J (cos φ = {}): {how}",
                    speeds(c),
                    sig(*t0, 3),
                    sig(t0 * f, 3),
                    r + 1,
                    sig(*eb, 3),
                    sig(*e0, 3),
                    sig(*e1, 3),
                    sig(cos, 2)
                ))
            })
            .collect();
        if !timing.is_empty() {
            out.push(format!(
                "The delay t0 decides how the two steps add up in the mode that rings longest: \
                 {}. Over the last fifth of the grid the heights are still up to {} off their \
                 settled values.",
                timing.join("; "),
                and_list(
                    &cases
                        .iter()
                        .map(|(c, a)| format!(
                            "{} m at {}",
                            off_at_end(a).map_or("-".into(), |x| sig(x, 3)),
                            speeds(c)
                        ))
                        .collect::<Vec<_>>()
                )
            ));
        }
        // Modes.
        let impacts: Vec<usize> = cases
            .iter()
            .filter_map(|(_, a)| dominant_modes(a).0)
            .collect();
        let lastings: Vec<usize> = cases
            .iter()
            .filter_map(|(_, a)| dominant_modes(a).1)
            .collect();
        if let (Some(&i0), Some(&l0)) = (impacts.first(), lastings.first()) {
            let same = |v: &[usize], x: usize| v.iter().all(|&y| y == x);
            let impact = if same(&impacts, i0) {
                format!("{} at every speed", self.mode_label(i0))
            } else {
                and_list(
                    &cases
                        .iter()
                        .filter_map(|(c, a)| {
                            dominant_modes(a)
                                .0
                                .map(|r| format!("{} at {}", self.mode_label(r), speeds(c)))
                        })
                        .collect::<Vec<_>>(),
                )
            };
            let decay = |r: usize| {
                self.pole_of(r).map_or(String::new(), |(re, _)| {
                    format!(
                        ", whose exact pole decays as exp({} t), a time constant of {} s",
                        sig(re, 3),
                        sig(-1.0 / re, 3)
                    )
                })
            };
            let lasting = if same(&lastings, l0) {
                format!("{} at every speed{}", self.mode_label(l0), decay(l0))
            } else {
                and_list(
                    &cases
                        .iter()
                        .filter_map(|(c, a)| {
                            dominant_modes(a).1.map(|r| {
                                format!("{} at {}{}", self.mode_label(r), speeds(c), decay(r))
                            })
                        })
                        .collect::<Vec<_>>(),
                )
            };
            out.push(format!(
                "Dominant modes (energy of the motion about the static deflection, projected on \
                 the undamped modes): the steps put the most energy into {impact}; at t_end the \
                 energy left is mostly in {lasting}. That mode sets the settling time."
            ));
        }
        // Settling.
        let settled: Vec<(f64, String)> = cases
            .iter()
            .filter_map(|(c, a)| {
                let t = a.settling.as_ref()?.time()??;
                Some((t, speeds(c)))
            })
            .collect();
        if let Some((_, a)) = cases.first()
            && let Some(s) = &a.settling
        {
            let which: Vec<String> = s
                .coordinates
                .iter()
                .map(|(i, _)| names[*i].to_string())
                .collect();
            let mut text = format!(
                "Settling (the heights the step raises, {}, each within {} m = {}% of Y of its \
                 settled value for good, followed up to {} s): ",
                and_list(&which),
                sig(s.band, 3),
                sig(100.0 * self.options.step.settling_band, 3),
                sig(s.horizon, 3)
            );
            let parts: Vec<String> = cases
                .iter()
                .map(|(c, a)| format!("{} s at {}", settling_text(a), speeds(c)))
                .collect();
            text += &and_list(&parts);
            if let (Some(fast), Some(slow)) = (
                settled.iter().min_by(|a, b| a.0.total_cmp(&b.0)),
                settled.iter().max_by(|a, b| a.0.total_cmp(&b.0)),
            ) && settled.len() > 1
            {
                text += &format!("; fastest at {}, slowest at {}", fast.1, slow.1);
            }
            text += ".";
            out.push(text);
        }
        // The nonlinear runs.
        let nl: Vec<String> = cases
            .iter()
            .filter_map(|(c, a)| {
                let n = a.nonlinear.as_ref()?;
                Some(match n.first_warning {
                    None => format!("within its limits at {}", speeds(c)),
                    Some(t) => format!(
                        "out of range at {} from {} s ({})",
                        speeds(c),
                        sig(t, 3),
                        and_list(&n.kinds)
                    ),
                })
            })
            .collect();
        if !nl.is_empty() {
            out.push(format!(
                "The nonlinear model with the enveloped step is {}. Where it is out of range \
                 only the linear ideal-step answer stands, as the linear model's own; neither \
                 curve is a prediction of the real system there.",
                and_list(&nl)
            ));
        }
        out
    }

    /// The `step_response` object of the JSON, keyed by speed as written in the options.
    pub(super) fn step_json(&self) -> Option<Value> {
        let names = &self.linearization.coordinates;
        let mut obj = Map::new();
        let all = self.steps.iter().map(|c| (c, &c.analysis));
        for (c, a) in all {
            let stats = |ex: &[Extremes], settled: Option<&Vec<f64>>| -> Value {
                let mut m = Map::new();
                for (i, e) in ex.iter().enumerate() {
                    let mut o = json!({"max": e.max, "min": e.min, "final": e.last});
                    if let Some(s) = settled {
                        o["settled"] = json!(clean(s[i], c.height));
                    }
                    m.insert(names[i].to_string(), o);
                }
                Value::Object(m)
            };
            let (impact, lasting) = dominant_modes(a);
            let mode_json = |r: Option<usize>| {
                r.map(|r| {
                    json!({"mode": r + 1, "frequency_hz": self.modes.modes[r].frequency_hz,
                           "label": self.mode_label(r)})
                })
            };
            let mut case = json!({
                "speed": c.speed,
                "height": c.height,
                "t0": a.input_times.get(1).copied().unwrap_or(0.0),
                "input_times": a.input_times,
                "t_end": self.options.step.grid.t_end,
                "dt": self.options.step.grid.dt,
                "coordinates": stats(&a.ideal, a.settled.as_ref()),
                "settled_residual": a.settled_residual,
                "rate_jumps": a.rate_jumps.iter().map(|j| json!({
                    "input": j.input, "time": j.time,
                    "rates": names.iter().zip(&j.rates).map(|(n, r)| (n.to_string(), json!(r)))
                        .collect::<Map<_, _>>(),
                })).collect::<Vec<_>>(),
                "modal_energy": {"peak": a.modal_peak, "final": a.modal_end,
                                 "most_at_steps": mode_json(impact),
                                 "most_at_end": mode_json(lasting)},
                "tension": a.tension.iter().map(|(h, c, t, d)| json!({
                    "history": h, "contact": c, "from": t, "duration": d})).collect::<Vec<_>>(),
                "not_computed": a.not_computed,
            });
            if let Some(s) = &a.settling {
                case["settling"] = json!({
                    "band": s.band,
                    "horizon": s.horizon,
                    "time": s.time().flatten(),
                    "settled_within_horizon": s.time().is_some_and(|t| t.is_some()),
                    "coordinates": s.coordinates.iter()
                        .map(|(i, t)| (names[*i].to_string(), json!(t)))
                        .collect::<Map<_, _>>(),
                });
            }
            if let Some(e) = &a.enveloped {
                case["enveloped"] = stats(e, None);
            }
            if let Some(n) = &a.nonlinear {
                case["nonlinear"] = json!({
                    "coordinates": stats(&n.extremes, None),
                    "lift_off": n.lift_off.iter().map(|(c, s, e)| json!({
                        "contact": c, "start": s, "end": e})).collect::<Vec<_>>(),
                    "warnings": n.warnings,
                    "within_limits": n.first_warning.is_none() && n.stopped.is_none(),
                    "diverged": n.stopped.as_ref().map(|(t, why)| json!({
                        "time": t, "reason": why.to_string()})),
                    "out_of_range_from": n.first_warning,
                    "validity": self.validity_sentence(c, n),
                    "steps": n.steps,
                    "constraint_residual": n.constraint_residual,
                });
            }
            obj.insert(c.speed.to_string(), case);
        }
        (!obj.is_empty()).then_some(Value::Object(obj))
    }
}

/// The step plots of a case as a gallery: (SVG, title).
fn gallery(c: &StepCase) -> Vec<(String, String)> {
    step_plots(c)
        .iter()
        .filter_map(|p| {
            let svg = p.to_svg(PLOT_SIZE.0, PLOT_SIZE.1).ok()?;
            Some((svg.finish(), p.title.clone()))
        })
        .collect()
}

/// A settled value of exactly zero when it is rounding next to the step height.
fn clean(x: f64, y: f64) -> f64 {
    if x.abs() <= 1e-12 * y.abs().max(f64::MIN_POSITIVE) {
        0.0
    } else {
        x
    }
}

/// The largest `|deviation − settled|` of the settling coordinates near the end of the grid.
fn off_at_end(a: &StepAnalysis) -> Option<f64> {
    a.residual_at_end
}

fn settling_text(a: &StepAnalysis) -> String {
    match a.settling.as_ref().map(|s| (s.time(), s.horizon)) {
        Some((Some(Some(t)), _)) => sig(t, 3),
        Some((Some(None), h)) => format!("> {}", sig(h, 3)),
        _ => "-".into(),
    }
}

/// The modes with the largest peak energy and the largest energy at the end.
fn dominant_modes(a: &StepAnalysis) -> (Option<usize>, Option<usize>) {
    let arg = |v: &[f64]| {
        v.iter()
            .enumerate()
            .filter(|(_, e)| **e > 0.0)
            .max_by(|a, b| a.1.total_cmp(b.1))
            .map(|(r, _)| r)
    };
    (arg(&a.modal_peak), arg(&a.modal_end))
}

/// One plot per coordinate of a step case, every history overlaid: the ideal-step linear
/// response solid, the enveloped-step ones dashed, lift-off shaded, `t0` marked.
pub fn step_plots(case: &StepCase) -> Vec<TimePlot> {
    let mut signals: Vec<&str> = Vec::new();
    for h in &case.histories {
        for (n, _) in &h.signals {
            if !signals.contains(&n.as_str()) {
                signals.push(n);
            }
        }
    }
    signals.iter().map(|name| step_plot(case, name)).collect()
}

/// The plot of signal `name` of a step case (see [`step_plots`]).
pub fn step_plot(case: &StepCase, name: &str) -> TimePlot {
    let series = case
        .histories
        .iter()
        .enumerate()
        .filter_map(|(k, h)| {
            let (_, y) = h.signals.iter().find(|(n, _)| n == name)?;
            let colour = match h.label.as_str() {
                IDEAL => PALETTE[0],
                ENVELOPED => PALETTE[2],
                NONLINEAR => PALETTE[1],
                _ => PALETTE[k % PALETTE.len()],
            };
            Some(Series {
                name: h.label.clone(),
                t: h.time.clone(),
                y: y.clone(),
                colour: Some(colour.to_string()),
                dashed: k > 0,
            })
        })
        .collect();
    let mut labels: Vec<&str> = Vec::new();
    let intervals = case
        .histories
        .iter()
        .flat_map(|h| h.intervals.iter())
        .map(|(label, a, b)| {
            let k = labels.iter().position(|l| l == label).unwrap_or_else(|| {
                labels.push(label);
                labels.len() - 1
            });
            Interval {
                start: *a,
                end: *b,
                label: label.clone(),
                colour: SHADES[k % SHADES.len()].into(),
            }
        })
        .collect();
    let markers = case
        .delay
        .map(|t0| Marker {
            t: t0,
            label: "t0".into(),
        })
        .into_iter()
        .collect();
    TimePlot {
        title: format!(
            "δ{name}: step {} m at {} m/s",
            sig(case.height, 3),
            sig(case.speed, 3)
        ),
        x_label: "t (s)".into(),
        y_label: format!("δ{name}"),
        series,
        markers,
        intervals,
        log_x: false,
    }
}
