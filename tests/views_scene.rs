//! The one interpreter of the drawing hints (`mbody::report::scene`) and its two renderers, the
//! report's mode picture (`report::drawing`) and the page's mode animation (served by
//! `/api/compute`), on every model of `models/` (evaluated from the text at run time):
//!
//! - both pictures of every mode show the same ground line and draw the equilibrium and the
//!   peak of the cycle at the same picture coordinates, read back from their SVG text (every
//!   model the study runs on: the loop models' equilibrium is refused for now);
//! - the ground line is where the world's `y = 0` is: the quarter car's tire circle at rest
//!   reaches below it by the static tire deflection `(m_s + m_u) g / k_t` times the scale;
//! - a property test: on random configurations, mode shapes and picture sizes every drawn point
//!   (polyline vertices, whole circles, marks, dots, the ground line) lies in the plot area, the
//!   map keeps distances in proportion; and every coordinate the page's animations write (all
//!   of their frames) lies in the plot area too.

#[allow(dead_code)]
mod serve_support;

mod zoo_files;

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::time::Duration;

use mbody::core::{EquilibriumOptions, Model, find_equilibrium};
use mbody::report::drawing::mode_shape_svg;
use mbody::report::scene::{
    FRAMES, MODE_SIZE, Outline, Scene, Viewport, configuration, mode_scene,
};
use mbody::serve::ServeOptions;
use mbody::study::{StudyOptions, run};
use mbody_compiler::EvaluatedModel;
use serde_json::Value;

/// Every model of `models/`, evaluated.
fn models() -> Vec<(String, EvaluatedModel)> {
    let models = zoo_files::evaluated();
    assert!(models.len() >= 10, "the zoo: {} models", models.len());
    models
}

/// The reference coordinates of `model`.
fn reference(model: &EvaluatedModel) -> Vec<f64> {
    model.info().coordinates.iter().map(|c| c.default).collect()
}

/// A small deterministic generator (xorshift64*), uniform in `[0, 1)`.
struct Random(u64);

impl Random {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn between(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// The value of attribute `name` in one SVG element's text.
fn attr<'a>(element: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let start = element.find(&key)? + key.len();
    let len = element[start..].find('"')?;
    Some(&element[start..start + len])
}

/// The SVG elements (one per line, as both writers put them) of `svg` that contain `marker`.
fn elements<'a>(svg: &'a str, marker: &str) -> Vec<&'a str> {
    svg.lines().filter(|l| l.contains(marker)).collect()
}

/// The geometry of an element as text: tag and coordinates, in a form both writers share.
fn geometry(element: &str, frame: Option<usize>) -> String {
    let tag = element
        .trim_start_matches('<')
        .split_whitespace()
        .next()
        .unwrap_or("");
    let names: &[&str] = match tag {
        "polyline" => &["points"],
        "circle" => &["cx", "cy", "r"],
        "line" => &["x1", "y1", "x2", "y2"],
        _ => &[],
    };
    let values: Vec<String> = names
        .iter()
        .map(|n| {
            let animated = frame.and_then(|k| {
                attr(element, &format!("data-{n}"))
                    .map(|all| all.split(';').nth(k).unwrap_or("?").to_string())
            });
            animated.unwrap_or_else(|| attr(element, n).unwrap_or("?").to_string())
        })
        .collect();
    format!("{tag} {}", values.join(" | "))
}

/// The elements of the animation's group `class` (between its `<g class=...>` and `</g>`).
fn group<'a>(svg: &'a str, class: &str) -> Vec<&'a str> {
    svg.lines()
        .skip_while(|l| !l.contains(&format!("<g class=\"{class}\"")))
        .skip(1)
        .take_while(|l| !l.starts_with("</g>"))
        .collect()
}

