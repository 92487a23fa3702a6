//! Pictures of a model's configuration and of its mode shapes, for any model: the report's
//! rendering of a [`Scene`](super::scene::Scene).
//!
//! Each outline of the scene becomes an SVG element in its layer's style: a polyline, a circle
//! with its radial mark, a dot of radius 3 at a body centre without a circle. The ground line
//! (`y = 0`, where the scene shows it) is drawn first, labelled. A configuration picture is one
//! layer; a mode-shape picture draws the equilibrium in grey and the peak of the mode's cycle,
//! `q0 + a φ`, in colour, in the viewport of the whole cycle that the page's animation uses too
//! ([`mode_scene`](super::scene::mode_scene)); the caption gives `a`.

use super::ReportError;
use super::scene::{Outline, Scene, mode_scene};
use super::svg::{Anchor, Style, Svg};
use mbody_core::Model;

pub use super::scene::{
    Configuration, MODE_DISPLACEMENT, MODE_MAX_ANGLE, body_angle_coordinate, bounds, configuration,
    mode_amplitude,
};

/// The colour of the ground line.
const GROUND: &str = "#8b6f47";

/// Draws `outlines` (picture coordinates) with `style`.
fn draw_outlines(svg: &mut Svg, outlines: &[Outline], style: &Style) {
    for o in outlines {
        match o {
            Outline::Polyline(points) => svg.polyline(points, style),
            Outline::Circle {
                centre,
                radius,
                mark,
            } => {
                svg.circle(centre.0, centre.1, *radius, style);
                if let Some(end) = mark {
                    svg.line(centre.0, centre.1, end.0, end.1, style);
                }
            }
            Outline::Dot(c) => {
                let mut dot = style.clone();
                dot.fill = style.stroke.clone();
                svg.circle(c.0, c.1, 3.0, &dot);
            }
        }
    }
}

/// The picture of a scene: its title, ground line, the `layers` (picture coordinates, each
/// with its style, the first drawn first) and caption.
fn picture(scene: &Scene, layers: &[(&[Outline], Style)], title: &str, caption: &str) -> Svg {
    let (width, height) = scene.viewport.size;
    let mut svg = Svg::new(width, height);
    svg.text(width / 2.0, 22.0, 15.0, Anchor::Middle, "black", title);
    if let Some(g) = scene.ground {
        svg.line(g.x.0, g.y, g.x.1, g.y, &Style::stroke(GROUND, 1.5));
        svg.text(g.x.0, g.y + 14.0, 10.0, Anchor::Start, GROUND, "y = 0");
    }
    for (outlines, style) in layers {
        draw_outlines(&mut svg, outlines, style);
    }
    svg.text(
        width / 2.0,
        height - 10.0,
        11.0,
        Anchor::Middle,
        "#333",
        caption,
    );
    svg
}

/// The picture of `model` at `q`.
pub fn configuration_svg<M: Model>(
    model: &M,
    p: &M::Params,
    q: &[f64],
    title: &str,
    caption: &str,
) -> Result<Svg, ReportError> {
    let c = configuration(model, p, q, &mut model.scratch())?;
    let scene = Scene::new(model.info(), &[&c], 640.0, 480.0);
    Ok(picture(
        &scene,
        &[(&scene.screen[0], Style::stroke("#1f3b73", 2.0))],
        title,
        caption,
    ))
}

/// The picture of a mode: the equilibrium `q0` in grey, `q0 + a φ` in colour, with the
/// amplitude `a` of [`mode_amplitude`]. Returns the picture and `a`.
pub fn mode_shape_svg<M: Model>(
    model: &M,
    p: &M::Params,
    q0: &[f64],
    shape: &[f64],
    title: &str,
) -> Result<(Svg, f64), ReportError> {
    let mode = mode_scene(model, p, q0, shape)?;
    let caption = format!(
        "grey: equilibrium; blue: equilibrium + {} × mode shape",
        super::sig(mode.amplitude, 3)
    );
    let svg = picture(
        &mode.scene,
        &[
            (mode.equilibrium(), Style::stroke("#aaaaaa", 2.0)),
            (mode.peak(), Style::stroke("#1f5fbf", 2.0)),
        ],
        title,
        &caption,
    );
    Ok((svg, mode.amplitude))
}
