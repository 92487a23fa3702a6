//! The scene of a model: its drawing hints interpreted once, for every view that draws it.
//!
//! A model says how it is drawn with its drawing hints ([`ModelInfo::drawings`]) and point
//! positions ([`Model::points`]). This module turns one or more configurations into a
//! [`Scene`]: the outlines of each configuration in world coordinates (x right, y up), the
//! viewport that maps them to a picture, and the ground line. The report's pictures
//! ([`drawing`](super::drawing)) and the page's mode animations
//! ([`serve::animate`](crate::serve)) only render a scene; neither reads the hints itself.
//!
//! **Outlines.** Each [`Drawing::Line`] is a polyline through its points; each
//! [`Drawing::Circle`] a circle of the radius parameter's value (its magnitude) about its centre,
//! with a radial mark to `c + r (cos θ, sin θ)` where the body has an angle coordinate `θ` (the
//! one named by [`BodyInfo::angle_coordinate`](mbody_core::BodyInfo::angle_coordinate)); every
//! body whose centre carries no circle is a dot at its centre.
//!
//! **Viewport.** The world box `[x0, x1] × [y0, y1]` is the smallest that holds every outline of
//! every configuration (circles whole, marks lie inside them), or the square `[−1, 1]²` when there
//! is nothing finite to draw. The line `y = 0` (the ground of a vehicle model) is shown when it
//! lies within the box or less than [`GROUND_REACH`] of the box's height `h = y1 − y0` above or
//! below it; the box is then widened to contain it. The picture's plot area is the rectangle
//! `[m, W − m] × [t, H − b]` of a `W × H` picture with the margins of [`Viewport::new`]; one scale
//! `s = min((W − 2m)/(x1 − x0), (H − t − b)/(y1 − y0))` serves both axes (the box's extents taken
//! at least 1e-9), and the box's centre goes to the area's centre:
//! `X = m + (W − 2m)/2 + s (x − (x0 + x1)/2)`, `Y = t + (H − t − b)/2 − s (y − (y0 + y1)/2)`.
//! So every outline lies in the plot area, and so does the ground line where shown.
//!
//! **Modes.** A mode scene ([`mode_scene`]) holds the equilibrium `q0` and the [`FRAMES`]` + 1`
//! configurations `q0 + a sin(2πk/N) φ` of one cycle (the last equals the first), all in one
//! viewport, so a still picture of the mode (the equilibrium and frame `N/4`, at `q0 + a φ`) and
//! its animation are drawn in the same place. The amplitude `a` makes the largest point
//! displacement (from the linearized point motion) [`MODE_DISPLACEMENT`] of the equilibrium
//! box's diagonal, and no body angle change larger than [`MODE_MAX_ANGLE`] rad.

use mbody_core::{Drawing, Model, ModelInfo, Parameters, State};

use super::ReportError;

/// Largest point displacement of a mode picture, as a fraction of the drawing's diagonal.
pub const MODE_DISPLACEMENT: f64 = 0.08;
/// Largest body angle change of a mode picture (rad).
pub const MODE_MAX_ANGLE: f64 = 0.6;
/// How far outside the drawn box, as a fraction of its height, the line `y = 0` is still shown.
pub const GROUND_REACH: f64 = 0.15;
/// Frames of one cycle of a mode scene.
pub const FRAMES: usize = 24;
/// Size of a mode picture, the report's and the page's (user units).
pub const MODE_SIZE: (f64, f64) = (440.0, 340.0);

/// Where everything of one configuration is, in world coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct Configuration {
    /// Point positions `(x, y)`, in the order of [`ModelInfo::points`].
    pub points: Vec<(f64, f64)>,
    /// Each body's angle (rad), `None` when it is not one coordinate.
    pub angles: Vec<Option<f64>>,
    /// Each drawing's circle radius (0 for lines).
    pub radii: Vec<f64>,
}

/// The index of the coordinate that is the angle of body `body`, if there is one.
pub fn body_angle_coordinate(info: &ModelInfo, body: usize) -> Option<usize> {
    info.coordinate_index(info.bodies.get(body)?.angle_coordinate.as_deref()?)
}