/// The page's answer to a computation with the model's defaults: its mode animations.
fn animations(addr: SocketAddr) -> Vec<String> {
    let mut s = TcpStream::connect(addr).expect("connects");
    s.set_read_timeout(Some(Duration::from_secs(60)))
        .expect("timeout");
    let body = "{}";
    write!(
        s,
        "POST /api/compute HTTP/1.1\r\nHost: {addr}\r\nContent-Type: application/json\r\n\
         Content-Length: {}\r\n\r\n{body}",
        body.len()
    )
    .expect("request sent");
    let mut answer = String::new();
    s.read_to_string(&mut answer).expect("answer read");
    let (head, text) = answer.split_once("\r\n\r\n").expect("a head and a body");
    assert!(head.starts_with("HTTP/1.1 200"), "{head}\n{text}");
    let v: Value = serde_json::from_str(text).expect("JSON");
    v["animations"]
        .as_array()
        .expect("animations")
        .iter()
        .map(|a| a.as_str().unwrap_or("").to_string())
        .collect()
}

/// The models the study runs on, each with its study and the page's animations.
fn served() -> Vec<(
    String,
    &'static EvaluatedModel,
    mbody::study::Study,
    Vec<String>,
)> {
    let mut out = Vec::new();
    for (name, model) in models() {
        let model: &'static EvaluatedModel = Box::leak(Box::new(model));
        let Ok(study) = run(model, &model.params(), &StudyOptions::default()) else {
            continue;
        };
        let server = serve_support::start(model, ServeOptions::new(StudyOptions::default()), None);
        let shown = animations(server.addr);
        server.stop();
        out.push((name, model, study, shown));
    }
    assert!(out.len() >= 10, "the study runs on the zoo: {}", out.len());
    out
}

#[test]
fn both_views_of_a_mode_share_viewport_and_ground() {
    for (name, model, study, shown) in served() {
        let p = model.params();
        let q0 = &study.equilibrium.q;
        assert_eq!(
            shown.len(),
            study.modes.modes.len(),
            "{name}: one animation a mode"
        );
        for (r, (m, page)) in study.modes.modes.iter().zip(&shown).enumerate() {
            let name = format!("{name}, mode {}", r + 1);
            let report = mode_shape_svg(model, &p, q0, &m.shape, "mode")
                .unwrap_or_else(|e| panic!("{name}: {e}"))
                .0
                .finish();
            let scene = mode_scene(model, &p, q0, &m.shape).unwrap();
            assert_eq!(scene.scene.viewport.size, MODE_SIZE, "{name}");
            for svg in [&report, page] {
                assert!(
                    svg.contains(&format!("viewBox=\"0 0 {} {}\"", MODE_SIZE.0, MODE_SIZE.1)),
                    "{name}: one picture size"
                );
            }
            check_same_picture(&name, &report, page, &scene.scene);
            check_animation_inside(&name, page, &scene.scene.viewport);
        }
    }
}

/// The report's mode picture `report` and the page's animation `page` of one mode show the
/// ground line of `scene`, the same equilibrium and the same peak.
fn check_same_picture(name: &str, report: &str, page: &str, scene: &Scene) {
    let ground = |svg: &str| -> Vec<String> {
        elements(svg, "#8b6f47")
            .into_iter()
            .filter(|l| l.starts_with("<line"))
            .map(|l| geometry(l, None))
            .collect()
    };
    assert_eq!(ground(report), ground(page), "{name}: the ground line");
    match scene.ground {
        Some(g) => {
            assert_eq!(ground(page).len(), 1, "{name}: one ground line");
            let y: f64 = attr(elements(page, "#8b6f47")[0], "y1")
                .unwrap()
                .parse()
                .unwrap();
            assert!(
                (y - g.y).abs() <= 0.005 + 1e-9,
                "{name}: ground at {y}, scene {}",
                g.y
            );
            let world_zero = scene.viewport.to_screen((0.0, 0.0)).1;
            assert!(
                (g.y - world_zero).abs() < 1e-9,
                "{name}: the ground is y = 0"
            );
        }
        None => assert!(ground(page).is_empty(), "{name}: no ground line"),
    }
    // The equilibrium (grey) and the peak of the cycle (blue in the report, frame N/4 of the
    // animation) at the same picture coordinates.
    let report_grey: Vec<String> = elements(report, "#aaaaaa")
        .into_iter()
        .map(|l| geometry(l, None))
        .collect();
    let page_grey: Vec<String> = group(page, "equilibrium")
        .into_iter()
        .map(|l| geometry(l, None))
        .collect();
    assert!(!page_grey.is_empty(), "{name}: something is drawn");
    assert_eq!(report_grey, page_grey, "{name}: the equilibrium");
    let report_peak: Vec<String> = elements(report, "#1f5fbf")
        .into_iter()
        .map(|l| geometry(l, None))
        .collect();
    let page_peak: Vec<String> = group(page, "moving")
        .into_iter()
        .map(|l| geometry(l, Some(FRAMES / 4)))
        .collect();
    assert_eq!(report_peak, page_peak, "{name}: the peak of the mode");
}

