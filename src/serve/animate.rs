//! Animated mode shapes as SVG: the page's rendering of a mode's
//! [`ModeScene`](crate::report::scene::ModeScene), `q0 + a sin(2πk/N) φ` in a loop.
//!
//! The scene (the model's true, nonlinear configurations through one cycle, its viewport and its
//! ground line) is the one the report's mode picture is drawn from; this module only writes it.
//! The ground line comes first, then the equilibrium in grey, then the moving outlines: each
//! moving element shows frame 0 and carries its [`FRAMES`](crate::report::scene::FRAMES)` + 1` positions (the last equals the
//! first) in `data-` attributes, and the page's script (`page.js`) plays them, interpolating
//! between frames, one cycle in the `data-period` of the `<svg>` ([`PERIOD_S`] seconds whatever
//! the mode's frequency, and also for a rigid or unstable mode, which does not oscillate: the
//! caption calls it a display sweep). (SMIL `<animate>` would need no script, but headless
//! Chromium does not sample it reliably, so the page could not be tested.)

use std::fmt::Write as _;

use mbody_core::Model;

use crate::report::ReportError;
use crate::report::scene::{MODE_SIZE, Outline, mode_scene};
use crate::report::svg::escape;

/// Duration of one cycle of the animation (s).
pub const PERIOD_S: f64 = 2.0;

