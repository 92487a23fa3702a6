//! Warnings of a nonlinear simulation: where its results leave the range in which the model
//! means anything.
//!
//! Each warning is one excursion: it opens at the first sample (or event) where a limit is
//! exceeded, records the worst value, and closes at the first sample where it no longer is.
//! Lift-off intervals open and close at the located events; the other limits are checked at the
//! sample times (so their start and end are accurate to the sample interval).
//!
//! A contact that lifts off leaves the model's other constraints in force: a rolling constraint
//! (`ẋ + r θ̇ = 0`) still ties the wheel's turning to its travel in the air, as if the ground
//! pushed sideways with no normal force. [`rolling_note`] says so, for a report to put next to
//! the lift-offs.

use std::fmt;

use crate::history::TimeHistory;
use crate::model::{ConstraintKind, Model, ModelInfo, SizeError, State};

/// The sentence that goes with a lift-off of a model with contacts and rolling constraints
/// (see the module docs); `None` for a model without either.
pub fn rolling_note(info: &ModelInfo) -> Option<String> {
    let bodies: Vec<String> = info
        .constraints
        .iter()
        .filter(|c| c.kind == ConstraintKind::Rolling)
        .map(|c| format!("`{}`", c.body))
        .collect();
    if bodies.is_empty() || info.contacts.is_empty() {
        return None;
    }
    Some(format!(
        "While a contact is off the ground, the rolling constraint of {} still holds: in the air \
         the wheel turns with its travel as if the ground pushed sideways with no normal force.",
        bodies.join(", ")
    ))
}

/// A limit on the distance between two named points (say a tire ring centre and its rim
/// centre: the ring moving further from its rim than the space between them).
#[derive(Debug, Clone, PartialEq)]
pub struct DistanceLimit {
    /// First point name (`body` or `body.point`).
    pub a: String,
    /// Second point name.
    pub b: String,
    /// The largest distance that is still meaningful (m).
    pub max: f64,
}

/// The range in which a coordinate is meaningful (an angle, say).
#[derive(Debug, Clone, PartialEq)]
pub struct CoordinateRange {
    /// The coordinate name.
    pub coordinate: String,
    /// Smallest meaningful value (SI).
    pub min: f64,
    /// Largest meaningful value (SI).
    pub max: f64,
}

impl CoordinateRange {
    /// The index of the coordinate among `names`, once the range is checked (finite bounds,
    /// `min < max`); `option` names the setting in the error.
    pub(crate) fn resolve(
        &self,
        names: &[String],
        option: &'static str,
    ) -> Result<usize, crate::AnalysisError> {
        let i = names
            .iter()
            .position(|c| *c == self.coordinate)
            .ok_or_else(|| crate::AnalysisError::UnknownCoordinate {
                name: self.coordinate.clone(),
                valid: names.to_vec(),
            })?;
        if self.min.is_finite() && self.max.is_finite() && self.min < self.max {
            Ok(i)
        } else {
            Err(crate::AnalysisError::InvalidOption {
                option,
                value: format!("[{}, {}]", self.min, self.max),
                expected: "finite bounds with min < max",
            })
        }
    }
}

/// What the simulation watches.
#[derive(Debug, Clone, PartialEq)]
pub struct WarningLimits {
    /// Warn when a unilateral contact lifts off (default `true`).
    pub lift_off: bool,
    /// Warn when a contact deflection exceeds this (m; default 0.05). `None`: no check.
    pub max_contact_deflection: Option<f64>,
    /// Point-distance limits (default none: point names are model specific).
    pub distances: Vec<DistanceLimit>,
    /// Coordinate ranges (default none).
    pub ranges: Vec<CoordinateRange>,
}

impl Default for WarningLimits {
    fn default() -> Self {
        WarningLimits {
            lift_off: true,
            max_contact_deflection: Some(0.05),
            distances: Vec::new(),
            ranges: Vec::new(),
        }
    }
}

/// What a warning is about.
#[derive(Debug, Clone, PartialEq)]
pub enum WarningKind {
    /// A contact lost contact; the value is the largest gap `−deflection` (m).
    LiftOff {
        /// The contact.
        contact: String,
    },
    /// A contact deflection beyond the limit; the value is the deflection (m).
    Penetration {
        /// The contact.
        contact: String,
        /// The limit (m).
        limit: f64,
    },
    /// Two points further apart than the limit; the value is the distance (m).
    Distance {
        /// First point.
        a: String,
        /// Second point.
        b: String,
        /// The limit (m).
        limit: f64,
    },
    /// The argument of a table law outside the table's measured range, where the law is the
    /// straight extension of the curve; the value is the argument reached (SI).
    TableRange {
        /// The table.
        table: String,
        /// The force element whose law it is.
        element: String,
        /// The first abscissa of the table (SI).
        min: f64,
        /// Its last abscissa (SI).
        max: f64,
        /// The SI unit of the argument.
        unit: String,
    },
    /// A coordinate outside its range; the value is the coordinate.
    OutOfRange {
        /// The coordinate.
        coordinate: String,
        /// Range minimum.
        min: f64,
        /// Range maximum.
        max: f64,
    },
}

