//! The renderings of a [`Study`]: report blocks (shared by the terminal summary and the HTML
//! report), JSON, and the files of the report.

use std::path::{Path, PathBuf};

use mbody_core::{ConstraintKind, ModeKind};
use nalgebra::DMatrix;
use serde_json::{Map, Value, json};

use super::comfort::{FIGURE as COMFORT_FIGURE, PLOT_SIZE as COMFORT_PLOT};
use super::kinds::{PoleNumbers, mode_frequency, mode_kind_name};
use super::kinematics::PLOT_SIZE as KINEMATICS_PLOT;
use super::sensitivity::CHART_WIDTH as SENSITIVITY_CHART;
use super::step_report::{PLOT_SIZE, step_plots};
use super::{Study, StudyError};
use crate::report::{Block, HtmlReport, Table, sig, write_figure, write_file};
use mbody_core::display::unit as display_unit;

/// `name +0.93, other −0.41` for the first `n` components.
pub(super) fn dominant(components: &[(String, f64)], n: usize) -> String {
    components
        .iter()
        .take(n)
        .map(|(name, v)| format!("{name} {v:+.2}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn matrix_table(title: &str, names: &[String], a: &DMatrix<f64>) -> Table {
    let mut header = vec![""];
    header.extend(names.iter().map(String::as_str));
    let mut t = Table::new(title, &header);
    for (i, name) in names.iter().enumerate() {
        let mut row = vec![name.to_string()];
        row.extend((0..names.len()).map(|j| {
            let v = a[(i, j)];
            if v.abs() <= 1e-12 * a.amax() {
                "0".to_string()
            } else {
                sig(v, 4)
            }
        }));
        t.row(row);
    }
    t
}

fn kind_name(kind: ConstraintKind) -> &'static str {
    match kind {
        ConstraintKind::Pin => "pin",
        ConstraintKind::Slider => "slider",
        ConstraintKind::Rolling => "rolling without slipping",
        ConstraintKind::Explicit => "explicit pose",
    }
}

impl Study {
    fn names(&self) -> &[String] {
        &self.linearization.coordinates
    }

    /// The non-zero poles, each pair once (`Im λ > 0`): the oscillatory ones ascending in
    /// natural frequency, then the real ones ascending in magnitude.
    fn poles(&self) -> Vec<nalgebra::Complex<f64>> {
        let d = &self.damped;
        d.oscillatory
            .iter()
            .map(|p| p.eigenvalue)
            .chain(d.overdamped.iter().map(|&l| nalgebra::Complex::new(l, 0.0)))
            .collect()
    }

    fn part1(&self) -> Vec<Block> {
        let info = &self.info;
        let nb = info.bodies.len();
        let nc = info.constraint_count();
        let mut b = vec![Block::Heading(
            1,
            "Part 1: model, kinematics, energies, equations".into(),
        )];
        let bodies = format!(
            "{} ({}). {} rigid bodies move in the plane, 3 coordinates each (x, y, angle): {} \
             coordinates. The joints eliminate {} of them",
            info.name,
            info.description,
            nb,
            3 * nb,
            nc
        );
        b.push(Block::Paragraph(if info.loops.is_empty() {
            format!(
                "{bodies}, so the model has {} - {} = {} degrees of freedom, described by the {} \
                 generalized coordinates below.",
                3 * nb,
                nc,
                3 * nb - nc,
                info.dof()
            )
        } else {
            format!(
                "{bodies}, leaving {} - {} = {} generalized coordinates, below; closed loops \
                 tie them together (after the table).",
                3 * nb,
                nc,
                info.dof()
            )
        }));
        let mut t = Table::new(
            "Bodies and constraints",
            &[
                "body",
                "own coordinates",
                "constraint",
                "eliminates",
                "why holonomic",
            ],
        );
        for body in &info.bodies {
            let own = body.own_coordinates.join(", ");
            let cs: Vec<_> = info
                .constraints
                .iter()
                .filter(|c| c.body == body.name)
                .collect();
            if cs.is_empty() {
                t.row([
                    body.name.to_string(),
                    own.clone(),
                    "free".into(),
                    "0".into(),
                    "-".into(),
                ]);
            }
            for c in cs {
                t.row([
                    body.name.to_string(),
                    own.clone(),
                    kind_name(c.kind).to_string(),
                    c.count.to_string(),
                    c.description.to_string(),
                ]);
            }
        }
        b.push(Block::Table(t));
        let rolling = info
            .constraints
            .iter()
            .filter(|c| c.kind == ConstraintKind::Rolling)
            .count();
        let rolling = match rolling {
            0 => String::new(),
            1 => "; the rolling constraint ẋ + r θ̇ = 0 restricts velocities but integrates to \
                  x = x0 - r θ, so it too is a relation between positions and removes one \
                  coordinate"
                .to_string(),
            n => format!(
                "; the {n} rolling constraints ẋ + r θ̇ = 0 restrict velocities but integrate to \
                 x = x0 - r θ, so they too are relations between positions, and each removes one \
                 coordinate"
            ),
        };
        b.push(Block::Paragraph(format!(
            "Every constraint is holonomic: poses, pins and sliders are relations between \
             positions{rolling}."
        )));
        if !info.loops.is_empty() {
            b.push(Block::Paragraph(loop_sentence(info)));
        }
        let mut t = Table::new(
            "Generalized coordinates q",
            &["#", "name", "unit", "meaning"],
        );
        for (i, c) in info.coordinates.iter().enumerate() {
            t.row([
                (i + 1).to_string(),
                c.name.clone(),
                display_unit(c).into(),
                c.doc.clone(),
            ]);
        }
        b.push(Block::Table(t));
        for (kind, title) in [
            ("T", "Kinetic energy T, body by body"),
            (
                "V",
                "Potential energy V, body by body and element by element",
            ),
            ("D", "Rayleigh dissipation function D, damper by damper"),
        ] {
            let mut t = Table::new(title, &["element", "term"]);
            for e in info.energy_terms.iter().filter(|e| e.kind == kind) {
                t.row([e.element.clone(), e.formula.clone()]);
            }
            for e in info
                .energy_terms
                .iter()
                .filter(|e| e.kind == "Q" && kind == "V")
            {
                t.row([e.element.clone(), e.formula.clone()]);
            }
            if !t.rows.is_empty() {
                b.push(Block::Table(t));
            }
        }
        b.push(Block::Paragraph(
            "Here v and ω are a body's centre velocity and angular velocity, y its centre height, \
             c its centre, θ its angle, and |a − b| the distance between two points; each is a \
             function of q (and q̇) through the poses. A contact acts only while its deflection \
             is positive (the contact is closed)."
                .into(),
        ));
        b.push(Block::Paragraph(
            "Equations of motion by Lagrange's equations, d/dt(∂T/∂q̇) − ∂T/∂q + ∂V/∂q + ∂D/∂q̇ = 0 \
             for every coordinate. With T = ½ q̇ᵀ M(q) q̇ this is M(q) q̈ = Q(t, q, q̇, u, u̇), Q \
             holding gravity, spring, contact and damper forces and the velocity-product \
             (centripetal, Coriolis) terms. Without damping D = 0. The model compiler derives \
             T, V and D from the model file, differentiates them symbolically at build time and \
             generates M, Q, their derivatives and K = ∂²V/∂q² as Rust functions."
                .into(),
        ));
        let mut t = Table::new("Parameters (SI)", &["name", "value", "unit", "meaning"]);
        for (s, v) in info.params.iter().zip(&self.parameters) {
            t.row([
                s.name.to_string(),
                sig(*v, 6),
                display_unit(s).into(),
                s.doc.clone(),
            ]);
        }
        b.push(Block::Table(t));
        b
    }

    fn part2(&self) -> Vec<Block> {
        let eq = &self.equilibrium;
        let names = self.names();
        let mut b = vec![Block::Heading(
            1,
            "Part 2: equilibrium, linearization, stability".into(),
        )];
        let pinned: Vec<&str> = eq.pinned.iter().map(|p| p.name.as_str()).collect();
        let pinned = if pinned.is_empty() {
            "none".to_string()
        } else {
            pinned.join(", ")
        };
        let loops = !self.info.loops.is_empty();
        b.push(Block::Paragraph(if loops {
            format!(
                "Static equilibrium under gravity (road inputs u = 0) with the closed loops solves \
                 g(q, λ) = −(Q_static(q) − Φ_qᵀ λ) = 0 and Φ(q) = 0 together, Q_static holding \
                 every static generalized force (potentials or not) and λ the loops' \
                 multipliers. Newton–Raphson on the bordered system [K_t Φ_qᵀ; Φ_q 0] [Δq; Δλ] \
                 = −[g; Φ], K_t = −∂(Q_static − Φ_qᵀ λ)/∂q holding the geometric stiffness \
                 Σ λ_i ∂²Φ_i/∂q², with a step length α halved until the residual decreases.{} \
                 Pinned at their start value: {pinned}. Converged in {} iterations to a residual \
                 norm {:.3e}, the loops closed to {:.1e} (row-scaled, m or rad).",
                if eq.settled {
                    " From the assembled reference configuration the first iteration stalled, so \
                     the model was released there with its dampers and zero inputs, and Newton \
                     started again from where it came to rest (the iterations below are that \
                     second Newton's)."
                } else {
                    ""
                },
                eq.iterations,
                eq.residual,
                eq.constraint_residual
            )
        } else {
            format!(
                "Static equilibrium under gravity (road inputs u = 0) solves g(q) = ∂V/∂q = 0. \
                 Newton–Raphson iterates q ← q − α K⁻¹ g with the tangent stiffness K = ∂²V/∂q² as \
                 Jacobian and a step length α halved until |g| decreases. Pinned at their start \
                 value: {pinned}. Converged in {} iterations to a residual norm {:.3e}.",
                eq.iterations, eq.residual
            )
        }));
        let mut t = Table::new(
            "Newton–Raphson iterations",
            &["iteration", "|g| (N, N m)", "α"],
        );
        for (k, r) in eq.history.iter().enumerate() {
            let alpha = if k == 0 {
                "-".into()
            } else {
                sig(eq.step_lengths[k - 1], 3)
            };
            t.row([k.to_string(), format!("{r:.3e}"), alpha]);
        }
        b.push(Block::Table(t));
        let mut t = Table::new(
            "Equilibrium",
            &[
                "coordinate",
                "value",
                "unit",
                if loops {
                    "−(Q_static − Φ_qᵀλ) there"
                } else {
                    "∂V/∂q there"
                },
            ],
        );
        for ((name, v), (g, c)) in names
            .iter()
            .zip(&eq.q)
            .zip(eq.static_residual.iter().zip(&self.info.coordinates))
        {
            t.row([
                name.to_string(),
                sig(*v, 6),
                display_unit(c).into(),
                format!("{:.2e}", g + 0.0),
            ]);
        }
        b.push(Block::Table(t));
        let zero = &eq.zero_stiffness;
        let mut why = if zero.is_empty() {
            "The full stiffness K has no zero eigenvalue, so no pin is needed.".to_string()
        } else {
            let dirs: Vec<String> = zero.iter().map(|d| dominant(&d.components, 4)).collect();
            format!(
                "Why the pin: K of the free system has {} zero eigenvalue(s), along [{}]. Moving \
                 along such a direction (a rigid or rolling motion) changes no energy, so K is \
                 singular, the Newton step K⁻¹ g is undefined and the equilibrium is a family \
                 (any position along that direction). Pinning a coordinate \
                 that moves in that direction picks one member and makes the Jacobian regular.",
                zero.len(),
                dirs.join("; ")
            )
        };
        if !eq.pinned.is_empty() {
            let res: Vec<String> = eq
                .pinned
                .iter()
                .map(|p| {
                    if loops {
                        format!("g_{} = {:.2e}", p.name, p.residual)
                    } else {
                        format!("∂V/∂{} = {:.2e}", p.name, p.residual)
                    }
                })
                .collect();
            why += &format!(
                " Check with the pin released: {} and the residual over all coordinates is \
                 {:.2e}, so no force is needed to hold the pin and the solution is an \
                 equilibrium of the free system too ({}).",
                res.join(", "),
                eq.full_residual,
                if eq.is_free_equilibrium(1e-8) {
                    "verified"
                } else {
                    "NOT verified"
                }
            );
        }
        b.push(Block::Paragraph(why));
        if let Some(note) = eq.uniqueness_note() {
            b.push(Block::Note(note));
        }
        if let (Some(w), Some((front, rear))) = (self.wheelbase, &self.options.wheelbase_points) {
            b.push(Block::Paragraph(format!(
                "Wheelbase (horizontal distance between the points {front} and {rear} at \
                 equilibrium): {} m.",
                sig(w, 6)
            )));
        }
        let lin = &self.linearization;
        b.push(Block::Paragraph(match &lin.loops {
            None => format!(
                "Linearization: M δq̈ + C δq̇ + K δq = B_u δu + B_ud δu̇ about the equilibrium, \
                 with M = M(q0), K = ∂²V/∂q²(q0), C = −∂Q/∂q̇. Check: K and −∂Q/∂q differ by \
                 {:.1e} (relative).",
                lin.stiffness_mismatch
            ),
            Some(map) => format!(
                "Linearization with the closed loops: M δq̈ + C δq̇ + K δq + Φ_qᵀ δλ = B_u δu + \
                 B_ud δu̇ and Φ_q δq = 0 about the equilibrium, with M = M(q0), C = −∂Q/∂q̇ and \
                 K = −∂Q/∂q + Σ λ_i ∂²Φ_i/∂q², the last term the geometric stiffness of the \
                 loaded joints. The motions that keep the loops closed are δq = N δz over the {} \
                 independent coordinates ({}), and the analyses below work on M_r = NᵀMN, C_r = \
                 NᵀCN, K_r = NᵀKN{}. The matrices are shown in every coordinate; the eigenvalues \
                 are K_r's. Check: ∂²V/∂q² and −∂Q/∂q differ by {:.1e} (relative).",
                map.independent.len(),
                map.independent
                    .iter()
                    .map(|&i| names[i].as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
                if map.asymmetry > mbody_core::linearize::SYMMETRY_TOL {
                    format!(
                        " (K_r is not symmetric, by {:.1e} relative: a static force is not a \
                         potential, so the modes take the general eigenproblem)",
                        map.asymmetry
                    )
                } else {
                    String::new()
                },
                lin.stiffness_mismatch
            ),
        }));
        b.push(Block::Table(matrix_table(
            "Stiffness matrix K (SI)",
            names,
            &lin.stiffness,
        )));
        let mut t = Table::new(
            "Eigenvalues of K (SI: N/m, N m/rad, N/rad)",
            &["#", "λ", "kind"],
        );
        for (i, l) in self.static_stability.eigenvalues.iter().enumerate() {
            let z = zero.iter().any(|d| d.eigenvalue == *l);
            let kind = if z {
                "zero (rigid or rolling)"
            } else if *l > 0.0 {
                "positive"
            } else {
                "NEGATIVE"
            };
            t.row([(i + 1).to_string(), sig(*l, 6), kind.into()]);
        }
        b.push(Block::Table(t));
        b.push(Block::Paragraph(self.stability_sentence()));
        b
    }

    fn part3(&self) -> Vec<Block> {
        let lin = &self.linearization;
        let names = self.names();
        let modes = &self.modes.modes;
        let mut b = vec![Block::Heading(1, "Part 3: vibrations".into())];
        b.push(Block::Table(matrix_table(
            "Mass matrix M = ∂²T/∂q̇² at equilibrium (SI)",
            names,
            &lin.mass,
        )));
        b.push(Block::Paragraph(
            "Undamped free vibration δq = φ cos ωt solves (K − ω² M) φ = 0: the frequencies are \
             the roots of det(K − ω² M) = 0, computed as the eigenvalues of L⁻¹ K L⁻ᵀ with \
             M = L Lᵀ (Cholesky)."
                .into(),
        ));
        let mut t = Table::new(
            "Undamped modes",
            &[
                "mode",
                "f (Hz)",
                "ω (rad/s)",
                "kind",
                "strain energy mostly in",
            ],
        );
        for (r, m) in modes.iter().enumerate() {
            let kind = mode_kind_name(m.kind);
            let share = &self.energy_shares[r];
            let mut top: Vec<(usize, f64)> = share.iter().copied().enumerate().collect();
            top.sort_by(|a, b| b.1.total_cmp(&a.1));
            let text = if share.is_empty() {
                format!("moves {}", dominant(&m.direction.components, 3))
            } else {
                top.iter()
                    .take(3)
                    .filter(|(_, s)| *s > 0.05)
                    .map(|(i, s)| format!("{} {:.0}%", names[*i], 100.0 * s))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            let shown = |x: f64| mode_frequency(m.kind, x).map_or("-".into(), |x| sig(x, 6));
            t.row([
                (r + 1).to_string(),
                shown(m.frequency_hz),
                shown(m.omega),
                kind.into(),
                text,
            ]);
        }
        b.push(Block::Table(t));
        let mut header = vec!["coordinate".to_string()];
        header.extend((1..=modes.len()).map(|r| format!("φ{r}")));
        let header_ref: Vec<&str> = header.iter().map(String::as_str).collect();
        let mut t = Table::new("Mode shapes φ (largest component 1)", &header_ref);
        for (i, name) in names.iter().enumerate() {
            let mut row = vec![name.to_string()];
            row.extend(modes.iter().map(|m| format!("{:.3}", m.shape_unit_max[i])));
            t.row(row);
        }
        b.push(Block::Table(t));
        let gallery: Vec<(String, String)> = self
            .figures
            .iter()
            .filter(|f| f.0.starts_with("mode_"))
            .map(|(_, caption, svg)| (svg.finish(), caption.clone()))
            .collect();
        b.push(Block::Gallery(gallery));
        let mut t = Table::new(
            "Modal mass and stiffness (shapes with largest component 1)",
            &["mode", "m_r = φᵀMφ", "k_r = φᵀKφ", "√(k_r/m_r)/2π (Hz)"],
        );
        for (r, m) in modes.iter().enumerate() {
            let f = (m.modal_stiffness_unit_max / m.modal_mass_unit_max)
                .max(0.0)
                .sqrt()
                / (2.0 * std::f64::consts::PI);
            t.row([
                (r + 1).to_string(),
                sig(m.modal_mass_unit_max, 6),
                sig(m.modal_stiffness_unit_max, 6),
                sig(f, 6),
            ]);
        }
        b.push(Block::Table(t));
        b.push(Block::Paragraph(format!(
            "Decoupling: the shapes are orthogonal with respect to M and K (φ_rᵀ M φ_s = 0 and \
             φ_rᵀ K φ_s = 0 for r ≠ s), so with δq = Σ φ_r η_r and premultiplying by φ_rᵀ the \
             undamped equations fall apart into {} independent equations m_r η̈_r + k_r η_r = \
             φ_rᵀ B_u δu. Orthogonality errors of the mass-normalized shapes: max|XᵀMX − I| = \
             {:.1e}, max|XᵀKX − Ω²| = {:.1e} (units of K).",
            modes.len(),
            self.modes.mass_orthogonality_error,
            self.modes.stiffness_orthogonality_error
        )));
        b.push(Block::Paragraph(
            "Damping: each damper adds a Rayleigh term D = ½ c ġ², g(q) the damper's length or a \
             contact deflection. Its generalized force is Q = −∂D/∂q̇ = −c ġ ∇g with ġ = ∇g·q̇, \
             so it adds c ∇g ∇gᵀ to C = −∂Q/∂q̇, a matrix of rank one whose entries are the \
             products of how much each coordinate changes that length."
                .into(),
        ));
        b.push(Block::Table(matrix_table(
            "Damping matrix C at equilibrium (SI)",
            names,
            &lin.damping,
        )));
        let mut t = Table::new(
            "How each damping coefficient enters C",
            &["parameter", "value", "largest entries of its part of C"],
        );
        for d in &self.dampers {
            let n = names.len();
            let mut entries: Vec<(usize, usize, f64)> = (0..n)
                .flat_map(|j| (j..n).map(move |i| (i, j)))
                .map(|(i, j)| (i, j, d.matrix[(i, j)]))
                .filter(|e| e.2.abs() > 1e-9 * d.matrix.amax())
                .collect();
            entries.sort_by(|a, b| b.2.abs().total_cmp(&a.2.abs()));
            let text: Vec<String> = entries
                .iter()
                .take(5)
                .map(|(i, j, v)| format!("({},{}) {}", names[*i], names[*j], sig(*v, 4)))
                .collect();
            let more = entries.len().saturating_sub(5);
            let tail = if more > 0 {
                format!(" … {more} more")
            } else {
                String::new()
            };
            t.row([
                d.parameter.to_string(),
                sig(d.value, 4),
                text.join(", ") + &tail,
            ]);
        }
        b.push(Block::Table(t));
        b.extend(self.damping_comparison());
        b
    }

    fn damping_comparison(&self) -> Vec<Block> {
        let modes = &self.modes.modes;
        let mut b = Vec::new();
        let mut t = Table::new(
            "Modal damping ratios ζ_r = φ_rᵀ C φ_r / (2 ω_r m_r)",
            &["mode", "f (Hz)", "ζ_r"],
        );
        for (r, m) in modes.iter().enumerate() {
            if let Some(z) = m.damping_ratio {
                t.row([(r + 1).to_string(), sig(m.frequency_hz, 6), sig(z, 4)]);
            }
        }
        b.push(Block::Table(t));
        let d = &self.damped;
        let mut t = Table::new(
            "Exact damped modes: eigenvalues λ of the first-order system",
            &[
                "#",
                "Re λ (1/s)",
                "Im λ (1/s)",
                "|λ|/2π (Hz)",
                "damped f (Hz)",
                "ζ = −Re λ/|λ|",
                "kind",
            ],
        );
        let mut k = 0;
        let shown = |x: Option<f64>, digits: usize| x.map_or("-".into(), |x| sig(x, digits));
        for l in self.poles() {
            k += 1;
            let n = PoleNumbers::of(l);
            t.row([
                k.to_string(),
                sig(l.re, 5),
                sig(l.im, 5),
                shown(n.frequency_hz, 5),
                shown(n.damped_frequency_hz, 5),
                shown(n.damping_ratio, 4),
                n.kind.name().into(),
            ]);
        }
        b.push(Block::Table(t));
        let mut t = Table::new(
            "Modal prediction λ = −ζ_r ω_r ± ω_r √(ζ_r² − 1) beside the nearest exact pole of the mode (MAC pairing)",
            &[
                "mode",
                "ζ_r",
                "predicted λ (1/s)",
                "nearest exact λ (1/s)",
                "its ζ",
                "|Δλ|/|λ|",
            ],
        );
        let mut worst = 0.0_f64;
        for (r, m) in modes.iter().enumerate() {
            let Some(z) = m.damping_ratio else { continue };
            let w = m.omega;
            let predicted: Vec<mbody_core::Complex<f64>> = if z < 1.0 {
                vec![mbody_core::Complex::new(-z * w, w * (1.0 - z * z).sqrt())]
            } else {
                let root = (z * z - 1.0).sqrt();
                vec![
                    mbody_core::Complex::new(-w * (z - root), 0.0),
                    mbody_core::Complex::new(-w * (z + root), 0.0),
                ]
            };
            let exact = self.shapes.poles_of(r);
            for l in predicted {
                let Some(near) = exact
                    .iter()
                    .min_by(|a, b| (*a - l).norm().total_cmp(&(*b - l).norm()))
                else {
                    continue;
                };
                let rel = (near - l).norm() / near.norm().max(f64::MIN_POSITIVE);
                worst = worst.max(rel);
                let c = |x: mbody_core::Complex<f64>| format!("{} {:+.4}i", sig(x.re, 4), x.im);
                t.row([
                    (r + 1).to_string(),
                    sig(z, 3),
                    c(l),
                    c(*near),
                    sig(-near.re / near.norm().max(f64::MIN_POSITIVE), 3),
                    format!("{:.1}%", 100.0 * rel),
                ]);
            }
        }
        b.push(Block::Table(t));
        let elastic = modes.iter().filter(|m| m.kind == ModeKind::Elastic).count();
        b.push(Block::Paragraph(format!(
            "Comparison. Modal damping ratios treat C as if it were diagonal in the undamped \
             modes (proportional damping): each mode would keep its shape and decay on its own. \
             Here the largest off-diagonal term of ΦᵀCΦ is {:.2} times the largest diagonal one \
             and the modal ratios range from {} to {}: a damper far stronger than the springs \
             it sits beside (a modal ratio above 1) turns its mode into two real poles, and \
             the off-diagonal terms shift and couple the others. The exact eigenvalues of the \
             first-order system (M, C, K together) give {} oscillatory pair(s), {} real pole(s) \
             and {} zero pole(s) for {} elastic modes; the modal prediction misses the nearest \
             exact pole by up to {:.0}%, and the decay rates (Re λ, compare the two ζ columns) \
             far more: for lightly damped modes next to a strong damper the modal ratio can be \
             wrong by orders of magnitude. Frequencies from the modal picture are usable; decay \
             rates are not: use the exact poles (and the time responses).",
            self.modes.non_proportionality,
            sig(
                modes
                    .iter()
                    .filter_map(|m| m.damping_ratio)
                    .fold(f64::INFINITY, f64::min),
                3
            ),
            sig(
                modes
                    .iter()
                    .filter_map(|m| m.damping_ratio)
                    .fold(0.0, f64::max),
                3
            ),
            d.oscillatory.len(),
            d.overdamped.len(),
            d.zero_poles,
            elastic,
            100.0 * worst
        )));
        b
    }

    fn symbols(&self) -> Vec<Block> {
        let mut list: Vec<(String, String)> = [
            (
                "q, q̇, q̈",
                "generalized coordinates, their rates and accelerations",
            ),
            ("δq", "deviation of q from the equilibrium q0"),
            (
                "u, u̇",
                "road heights under the tires and their rates (inputs)",
            ),
            (
                "T, V, D",
                "kinetic energy, potential energy, Rayleigh dissipation function",
            ),
            ("Q", "generalized forces, M q̈ = Q"),
            (
                "M, K, C",
                "mass, stiffness and damping matrices at equilibrium",
            ),
            ("B_u, B_ud", "input matrices of δu and δu̇"),
            (
                "g(q) = ∂V/∂q",
                "residual of the equilibrium search; α its step length",
            ),
            ("λ (of K)", "stiffness eigenvalue"),
            ("ω, f = ω/2π", "undamped natural frequency (rad/s, Hz)"),
            (
                "φ_r, η_r",
                "mode shape r (largest component 1) and its modal coordinate",
            ),
            (
                "m_r, k_r",
                "modal mass φ_rᵀMφ_r and modal stiffness φ_rᵀKφ_r",
            ),
            ("X, Ω²", "mass-normalized shapes as columns, diag(ω²)"),
            ("ζ_r", "modal damping ratio"),
            (
                "λ (of the first-order system)",
                "exact damped eigenvalue; ζ = −Re λ/|λ|",
            ),
            (
                "t0",
                "delay between the first and the second input reaching the step",
            ),
        ]
        .iter()
        .map(|(a, b)| (a.to_string(), b.to_string()))
        .collect();
        for c in &self.info.coordinates {
            list.push((
                c.name.to_string(),
                format!("coordinate: {} ({})", c.doc, display_unit(c)),
            ));
        }
        for s in &self.info.params {
            list.push((
                s.name.to_string(),
                format!("parameter: {} ({})", s.doc, display_unit(s)),
            ));
        }
        for s in &self.info.inputs {
            list.push((
                s.name.to_string(),
                format!("input: {} ({})", s.doc, display_unit(s)),
            ));
        }
        vec![Block::Heading(1, "Symbols".into()), Block::Symbols(list)]
    }

    /// Every block of the report, in order.
    pub fn blocks(&self) -> Vec<Block> {
        let mut b = Vec::new();
        if let Some((_, caption, svg)) = self.figures.iter().find(|f| f.0 == "configuration") {
            b.push(Block::Figure {
                svg: svg.finish(),
                caption: caption.clone(),
            });
        }
        if !self.is_stable() {
            b.push(Block::Note(self.stability_sentence()));
        }
        b.extend(self.part1());
        b.extend(self.part2());
        b.extend(self.joint_forces_part());
        b.extend(self.part3());
        b.extend(self.kinematics_part());
        b.extend(self.step_part());
        b.extend(self.comfort_part());
        b.extend(
            self.sensitivities
                .blocks(&self.info, &self.parameters, &self.modes),
        );
        b.extend(self.symbols());
        b
    }

    /// The HTML report.
    pub fn to_html(&self) -> String {
        let mut r = HtmlReport::new(&format!("{}: ride-dynamics report", self.info.name));
        for block in self.blocks() {
            r.push(block);
        }
        r.to_html()
    }

    /// The terminal summary: the report's text and tables, figures named by file.
    pub fn summary(&self) -> String {
        let mut s = format!("{}: ride-dynamics report\n", self.info.name);
        for block in self.blocks() {
            match block {
                Block::Heading(_, h) => s += &format!("\n{h}\n{}\n", "=".repeat(h.chars().count())),
                Block::Paragraph(p) => s += &format!("{}\n\n", wrap(&p, 100)),
                Block::Note(p) => s += &format!("{}\n\n", wrap(&format!("NOTE: {p}"), 100)),
                Block::Table(t) => s += &format!("{}\n", t.to_text()),
                Block::Pre(p) => s += &format!("{p}\n"),
                Block::Figure { caption, .. } => s += &format!("[figure: {caption}]\n\n"),
                Block::Gallery(f) => {
                    let first = f.first().map_or("", |(_, c)| c.as_str());
                    s += &format!("[{} figures in the report: {first}, ...]\n\n", f.len())
                }
                Block::Symbols(list) => {
                    s += &format!("({} symbols defined in the HTML report)\n", list.len())
                }
            }
        }
        s
    }

    /// The results as one JSON object (see the example's documentation for the keys).
    pub fn to_json(&self) -> Value {
        let names = self.names();
        let mut eq = Map::new();
        for (n, v) in names.iter().zip(&self.equilibrium.q) {
            eq.insert(n.to_string(), json!(v));
        }
        let damped: Vec<Value> = self
            .poles()
            .into_iter()
            .map(|l| {
                let n = PoleNumbers::of(l);
                json!({
                    "kind": n.kind.name(),
                    "frequency_hz": n.frequency_hz,
                    "damped_frequency_hz": n.damped_frequency_hz,
                    "damping_ratio": n.damping_ratio,
                    "time_constant_s": n.time_constant_s,
                    "eigenvalue": [l.re, l.im],
                })
            })
            .collect();
        let modal: Vec<Value> = self
            .modes
            .modes
            .iter()
            .map(|m| m.damping_ratio.map_or(Value::Null, |z| json!(z)))
            .collect();
        let shapes: Vec<Value> = self
            .modes
            .modes
            .iter()
            .map(|m| json!(m.shape_unit_max))
            .collect();
        let mut obj = json!({
            "model": self.info.name,
            "coordinates": names,
            "coordinate_units": self.info.coordinates.iter().map(display_unit)
                .collect::<Vec<_>>(),
            "parameter_units": self.info.params.iter()
                .map(|s| (s.name.to_string(), json!(display_unit(s)))).collect::<Map<_, _>>(),
            "parameters": self.info.params.iter().zip(&self.parameters)
                .map(|(s, v)| (s.name.to_string(), json!(v))).collect::<Map<_, _>>(),
            "equilibrium": eq,
            "equilibrium_residual": self.equilibrium.full_residual,
            "equilibrium_iterations": self.equilibrium.iterations,
            "equilibrium_settled": self.equilibrium.settled,
            "pinned": self.equilibrium.pinned.iter().map(|p| p.name.as_str()).collect::<Vec<_>>(),
            "stiffness_eigenvalues": self.static_stability.eigenvalues,
            "stable": self.is_stable(),
            "stability": self.stability_sentence(),
            "on_ground": self.equilibrium.on_ground(),
            "contacts": self.equilibrium.contacts.iter().map(|c| json!({
                "name": c.name, "deflection": c.deflection, "force": c.force,
                "lifted": c.lifted(),
            })).collect::<Vec<_>>(),
            "frequencies_hz": self.modes.modes.iter()
                .map(|m| mode_frequency(m.kind, m.frequency_hz)).collect::<Vec<_>>(),
            "mode_kinds": self.modes.modes.iter().map(|m| mode_kind_name(m.kind))
                .collect::<Vec<_>>(),
            "mode_shapes": shapes,
            "modal_energy_shares": self.energy_shares,
            "modal_damping_ratios": modal,
            "non_proportionality": self.modes.non_proportionality,
            "damped_modes": damped,
            "zero_poles": self.damped.zero_poles,
            "step_cases": self.steps.iter().map(|c| json!({
                "speed": c.speed, "height": c.height, "rear_delay": c.delay,
                "computed": !c.histories.is_empty(),
            })).collect::<Vec<_>>(),
        });
        if let Some(w) = self.wheelbase {
            obj["wheelbase"] = json!(w);
        }
        if let Some(steps) = self.step_json() {
            obj["step_response"] = steps;
        }
        if let Some(c) = &self.comfort {
            obj["comfort"] = c.to_json();
        }
        if !self.equilibrium.joints.is_empty() {
            obj["joint_forces"] = self.joint_forces_json();
        }
        if let Some(k) = &self.kinematics {
            obj["kinematics"] = k.to_json();
        }
        obj["sensitivities"] =
            self.sensitivities
                .to_json(&self.info, &self.parameters, &self.modes);
        obj
    }

    /// Writes `report.html` and every figure as SVG and PNG into `dir`; returns the paths.
    pub fn write_files(&self, dir: &Path) -> Result<Vec<PathBuf>, StudyError> {
        let mut paths = Vec::new();
        for (stem, _, svg) in &self.figures {
            let (s, p) = write_figure(dir, stem, svg)?;
            paths.push(s);
            paths.push(p);
        }
        for c in &self.steps {
            let names = c.histories.first().map(|h| &h.signals);
            for (k, plot) in step_plots(c).iter().enumerate() {
                let svg = plot.to_svg(PLOT_SIZE.0, PLOT_SIZE.1)?;
                let name = names
                    .and_then(|n| n.get(k))
                    .map_or_else(|| (k + 1).to_string(), |(n, _)| n.clone());
                let (s, p) = write_figure(dir, &format!("step_{}ms_{name}", c.speed), &svg)?;
                paths.push(s);
                paths.push(p);
            }
            if !c.histories.is_empty() {
                let csv = dir.join(format!("step_{}ms.csv", c.speed));
                write_file(&csv, step_csv(c).as_bytes())?;
                paths.push(csv);
            }
        }
        if let Some(plot) = self.comfort.as_ref().and_then(|c| c.spectrum_plot()) {
            let svg = plot.to_svg(COMFORT_PLOT.0, COMFORT_PLOT.1)?;
            let (s, p) = write_figure(dir, COMFORT_FIGURE, &svg)?;
            paths.push(s);
            paths.push(p);
        }
        if let Some(c) = self.kinematics.as_ref().and_then(|k| k.curves.as_ref()) {
            for (stem, _, plot) in c.plots() {
                let svg = plot.to_svg(KINEMATICS_PLOT.0, KINEMATICS_PLOT.1)?;
                let (s, p) = write_figure(dir, stem, &svg)?;
                paths.push(s);
                paths.push(p);
            }
        }
        for (stem, chart) in self.sensitivities.charts(&self.info, &self.modes) {
            let (s, p) = write_figure(dir, &stem, &chart.to_svg(SENSITIVITY_CHART)?)?;
            paths.push(s);
            paths.push(p);
        }
        let html = dir.join("report.html");
        write_file(&html, self.to_html().as_bytes())?;
        paths.push(html);
        Ok(paths)
    }
}

/// The histories of a step case as CSV: `t` and one column per history and signal (the
/// histories may have different lengths; missing samples are empty).
fn step_csv(case: &super::StepCase) -> String {
    let mut out = String::from("t");
    let longest = case
        .histories
        .iter()
        .max_by_key(|h| h.time.len())
        .map_or(&[][..], |h| &h.time[..]);
    for h in &case.histories {
        for (n, _) in &h.signals {
            out += &format!(",{} {n}", h.label.replace(',', ""));
        }
    }
    out.push('\n');
    for (k, t) in longest.iter().enumerate() {
        out += &t.to_string();
        for h in &case.histories {
            for (_, v) in &h.signals {
                out.push(',');
                if let Some(x) = v.get(k) {
                    out += &x.to_string();
                }
            }
        }
        out.push('\n');
    }
    out
}

/// Wraps `text` at word boundaries to lines of at most `width` characters.
fn wrap(text: &str, width: usize) -> String {
    let mut out = String::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        if !line.is_empty() && line.chars().count() + 1 + word.chars().count() > width {
            out += &line;
            out.push('\n');
            line.clear();
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line += word;
    }
    out + &line
}

/// What the closed loops of `info` add to the count of part 1: each loop, its bodies and
/// equations, and the degrees of freedom left.
fn loop_sentence(info: &mbody_core::ModelInfo) -> String {
    let each: Vec<String> = info
        .loops
        .iter()
        .map(|l| {
            let what = match l.kind {
                mbody_core::LoopKind::Pin => "a pin",
                mbody_core::LoopKind::Slider => "a slider",
                mbody_core::LoopKind::Constraint => "a constraint",
            };
            format!(
                "{} ({what} of {} equation{}, through {})",
                l.name,
                l.equations,
                if l.equations == 1 { "" } else { "s" },
                l.bodies.join(", ")
            )
        })
        .collect();
    let r = info.equation_count();
    let independent = info.independent_constraints;
    let dependent = if independent < r {
        format!(", of which {independent} are independent")
    } else {
        String::new()
    };
    format!(
        "The coordinates are not independent: {} {}, {r} equation{} \
         Φ(q) = 0{dependent}. So the model has {} - {independent} = {} degrees of freedom; \
         the analyses hold Φ = 0 and work on those {}.",
        each.join(" and "),
        if info.loops.len() == 1 {
            "closes a kinematic loop"
        } else {
            "close kinematic loops"
        },
        if r == 1 { "" } else { "s" },
        info.dof(),
        info.mobility(),
        info.mobility(),
    )
}