/// A short SVG number.
fn n(x: f64) -> String {
    if !x.is_finite() {
        return "0".into();
    }
    let s = format!("{x:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" || s.is_empty() {
        "0".into()
    } else {
        s.to_string()
    }
}

/// One drawn element: its SVG tag and per-frame attribute values (`name`, value text).
struct Shape {
    tag: &'static str,
    fixed: String,
    attributes: Vec<(&'static str, Vec<String>)>,
}

/// The shapes of one outline through `frames` (the same outline of every frame).
fn shapes(frames: &[&Outline]) -> Vec<Shape> {
    let Some(first) = frames.first() else {
        return Vec::new();
    };
    let each = |f: &dyn Fn(&Outline) -> Option<String>| -> Vec<String> {
        frames.iter().map(|o| f(o).unwrap_or_default()).collect()
    };
    match first {
        Outline::Polyline(_) => vec![Shape {
            tag: "polyline",
            fixed: r#"stroke-linejoin="round" stroke-linecap="round""#.into(),
            attributes: vec![(
                "points",
                each(&|o| match o {
                    Outline::Polyline(p) => Some(
                        p.iter()
                            .map(|(x, y)| format!("{},{}", n(*x), n(*y)))
                            .collect::<Vec<_>>()
                            .join(" "),
                    ),
                    _ => None,
                }),
            )],
        }],
        Outline::Circle { radius, mark, .. } => {
            let centre = |o: &Outline| match o {
                Outline::Circle { centre, .. } => Some(*centre),
                _ => None,
            };
            let end = |o: &Outline| match o {
                Outline::Circle { mark, .. } => *mark,
                _ => None,
            };
            let mut out = vec![Shape {
                tag: "circle",
                fixed: format!(r#"r="{}""#, n(*radius)),
                attributes: vec![
                    ("cx", each(&|o| centre(o).map(|c| n(c.0)))),
                    ("cy", each(&|o| centre(o).map(|c| n(c.1)))),
                ],
            }];
            if mark.is_some() {
                out.push(Shape {
                    tag: "line",
                    fixed: r#"stroke-linecap="round""#.into(),
                    attributes: vec![
                        ("x1", each(&|o| centre(o).map(|c| n(c.0)))),
                        ("y1", each(&|o| centre(o).map(|c| n(c.1)))),
                        ("x2", each(&|o| end(o).map(|c| n(c.0)))),
                        ("y2", each(&|o| end(o).map(|c| n(c.1)))),
                    ],
                });
            }
            out
        }
        Outline::Dot(_) => {
            let centre = |o: &Outline| match o {
                Outline::Dot(c) => Some(*c),
                _ => None,
            };
            vec![Shape {
                tag: "circle",
                fixed: r#"r="3" class="dot""#.into(),
                attributes: vec![
                    ("cx", each(&|o| centre(o).map(|c| n(c.0)))),
                    ("cy", each(&|o| centre(o).map(|c| n(c.1)))),
                ],
            }]
        }
    }
}

/// The shapes of the layers `frames` (each the outlines of one frame, all alike), outline by
/// outline.
fn layer_shapes(frames: &[Vec<Outline>]) -> Vec<Shape> {
    let count = frames.first().map_or(0, Vec::len);
    (0..count)
        .flat_map(|j| shapes(&frames.iter().filter_map(|f| f.get(j)).collect::<Vec<_>>()))
        .collect()
}

/// Writes `shapes` with `stroke` at frame 0; when `animate`, each animated attribute also
/// carries its frames as `data-NAME="frame0;frame1;…"` for the page's animator.
fn write_shapes(svg: &mut String, shapes: &[Shape], stroke: &str, class: &str, animate: bool) {
    let _ = writeln!(
        svg,
        r#"<g class="{class}" stroke="{stroke}" stroke-width="2" fill="none">"#
    );
    for s in shapes {
        let mut attributes = Vec::new();
        for (name, values) in &s.attributes {
            attributes.push(format!(
                r#"{name}="{}""#,
                values.first().map_or("0", String::as_str)
            ));
            if animate {
                attributes.push(format!(r#"data-{name}="{}""#, values.join(";")));
            }
        }
        let fill = if s.fixed.contains("dot") {
            format!(r#" fill="{stroke}""#)
        } else {
            String::new()
        };
        let _ = writeln!(
            svg,
            "<{} {} {}{fill}/>",
            s.tag,
            attributes.join(" "),
            s.fixed
        );
    }
    svg.push_str("</g>\n");
}

/// The animated picture of the mode `shape` about `q0`, titled `title`.
pub fn mode_animation<M: Model>(
    model: &M,
    p: &M::Params,
    q0: &[f64],
    shape: &[f64],
    title: &str,
) -> Result<String, ReportError> {
    let mode = mode_scene(model, p, q0, shape)?;
    let (width, height) = MODE_SIZE;
    let mut svg = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"mode-animation\" \
         data-period=\"{PERIOD_S}\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\">\n<rect width=\"{w}\" height=\"{h}\" \
         fill=\"white\"/>\n<text x=\"{mid}\" y=\"22\" font-family=\"sans-serif\" \
         font-size=\"15\" text-anchor=\"middle\">{}</text>\n",
        escape(title),
        w = n(width),
        h = n(height),
        mid = n(width / 2.0)
    );
    if let Some(g) = mode.scene.ground {
        let _ = writeln!(
            svg,
            r##"<line class="ground" x1="{}" y1="{y}" x2="{}" y2="{y}" stroke="#8b6f47" stroke-width="1.5"/>"##,
            n(g.x.0),
            n(g.x.1),
            y = n(g.y)
        );
    }
    write_shapes(
        &mut svg,
        &layer_shapes(std::slice::from_ref(&mode.equilibrium().to_vec())),
        "#aaaaaa",
        "equilibrium",
        false,
    );
    write_shapes(
        &mut svg,
        &layer_shapes(mode.frames()),
        "#1f5fbf",
        "moving",
        true,
    );
    let _ = writeln!(
        svg,
        "<text x=\"{}\" y=\"{}\" font-family=\"sans-serif\" font-size=\"11\" \
         text-anchor=\"middle\" fill=\"#333\">grey: equilibrium; blue: equilibrium ± {} × mode \
         shape (a display sweep of {PERIOD_S} s)</text>\n</svg>",
        n(width / 2.0),
        n(height - 10.0),
        escape(&crate::report::sig(mode.amplitude, 3))
    );
    Ok(svg)
}