#[test]
fn the_ground_line_is_where_the_tire_rests() {
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/quarter_car.mbd"),
    )
    .unwrap();
    let model = EvaluatedModel::compile(&text).unwrap();
    let p = model.params();
    let eq = find_equilibrium(&model, &p, &EquilibriumOptions::default()).unwrap();
    let value = |n: &str| {
        let i = model
            .info()
            .params
            .iter()
            .position(|s| s.name == n)
            .unwrap();
        model.info().params[i].default
    };
    let deflection = (value("m_s") + value("m_u")) * value("g") / value("k_t");
    let c = configuration(&model, &p, &eq.q, &mut model.scratch()).unwrap();
    let scene = Scene::new(model.info(), &[&c], 640.0, 480.0);
    let ground = scene.ground.expect("the quarter car stands on the ground");
    let (centre, radius) = scene.screen[0]
        .iter()
        .find_map(|o| match o {
            Outline::Circle { centre, radius, .. } => Some((*centre, *radius)),
            _ => None,
        })
        .expect("the wheel is a circle");
    let below = centre.1 + radius - ground.y;
    let expected = deflection * scene.viewport.scale;
    assert!(
        (below - expected).abs() <= 1e-9 * expected.max(1.0),
        "the tire reaches {below} below the ground line, the static deflection is {expected}"
    );
}

/// Asserts that `(x, y)` is in the plot area of `v`, within `slack`.
fn assert_inside(v: &Viewport, (x, y): (f64, f64), slack: f64, what: &str) {
    let (l, t, r, b) = v.area;
    assert!(
        x >= l - slack && x <= r + slack && y >= t - slack && y <= b + slack,
        "{what}: ({x}, {y}) outside the plot area {:?}",
        v.area
    );
}

#[test]
fn every_drawn_point_lies_in_the_viewport() {
    let mut rng = Random(0x9e37_79b9_7f4a_7c15);
    for (name, model) in models() {
        let p = model.params();
        let q0 = reference(&model);
        for case in 0..24 {
            let what = format!("{name}, case {case}");
            let configs: Vec<_> = (0..1 + case % 3)
                .map(|_| {
                    let q: Vec<f64> = q0
                        .iter()
                        .map(|&q| q + rng.between(-0.3, 0.3) * q.abs().max(0.2))
                        .collect();
                    configuration(&model, &p, &q, &mut model.scratch()).unwrap()
                })
                .collect();
            let refs: Vec<_> = configs.iter().collect();
            let (w, h) = (rng.between(120.0, 1200.0), rng.between(100.0, 900.0));
            let scene = Scene::new(model.info(), &refs, w, h);
            check_scene(&what, &scene);
            assert_eq!(
                scene.viewport.area,
                (20.0, 34.0, w - 20.0, h - 30.0),
                "{what}"
            );
            // A mode through a whole cycle of a random shape.
            let shape: Vec<f64> = q0.iter().map(|_| rng.between(-1.0, 1.0)).collect();
            let mode = mode_scene(&model, &p, &q0, &shape).unwrap();
            assert_eq!(mode.frames().len(), FRAMES + 1, "{what}");
            check_scene(&format!("{what}, mode"), &mode.scene);
        }
    }
}