/// The configuration of `model` at the coordinates `q`, evaluated with `scratch`.
pub fn configuration<M: Model>(
    model: &M,
    p: &M::Params,
    q: &[f64],
    scratch: &mut M::Scratch,
) -> Result<Configuration, ReportError> {
    let info = model.info();
    let mut flat = vec![0.0; 2 * info.points.len()];
    model
        .points(p, &State::configuration(q), scratch, &mut flat)
        .map_err(|e| ReportError::Data(e.to_string()))?;
    if let Some(i) = flat.iter().position(|v| !v.is_finite()) {
        return Err(ReportError::Data(format!(
            "point `{}` has a non-finite position",
            info.points[i / 2].name
        )));
    }
    let points = flat.chunks(2).map(|c| (c[0], c[1])).collect();
    let angles = (0..info.bodies.len())
        .map(|b| body_angle_coordinate(info, b).and_then(|i| q.get(i).copied()))
        .collect();
    let values = p.values();
    let radii = info
        .drawings
        .iter()
        .map(|d| match d {
            Drawing::Circle { radius_param, .. } => {
                values.get(*radius_param).copied().unwrap_or(0.0).abs()
            }
            Drawing::Line(_) => 0.0,
        })
        .collect();
    Ok(Configuration {
        points,
        angles,
        radii,
    })
}

/// One drawn element, in world or in picture coordinates.
#[derive(Debug, Clone, PartialEq)]
pub enum Outline {
    /// A polyline through points (of a [`Drawing::Line`]).
    Polyline(Vec<(f64, f64)>),
    /// A circle (of a [`Drawing::Circle`]) with the end of its radial mark, if the body has an
    /// angle.
    Circle {
        /// The centre.
        centre: (f64, f64),
        /// The radius.
        radius: f64,
        /// The end of the radial mark that shows the body's angle.
        mark: Option<(f64, f64)>,
    },
    /// A body's centre where it has no circle.
    Dot((f64, f64)),
}

impl Outline {
    /// The outline with every point mapped by `map` and lengths scaled by `scale`.
    fn mapped(&self, map: impl Fn((f64, f64)) -> (f64, f64), scale: f64) -> Outline {
        match self {
            Outline::Polyline(points) => {
                Outline::Polyline(points.iter().map(|&w| map(w)).collect())
            }
            Outline::Circle {
                centre,
                radius,
                mark,
            } => Outline::Circle {
                centre: map(*centre),
                radius: scale * radius,
                mark: mark.map(&map),
            },
            Outline::Dot(c) => Outline::Dot(map(*c)),
        }
    }

    /// Its extent as boxes `(x, y, half size)`: points, and circles whole.
    fn extent(&self) -> Vec<(f64, f64, f64)> {
        match self {
            Outline::Polyline(points) => points.iter().map(|&(x, y)| (x, y, 0.0)).collect(),
            Outline::Circle { centre, radius, .. } => vec![(centre.0, centre.1, *radius)],
            Outline::Dot(c) => vec![(c.0, c.1, 0.0)],
        }
    }
}

/// The outlines of configuration `c`, drawn with `info`'s hints (see the module docs): the
/// hints in their order, then the dots of the bodies without a circle.
pub fn outlines(info: &ModelInfo, c: &Configuration) -> Vec<Outline> {
    let mut out = Vec::new();
    for (d, &r) in info.drawings.iter().zip(&c.radii) {
        match d {
            Drawing::Line(idx) => out.push(Outline::Polyline(
                idx.iter()
                    .filter_map(|&i| c.points.get(i).copied())
                    .collect(),
            )),
            Drawing::Circle { centre, body, .. } => {
                let Some(&w) = c.points.get(*centre) else {
                    continue;
                };
                let mark = c
                    .angles
                    .get(*body)
                    .copied()
                    .flatten()
                    .map(|a| (w.0 + r * a.cos(), w.1 + r * a.sin()));
                out.push(Outline::Circle {
                    centre: w,
                    radius: r,
                    mark,
                });
            }
        }
    }
    for body in &info.bodies {
        let has_circle = info
            .drawings
            .iter()
            .any(|d| matches!(d, Drawing::Circle { centre, .. } if *centre == body.centre));
        if !has_circle && let Some(&w) = c.points.get(body.centre) {
            out.push(Outline::Dot(w));
        }
    }
    out
}