/// One excursion beyond a limit.
#[derive(Debug, Clone, PartialEq)]
pub struct Warning {
    /// What.
    pub kind: WarningKind,
    /// When it began (s).
    pub start: f64,
    /// When it ended (s); `None` when it lasted to the end of the run.
    pub end: Option<f64>,
    /// The worst value (see [`WarningKind`]).
    pub worst: f64,
    /// When the worst value was reached (s).
    pub worst_time: f64,
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let end = self
            .end
            .map_or_else(|| "the end".to_string(), |e| format!("{e:.4} s"));
        let span = format!("from {:.4} s to {end}", self.start);
        match &self.kind {
            WarningKind::LiftOff { contact } => write!(
                f,
                "contact `{contact}` lifts off {span}, largest gap {:.4} m at {:.4} s",
                self.worst, self.worst_time
            ),
            WarningKind::Penetration { contact, limit } => write!(
                f,
                "contact `{contact}` deflects more than {limit} m {span}, up to {:.4} m at {:.4} s",
                self.worst, self.worst_time
            ),
            WarningKind::Distance { a, b, limit } => write!(
                f,
                "`{a}` and `{b}` are more than {limit} m apart {span}, up to {:.4} m at {:.4} s",
                self.worst, self.worst_time
            ),
            WarningKind::TableRange {
                table,
                element,
                min,
                max,
                unit,
            } => write!(
                f,
                "the law of `{element}` leaves the measured range [{min}, {max}] {unit} of table \
                 `{table}` {span}, reaching {:.6} {unit} at {:.4} s (beyond it the law is the \
                 straight extension of the table's end)",
                self.worst, self.worst_time
            ),
            WarningKind::OutOfRange {
                coordinate,
                min,
                max,
            } => write!(
                f,
                "`{coordinate}` leaves [{min}, {max}] {span}, reaching {:.4} at {:.4} s",
                self.worst, self.worst_time
            ),
        }
    }
}

/// The excursions of a run's table-law arguments beyond the tables' measured ranges
/// ([`Model::table_ranges`]), over the samples of `history`: one warning per excursion, its
/// worst value the argument furthest outside, at sample accuracy.
pub(crate) fn table_range_warnings<M: Model>(
    model: &M,
    p: &M::Params,
    history: &TimeHistory,
) -> Result<Vec<Warning>, SizeError> {
    let ranges = model.table_ranges();
    let mut out = Vec::new();
    if ranges.is_empty() {
        return Ok(out);
    }
    let mut watches: Vec<Watch> = ranges
        .iter()
        .map(|r| {
            Watch::new(WarningKind::TableRange {
                table: r.table.clone(),
                element: r.element.clone(),
                min: r.min,
                max: r.max,
                unit: r.unit.clone(),
            })
        })
        .collect();
    let mut scratch = model.scratch();
    let mut args = vec![0.0; ranges.len()];
    for (k, &t) in history.t.iter().enumerate() {
        let (q, qd) = (history.q.column(k), history.qd.column(k));
        let (u, ud) = (history.u.column(k), history.ud.column(k));
        let (q, qd, u, ud) = (q.as_slice(), qd.as_slice(), u.as_slice(), ud.as_slice());
        let s = State::new(t, q, qd, u, ud);
        model.table_arguments(p, &s, &mut scratch, &mut args)?;
        for ((w, r), &x) in watches.iter_mut().zip(&ranges).zip(&args) {
            let excess = (r.min - x).max(x - r.max);
            w.check(&mut out, t, x, excess);
        }
    }
    Ok(out)
}

/// One watched quantity: how far beyond its limit a value is (`> 0`: exceeded).
pub(crate) struct Watch {
    kind: WarningKind,
    open: Option<usize>,
    best_excess: f64,
}

impl Watch {
    pub fn new(kind: WarningKind) -> Self {
        Watch {
            kind,
            open: None,
            best_excess: 0.0,
        }
    }

    /// Opens a warning at `t` (if none is open).
    pub fn open(&mut self, out: &mut Vec<Warning>, t: f64, value: f64, excess: f64) {
        if self.open.is_none() {
            self.open = Some(out.len());
            self.best_excess = excess;
            out.push(Warning {
                kind: self.kind.clone(),
                start: t,
                end: None,
                worst: value,
                worst_time: t,
            });
        }
    }

    /// Updates the open warning's worst value.
    pub fn update(&mut self, out: &mut [Warning], t: f64, value: f64, excess: f64) {
        if let Some(i) = self.open
            && excess > self.best_excess
        {
            self.best_excess = excess;
            out[i].worst = value;
            out[i].worst_time = t;
        }
    }

    /// Closes the open warning at `t`.
    pub fn close(&mut self, out: &mut [Warning], t: f64) {
        if let Some(i) = self.open.take() {
            out[i].end = Some(t);
        }
    }

    /// Checks a sampled value: opens, updates or closes.
    pub fn check(&mut self, out: &mut Vec<Warning>, t: f64, value: f64, excess: f64) {
        if excess > 0.0 {
            self.open(out, t, value, excess);
            self.update(out, t, value, excess);
        } else {
            self.close(out, t);
        }
    }
}