/// Every coordinate of every frame of the animation `svg` lies in the plot area of `v` (to the
/// 0.005 of its two decimals).
fn check_animation_inside(what: &str, svg: &str, v: &Viewport) {
    let slack = 1e-9 * v.size.0.max(v.size.1);
    for line in svg.lines().filter(|l| {
        ["<polyline", "<circle", "<line"]
            .iter()
            .any(|t| l.starts_with(t))
    }) {
        let number = |s: &str| -> f64 { s.parse().unwrap_or_else(|_| panic!("{s}")) };
        let all = |n: &str| -> Vec<f64> {
            let mut out = vec![number(attr(line, n).unwrap())];
            if let Some(frames) = attr(line, &format!("data-{n}")) {
                assert_eq!(frames.split(';').count(), FRAMES + 1, "{what}");
                out.extend(frames.split(';').map(number));
            }
            out
        };
        if let Some(points) = attr(line, "points") {
            let frames = attr(line, "data-points").unwrap_or(points);
            for pair in points.split(' ').chain(frames.split([';', ' '])) {
                let (x, y) = pair.split_once(',').expect("x,y");
                assert_inside(v, (number(x), number(y)), 0.005 + slack, what);
            }
        } else if line.starts_with("<circle") {
            let r = if line.contains("class=\"dot\"") {
                0.0
            } else {
                number(attr(line, "r").unwrap())
            };
            for (x, y) in all("cx").into_iter().zip(all("cy")) {
                assert_inside(v, (x - r, y - r), 0.01 + slack, what);
                assert_inside(v, (x + r, y + r), 0.01 + slack, what);
            }
        } else {
            for (x, y) in all("x1").into_iter().zip(all("y1")) {
                assert_inside(v, (x, y), 0.005 + slack, what);
            }
            for (x, y) in all("x2").into_iter().zip(all("y2")) {
                assert_inside(v, (x, y), 0.005 + slack, what);
            }
        }
    }
}

/// Every outline of `scene` in picture coordinates lies in its plot area, is its world outline
/// mapped with one scale, and the ground line lies in the area.
fn check_scene(what: &str, scene: &Scene) {
    let v = scene.viewport;
    let slack = 1e-9 * v.size.0.max(v.size.1);
    for (world, screen) in scene.world.iter().zip(&scene.screen) {
        assert_eq!(world.len(), screen.len(), "{what}");
        for (wo, so) in world.iter().zip(screen) {
            match (wo, so) {
                (Outline::Polyline(wp), Outline::Polyline(sp)) => {
                    for &s in sp {
                        assert_inside(&v, s, slack, what);
                    }
                    // One scale for both axes: distances keep their proportion.
                    for (a, b) in wp
                        .iter()
                        .zip(wp.iter().skip(1))
                        .zip(sp.iter().zip(sp.iter().skip(1)))
                    {
                        let dw = (a.1.0 - a.0.0).hypot(a.1.1 - a.0.1);
                        let ds = (b.1.0 - b.0.0).hypot(b.1.1 - b.0.1);
                        assert!((ds - v.scale * dw).abs() <= 1e-9 * (1.0 + ds), "{what}");
                    }
                }
                (
                    Outline::Circle { radius: wr, .. },
                    Outline::Circle {
                        centre,
                        radius,
                        mark,
                    },
                ) => {
                    assert!((radius - v.scale * wr).abs() <= 1e-9 * (1.0 + radius));
                    for corner in [
                        (centre.0 - radius, centre.1 - radius),
                        (centre.0 + radius, centre.1 + radius),
                    ] {
                        assert_inside(&v, corner, slack, what);
                    }
                    if let Some(m) = mark {
                        let d = (m.0 - centre.0).hypot(m.1 - centre.1);
                        assert!((d - radius).abs() <= 1e-9 * (1.0 + radius), "{what}");
                    }
                }
                (Outline::Dot(_), Outline::Dot(s)) => assert_inside(&v, *s, slack, what),
                other => panic!("{what}: world and screen differ: {other:?}"),
            }
        }
    }
    if let Some(g) = scene.ground {
        assert_inside(&v, (g.x.0, g.y), slack, what);
        assert_inside(&v, (g.x.1, g.y), slack, what);
    }
}