/// World box `(x0, x1, y0, y1)` of outlines, or `None` when there is nothing to draw.
fn outline_bounds<'a>(layers: impl IntoIterator<Item = &'a Outline>) -> Option<[f64; 4]> {
    let mut b = [
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ];
    for (x, y, r) in layers.into_iter().flat_map(Outline::extent) {
        b = [
            b[0].min(x - r),
            b[1].max(x + r),
            b[2].min(y - r),
            b[3].max(y + r),
        ];
    }
    b[0].is_finite().then_some(b)
}

/// World box `(x0, x1, y0, y1)` of configurations drawn with `info`'s hints (the square
/// `[−1, 1]²` when nothing is drawn), before the ground line widens it.
pub fn bounds(info: &ModelInfo, configs: &[&Configuration]) -> (f64, f64, f64, f64) {
    let drawn: Vec<Outline> = configs.iter().flat_map(|c| outlines(info, c)).collect();
    let [x0, x1, y0, y1] = outline_bounds(&drawn).unwrap_or([-1.0, 1.0, -1.0, 1.0]);
    (x0, x1, y0, y1)
}

/// The map from world coordinates to a picture's coordinates (y down).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Viewport {
    /// The world box `(x0, x1, y0, y1)` shown.
    pub world: (f64, f64, f64, f64),
    /// The plot area `(left, top, right, bottom)` in picture coordinates.
    pub area: (f64, f64, f64, f64),
    /// Picture units per metre.
    pub scale: f64,
    /// The picture's size `(W, H)`.
    pub size: (f64, f64),
}

impl Viewport {
    /// Margins of the plot area: above (room for a title), below (a caption), left and right.
    pub const MARGINS: (f64, f64, f64) = (34.0, 30.0, 20.0);

    /// The viewport that shows the world box `world` in a `width × height` picture.
    pub fn new(world: (f64, f64, f64, f64), width: f64, height: f64) -> Viewport {
        let (top, bottom, margin) = Self::MARGINS;
        let (x0, x1, y0, y1) = world;
        let pw = (width - 2.0 * margin).max(0.0);
        let ph = (height - top - bottom).max(0.0);
        let scale = (pw / (x1 - x0).max(1e-9)).min(ph / (y1 - y0).max(1e-9));
        Viewport {
            world,
            area: (margin, top, margin + pw, top + ph),
            scale,
            size: (width, height),
        }
    }

    /// Picture coordinates of the world point `(x, y)`.
    pub fn to_screen(&self, (x, y): (f64, f64)) -> (f64, f64) {
        let (x0, x1, y0, y1) = self.world;
        let (l, t, r, b) = self.area;
        (
            (l + r) / 2.0 + self.scale * (x - (x0 + x1) / 2.0),
            (t + b) / 2.0 - self.scale * (y - (y0 + y1) / 2.0),
        )
    }
}

/// The ground line in a picture: the line `y = 0` across the plot area.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ground {
    /// Its height in picture coordinates.
    pub y: f64,
    /// Where it starts and ends, in picture coordinates (the plot area's sides).
    pub x: (f64, f64),
}

/// Configurations drawn in one viewport (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// The map to the picture.
    pub viewport: Viewport,
    /// The ground line, where it is in view.
    pub ground: Option<Ground>,
    /// Each configuration's outlines in world coordinates, in the order given.
    pub world: Vec<Vec<Outline>>,
    /// The same outlines in picture coordinates.
    pub screen: Vec<Vec<Outline>>,
}

impl Scene {
    /// The scene of `configs` drawn with `info`'s hints in a `width × height` picture.
    pub fn new(info: &ModelInfo, configs: &[&Configuration], width: f64, height: f64) -> Scene {
        let world: Vec<Vec<Outline>> = configs.iter().map(|c| outlines(info, c)).collect();
        let content = outline_bounds(world.iter().flatten());
        let [x0, x1, mut y0, mut y1] = content.unwrap_or([-1.0, 1.0, -1.0, 1.0]);
        let reach = GROUND_REACH * (y1 - y0);
        let grounded = content.is_some() && y0 - reach <= 0.0 && 0.0 <= y1 + reach;
        if grounded {
            y0 = y0.min(0.0);
            y1 = y1.max(0.0);
        }
        let viewport = Viewport::new((x0, x1, y0, y1), width, height);
        let ground = grounded.then(|| Ground {
            y: viewport.to_screen((0.0, 0.0)).1,
            x: (viewport.area.0, viewport.area.2),
        });
        let screen = world
            .iter()
            .map(|layer| {
                layer
                    .iter()
                    .map(|o| o.mapped(|w| viewport.to_screen(w), viewport.scale))
                    .collect()
            })
            .collect();
        Scene {
            viewport,
            ground,
            world,
            screen,
        }
    }
}

/// The amplitude `a` that gives a readable picture of the mode `shape` about `q0` (see the
/// module docs).
pub fn mode_amplitude<M: Model>(
    model: &M,
    p: &M::Params,
    q0: &[f64],
    shape: &[f64],
) -> Result<f64, ReportError> {
    let info = model.info();
    if shape.len() != q0.len() {
        return Err(ReportError::Data(format!(
            "the mode shape has {} entries, the model {} coordinates",
            shape.len(),
            q0.len()
        )));
    }
    let big = shape.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
    if !(big.is_finite() && big > 0.0) {
        return Err(ReportError::Data(
            "the mode shape is zero or not finite".into(),
        ));
    }
    let mut scratch = model.scratch();
    let base = configuration(model, p, q0, &mut scratch)?;
    let h = 1e-6 / big;
    let moved: Vec<f64> = q0.iter().zip(shape).map(|(q, x)| q + h * x).collect();
    let plus = configuration(model, p, &moved, &mut scratch)?;
    let disp = base
        .points
        .iter()
        .zip(&plus.points)
        .map(|(a, b)| ((b.0 - a.0).hypot(b.1 - a.1)) / h)
        .fold(0.0_f64, f64::max);
    let (x0, x1, y0, y1) = bounds(info, &[&base]);
    let size = (x1 - x0).hypot(y1 - y0);
    let angle = (0..info.bodies.len())
        .filter_map(|b| body_angle_coordinate(info, b))
        .map(|i| shape[i].abs())
        .fold(0.0_f64, f64::max);
    let by_points = if disp > 0.0 {
        MODE_DISPLACEMENT * size / disp
    } else {
        f64::INFINITY
    };
    let by_angles = if angle > 0.0 {
        MODE_MAX_ANGLE / angle
    } else {
        f64::INFINITY
    };
    let a = by_points.min(by_angles);
    if a.is_finite() {
        Ok(a)
    } else {
        Ok(MODE_DISPLACEMENT * size / big)
    }
}

/// A mode drawn through one cycle (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct ModeScene {
    /// The amplitude `a` of [`mode_amplitude`].
    pub amplitude: f64,
    /// The scene: layer 0 the equilibrium, layers `1..=FRAMES + 1` the frames of the cycle.
    pub scene: Scene,
}

impl ModeScene {
    /// The equilibrium's outlines in picture coordinates.
    pub fn equilibrium(&self) -> &[Outline] {
        &self.scene.screen[0]
    }

    /// The outlines of the cycle's frames in picture coordinates, `FRAMES + 1` of them.
    pub fn frames(&self) -> &[Vec<Outline>] {
        &self.scene.screen[1..]
    }

    /// The outlines at the peak of the cycle, `q0 + a φ` (frame `FRAMES / 4`).
    pub fn peak(&self) -> &[Outline] {
        &self.frames()[FRAMES / 4]
    }
}

/// The scene of the mode `shape` about `q0` in a picture of [`MODE_SIZE`].
pub fn mode_scene<M: Model>(
    model: &M,
    p: &M::Params,
    q0: &[f64],
    shape: &[f64],
) -> Result<ModeScene, ReportError> {
    let amplitude = mode_amplitude(model, p, q0, shape)?;
    let mut scratch = model.scratch();
    let base = configuration(model, p, q0, &mut scratch)?;
    let frames = (0..=FRAMES)
        .map(|k| {
            let s = amplitude * (2.0 * std::f64::consts::PI * k as f64 / FRAMES as f64).sin();
            let q: Vec<f64> = q0.iter().zip(shape).map(|(q, x)| q + s * x).collect();
            configuration(model, p, &q, &mut scratch)
        })
        .collect::<Result<Vec<_>, _>>()?;
    let all: Vec<&Configuration> = [&base].into_iter().chain(&frames).collect();
    let (w, h) = MODE_SIZE;
    Ok(ModeScene {
        amplitude,
        scene: Scene::new(model.info(), &all, w, h),
    })
}
