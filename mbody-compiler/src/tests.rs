//! Every compile-time check, as a small model with the error it must produce: message, line and
//! column. Also: several independent errors in one build, and random text never panics.

use super::diag::line_col;
use super::generate::Source;
use crate::compile::compile;

const SOURCE: Source = Source {
    name: "test.mbd",
    path: None,
};

/// A valid one-body model; tests edit one line of it.
const BASE: &str = "model Osc \"a mass on a spring\"
param m = 2 kg \"mass\"
param k = 800 N/m \"stiffness\"
param c = 4 N*s/m \"damping\"
param x0 = 0.1 m
param g = 9.81 m/s^2
coord x = 0.1 m \"height\"
gravity g
body block {
  mass m
  inertia m * x0^2
  pose free(0 * x, x)
  angle 0
}
spring s on x k k
damper d on x c c
";

fn base() -> String {
    BASE.to_string()
}

/// The errors of `src` as (message, line, column).
fn errors(src: &str) -> Vec<(String, usize, usize)> {
    match compile(src, &SOURCE) {
        Ok(_) => Vec::new(),
        Err(es) => es
            .iter()
            .map(|e| {
                let (l, c) = line_col(src, e.span.start);
                (e.message.clone(), l, c)
            })
            .collect(),
    }
}

/// Asserts that `src` fails with exactly one error containing `msg` at `line:col`.
#[track_caller]
fn fails(src: &str, msg: &str, line: usize, col: usize) {
    let es = errors(src);
    assert_eq!(es.len(), 1, "expected one error, got {es:#?}\n{src}");
    let (m, l, c) = &es[0];
    assert!(m.contains(msg), "`{m}` does not contain `{msg}`");
    assert_eq!((*l, *c), (line, col), "position of `{m}`");
}

fn with(old: &str, new: &str) -> String {
    let b = base();
    assert!(b.contains(old), "{old}");
    b.replacen(old, new, 1)
}

#[test]
fn the_base_model_compiles() {
    assert_eq!(errors(&base()), Vec::new());
}

#[test]
fn syntax_errors_say_what_was_expected() {
    fails(
        &with("spring s on x k k", "spring s on x k"),
        "syntax error: expected an expression, found `damper`",
        16,
        1,
    );
    fails(
        &with("param m = 2 kg", "param m = kg"),
        "expected a number",
        2,
        11,
    );
    fails(&with("  angle 0", "  angel 0"), "found `angel`", 13, 3);
}

#[test]
fn unknown_and_duplicate_names() {
    fails(
        &with("spring s on x k k", "spring s on x k kk"),
        "unknown name `kk`",
        15,
        17,
    );
    fails(
        &format!("{}let k = 2\n", base()),
        "`k` is defined twice",
        17,
        5,
    );
    fails(
        &with("damper d on x c c", "damper s on x c c"),
        "two force elements are named `s`",
        16,
        8,
    );
    fails(
        &with("spring s on x k k", "spring s on block.tip.y k k"),
        "has no point `tip`",
        15,
        19,
    );
    fails(
        &with("  angle 0", "  angle sinn(x)"),
        "unknown function `sinn`",
        13,
        9,
    );
    fails(
        &format!("{}let pi = 3\n", base()),
        "`pi` is a built-in name",
        17,
        5,
    );
    fails(
        &format!("{}param type = 2 kg\n", base()),
        "Rust keyword",
        17,
        7,
    );
}

#[test]
fn values_with_units() {
    let src = with("  inertia m * x0^2", "  inertia m * (100 [mm])^2");
    assert_eq!(errors(&src), Vec::new());
    fails(
        &with("  inertia m * x0^2", "  inertia m * (100 [s])^2"),
        "moment of inertia must be in kg m^2",
        11,
        11,
    );
    fails(
        &with("  inertia m * x0^2", "  inertia m * x0 [m]"),
        "a unit can be given to a dimensionless number or vector only",
        11,
        15,
    );
    fails(
        &with("  inertia m * x0^2", "  inertia m * (1 [parsec])^2"),
        "unknown unit `parsec`",
        11,
        19,
    );
}

#[test]
fn cycles_of_definitions() {
    let src = with("gravity g", "gravity g\nlet a = b + x\nlet b = 2 * a");
    let es = errors(&src);
    assert!(
        es.iter()
            .any(|e| e.0.contains("`a` is defined in terms of itself") && e.1 == 9),
        "{es:?}"
    );
    let src = with("  pose free(0 * x, x)", "  pose at block.centre");
    let es = errors(&src);
    assert!(
        es.iter()
            .any(|e| e.0.contains("pose of `block` depends on itself")),
        "{es:?}"
    );
}

#[test]
fn dimensions() {
    fails(
        &with("  angle 0", "  angle x"),
        "an angle must be in 1 (dimensionless), this is in m",
        13,
        9,
    );
    fails(
        &with("  mass m", "  mass k"),
        "a mass must be in kg, this is in N/m",
        10,
        8,
    );
    fails(
        &with("  inertia m * x0^2", "  inertia m * x0"),
        "moment of inertia must be in kg m^2",
        11,
        11,
    );
    fails(
        &with("spring s on x k k", "spring s on x k c"),
        "the stiffness must be in N/m",
        15,
        17,
    );
    fails(
        &with("damper d on x c c", "damper d on x c k"),
        "the damping coefficient must be in N s/m",
        16,
        17,
    );
    fails(
        &with("spring s on x k k", "spring s on x k k rest 2"),
        "the rest value must be in m",
        15,
        24,
    );
    fails(
        &with("  angle 0", "  angle sin(x)"),
        "the argument of `sin` must be dimensionless",
        13,
        13,
    );
    fails(
        &with("  angle 0", "  angle exp(x / x0) + ln(m)"),
        "the argument of `ln` must be dimensionless",
        13,
        26,
    );
    fails(
        &with("  pose free(0 * x, x)", "  pose free(0 * x, x + m)"),
        "cannot add `x` in m and `m` in kg",
        12,
        20,
    );
    fails(
        &with("param g = 9.81 m/s^2", "param g = 9.81 m/s"),
        "gravity must be in m/s^2, this is in m/s",
        8,
        9,
    );
    fails(
        &with("param g = 9.81 m/s^2", "param g = 9.81 furlong"),
        "unknown unit `furlong`",
        6,
        16,
    );
    fails(
        &with("  angle 0", "  angle x^x0"),
        "an exponent must be dimensionless",
        13,
        11,
    );
}

#[test]
fn dimensions_of_force_laws_torques_and_energy_terms() {
    let law = "spring s on x force k * defl energy k * defl^2 / 2";
    assert_eq!(errors(&with("spring s on x k k", law)), Vec::new());
    fails(
        &with(
            "spring s on x k k",
            "spring s on x force k * defl^2 energy k * defl^2 / 2",
        ),
        "a force law must be in N",
        15,
        21,
    );
    fails(
        &with(
            "spring s on x k k",
            "spring s on x force k * defl energy k * defl^2 / 3",
        ),
        "this energy does not belong to the force law",
        15,
        37,
    );
    fails(
        &with("damper d on x c c", "potential v m * x"),
        "a potential energy must be in J",
        16,
        13,
    );
    fails(
        &with("damper d on x c c", "dissipation w c * x^2"),
        "a dissipation function must be in W",
        16,
        15,
    );
    fails(
        &with("damper d on x c c", "generalized f on x k"),
        "this generalized force must be in N",
        16,
        20,
    );
    let two = "body b2 {\n  mass m\n  inertia m * x0^2\n  pose free(0 * x, 0 * x)\n  angle x / x0\n}\ntorsion t between block and b2 k k\n";
    fails(
        &format!("{}{two}", base()),
        "a torsion stiffness (N m/rad) must be in J (N m), this is in N/m",
        23,
        34,
    );
}

#[test]
fn structure() {
    fails(
        &with(
            "coord x = 0.1 m \"height\"",
            "coord x = 0.1 m \"height\"\ncoord z m",
        ),
        "coordinate `z` appears nowhere in the model",
        8,
        7,
    );
    fails(
        &with(
            "coord x = 0.1 m \"height\"",
            "coord x = 0.1 m \"height\"\ncoord z m",
        )
        .replace("spring s on x k k", "spring s on x + z k k"),
        "no kinetic energy depends on `z`",
        8,
        7,
    );
    fails(
        &with("  mass m", "  mass -m"),
        "the mass of `block` is -2e0 kg at the default parameters",
        10,
        8,
    );
    // A massless rotor (a wheel's spin whose mass another body carries) is a body.
    let rotor = base()
        + "coord th rad \"spin\"\nbody rotor {\n  mass 0\n  inertia m * x0^2\n  \
           pose at block.centre\n  angle th\n}\n";
    assert_eq!(errors(&rotor), Vec::new(), "{rotor}");
    // A body that does not turn cannot be a massless rotor.
    fails(
        &with("  mass m", "  mass 0"),
        "the mass of `block` is 0e0 kg at the default parameters",
        10,
        8,
    );
    fails(
        &with(
            "coord x = 0.1 m \"height\"",
            "coord x = 0.1 m \"height\"\ncoord z m",
        )
        .replace("pose free(0 * x, x)", "pose free(0 * x, x + z)"),
        "the mass matrix is not positive definite",
        8,
        7,
    );
    fails(
        &base().replace("model Osc \"a mass on a spring\"\n", ""),
        "the model has no name",
        1,
        1,
    );
}

#[test]
fn independent_errors_are_reported_together() {
    let src = with("spring s on x k k", "spring s on x k kk")
        .replace("  mass m", "  mass k")
        .replace("param c = 4 N*s/m", "param c = 4 N*s/qq");
    let es = errors(&src);
    let lines: Vec<usize> = es.iter().map(|e| e.1).collect();
    assert_eq!(lines, vec![4, 10, 15], "{es:#?}");
}

#[test]
fn the_rendered_error_names_the_file_and_shows_the_line() {
    let src = with("  mass m", "  mass k");
    let es = compile(&src, &SOURCE).unwrap_err();
    let r = es[0].render("models/osc.mbd", &src);
    assert!(
        r.starts_with("models/osc.mbd:10:8: unit mismatch: a mass must be in kg"),
        "{r}"
    );
    assert!(r.contains("10 |   mass k\n   |        ^"), "{r}");
}

/// Random edits of a valid model (deleted, duplicated and swapped characters, random bytes) give
/// a model or errors, never a panic.
#[test]
fn random_text_never_panics() {
    never_panics(&base(), 400);
}

/// The same for a model with tables, as points and as a law, a damper and a call.
#[test]
fn random_edits_of_tables_never_panic() {
    let text = with(
        "spring s on x k k\ndamper d on x c c\n",
        "table t [mm] -> [kN] { -30 -2.0, -10 -0.5, 0 0, 4 0.09, 20 0.9 }\n\
         table v [m/s] -> [N] { -1 -50, 0 0, 1 80 }\n\
         spring s on x table t rest x0\ndamper d on x table v\n\
         potential e t(x) * 1 [m]\n",
    );
    assert!(errors(&text).is_empty(), "{:?}", errors(&text));
    never_panics(&text, 400);
}

/// `rounds` random edits of `text`, each compiled without a panic.
fn never_panics(text: &str, rounds: usize) {
    let bytes: Vec<char> = text.chars().collect();
    let alphabet: Vec<char> = "()[]{},.^*/+-=#\"\n 0123456789eEabxyz_°".chars().collect();
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = |n: usize| {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state % n as u64) as usize
    };
    for _ in 0..rounds {
        let mut s = bytes.clone();
        for _ in 0..1 + next(4) {
            let i = next(s.len());
            match next(4) {
                0 => {
                    s.remove(i);
                }
                1 => s.insert(i, alphabet[next(alphabet.len())]),
                2 => {
                    let j = next(s.len());
                    s.swap(i, j);
                }
                _ => {
                    let j = (i + next(40)).min(s.len());
                    let piece: Vec<char> = s[i..j].to_vec();
                    let k = next(s.len());
                    for (o, c) in piece.into_iter().enumerate() {
                        s.insert(k + o, c);
                    }
                }
            }
        }
        let src: String = s.into_iter().collect();
        let result = std::panic::catch_unwind(|| {
            if let Err(es) = compile(&src, &SOURCE) {
                for e in es {
                    let _ = e.render("f", &src);
                }
            }
        });
        assert!(result.is_ok(), "panicked on:\n{src}");
    }
}

#[test]
fn the_macro_entry_reports_bad_arguments_as_compile_errors() {
    use quote::quote;
    for input in [
        quote! {},
        quote! { 42 },
        quote! { "a.mbd", "b.mbd" },
        quote! { foo },
    ] {
        let out = super::expand(input).to_string();
        assert!(out.contains("compile_error"), "{out}");
        assert!(out.contains("takes one string literal"), "{out}");
    }
    let out = super::expand(quote! { "no/such/model.mbd" }).to_string();
    assert!(out.contains("cannot read model file"), "{out}");
    let text = format!("{}spring z on x k q\n", base());
    let out = super::expand(quote! { #text }).to_string();
    assert!(out.contains("<inline>:17:17: unknown name `q`"), "{out}");
    let out = super::expand(quote! { #BASE }).to_string();
    assert!(
        out.contains("impl :: mbody :: core :: Model for Osc"),
        "{out}"
    );
    // Thousands of errors: the first MAX_ERRORS shown, the rest counted.
    let mut text = base();
    for _ in 0..3000 {
        text.push_str("let k = 1\n");
    }
    let out = super::expand(quote! { #text }).to_string();
    assert_eq!(
        out.matches("compile_error").count(),
        super::MAX_ERRORS + 1,
        "{out}"
    );
    assert!(
        out.contains(&format!("and {} more errors", 3000 - super::MAX_ERRORS)),
        "{out}"
    );
}

#[test]
fn declared_parameter_ranges() {
    let src = with(
        "param k = 800 N/m \"stiffness\"",
        "param k = 800 N/m in [0.2, 2] \"stiffness\"",
    );
    assert!(!errors(&src).is_empty(), "800 N/m is outside [0.2, 2] N/m");
    let src = with(
        "param x0 = 0.1 m",
        "param x0 = 0.1 m in [50, 200]\nparam x1 = 100 mm in [50, 200]",
    );
    fails(
        &src,
        "the default 0.1 m of `x0` lies outside its declared range [50, 200] m",
        5,
        12,
    );
    let src = with(
        "param x0 = 0.1 m",
        "param x0 = 100 mm in [50, 200] \"offset\"",
    );
    let syntax = crate::compile::parse(&src).expect("parses");
    let checked = crate::compile::check(&src, &syntax).expect("checks");
    let x0 = checked
        .model()
        .params
        .iter()
        .find(|p| p.name == "x0")
        .expect("x0");
    // 50 mm and 200 mm in SI, computed from the written unit, not copied from it.
    assert_eq!(x0.range, Some((50.0 * 1e-3, 200.0 * 1e-3)));
    assert_eq!(x0.doc, "offset");
    fails(
        &with(
            "param k = 800 N/m \"stiffness\"",
            "param k = 800 N/m in [900, 100]",
        ),
        "the range of `k` is empty: 900 is not below 100",
        3,
        19,
    );
    fails(
        &with(
            "param k = 800 N/m \"stiffness\"",
            "param k = 800 N/m in [100 900]",
        ),
        "a range `in [lo, hi]`",
        3,
        19,
    );
}

// ---- closed loops -------------------------------------------------------------------------------

/// The checked model of `src`, which must compile.
fn checked(src: &str) -> crate::compile::Checked {
    let syntax = crate::compile::parse(src).unwrap_or_else(|e| panic!("{e:#?}"));
    crate::compile::check(src, &syntax).unwrap_or_else(|e| panic!("{e:#?}\n{src}"))
}

/// The line and column where `needle` first starts in `src`.
fn at(src: &str, needle: &str) -> (usize, usize) {
    line_col(
        src,
        src.find(needle)
            .unwrap_or_else(|| panic!("`{needle}` in the text")),
    )
}

/// Asserts that `src` fails with exactly one error containing every piece of `msg`, at the
/// start of `needle`.
#[track_caller]
fn fails_at(src: &str, msg: &[&str], needle: &str) {
    let es = errors(src);
    assert_eq!(es.len(), 1, "expected one error, got {es:#?}\n{src}");
    let (m, l, c) = &es[0];
    for piece in msg {
        assert!(m.contains(piece), "`{m}` does not contain `{piece}`");
    }
    assert_eq!((*l, *c), at(src, needle), "position of `{m}`");
}

/// A four-bar: a crank (length `a`) pinned to ground at the origin, a coupler (`b`) pinned to
/// the crank's end, a rocker (`c`) pinned to ground at `(d, 0)`, closed by a pin between the
/// coupler's end and the rocker's end. Each link's centre is its middle.
fn four_bar(l: [f64; 4], th: [f64; 3], extra: &str) -> String {
    let [a, b, c, d] = l;
    let [t2, t3, t4] = th;
    format!(
        "model FourBar \"a four-bar\"
param a = {a} m
param b = {b} m
param c = {c} m
param d = {d} m
coord th2 = {t2} rad \"crank\"
coord th3 = {t3} rad \"coupler\"
coord th4 = {t4} rad \"rocker\"
gravity 9.81 [m/s^2]
body crank {{
  mass 1 [kg]
  inertia 0.01 [kg*m^2]
  pose pin([-a/2, 0], [0, 0] [m])
  angle th2
  point A = [a/2, 0]
}}
body coupler {{
  mass 1 [kg]
  inertia 0.01 [kg*m^2]
  pose pin([-b/2, 0], crank.A)
  angle th3
  point B = [b/2, 0]
}}
body rocker {{
  mass 1 [kg]
  inertia 0.01 [kg*m^2]
  pose pin([-c/2, 0], [d, 0])
  angle th4
  point B = [c/2, 0]
}}
join coupler_rocker coupler.B to rocker.B
{extra}"
    )
}

/// `x − y` brought into (−π, π].
fn angle_diff(x: f64, y: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let d = (x - y).rem_euclid(t);
    if d > t / 2.0 { d - t } else { d }
}

/// Freudenstein's equation `K1 cos θ4 − K2 cos θ2 + K3 = cos(θ2 − θ4)` solved in closed form
/// for the rocker angle, both branches, with the coupler angle of each.
fn freudenstein([a, b, c, d]: [f64; 4], t2: f64) -> [(f64, f64); 2] {
    let (k1, k2) = (d / a, d / c);
    let k3 = (a * a - b * b + c * c + d * d) / (2.0 * a * c);
    let big_a = t2.cos() - k1 - k2 * t2.cos() + k3;
    let big_b = -2.0 * t2.sin();
    let big_c = k1 - (k2 + 1.0) * t2.cos() + k3;
    let root = (big_b * big_b - 4.0 * big_a * big_c).sqrt();
    [1.0, -1.0].map(|s| {
        let t4 = 2.0 * (-big_b + s * root).atan2(2.0 * big_a);
        let (ax, ay) = (a * t2.cos(), a * t2.sin());
        let (bx, by) = (d + c * t4.cos(), c * t4.sin());
        // The coupler's length is the independent check of the root.
        assert!(((bx - ax).hypot(by - ay) - b).abs() < 1e-12);
        ((by - ay).atan2(bx - ax), t4)
    })
}

/// A four-bar written a few millimetres open assembles onto Freudenstein's solution at the
/// assembled crank angle, on the branch nearest to the written angles: open and crossed.
#[test]
fn a_four_bar_assembles_onto_freudensteins_solution() {
    let l = [0.1, 0.35, 0.3, 0.4];
    let t2 = 60f64.to_radians();
    let branches = freudenstein(l, t2);
    for (k, &(t3, t4)) in branches.iter().enumerate() {
        // 20 mrad on a 350 mm coupler and 15 mrad on a 300 mm rocker: 7 and 4.5 mm off.
        let written = [t2, t3 + 0.02, t4 - 0.015];
        let c = checked(&four_bar(l, written, ""));
        let m = c.model();
        let lp = &m.loops;
        assert_eq!(lp.written, written.to_vec());
        let q = &lp.assembled;
        let defaults: Vec<f64> = m.coords.iter().map(|c| c.default).collect();
        assert_eq!(&defaults, q, "the assembled values are the reference");
        let solved = freudenstein(l, q[0]);
        let nearest = solved
            .iter()
            .min_by(|x, y| {
                angle_diff(x.1, written[2])
                    .abs()
                    .total_cmp(&angle_diff(y.1, written[2]).abs())
            })
            .expect("two branches");
        assert!(
            angle_diff(q[2], nearest.1).abs() < 1e-10,
            "branch {k}: {q:?} vs {nearest:?}"
        );
        assert!(
            angle_diff(q[1], nearest.0).abs() < 1e-10,
            "branch {k}: {q:?} vs {nearest:?}"
        );
        // The branch kept is the written one: the other is far.
        let other = &solved[1 - k];
        assert!(angle_diff(q[2], other.1).abs() > 0.1);
        assert_eq!((lp.rank, lp.dof), (2, 1));
        assert!(lp.moved.iter().any(|&(j, _)| j == 1) && lp.moved.iter().any(|&(j, _)| j == 2));
        for &(j, dq) in &lp.moved {
            assert_eq!(dq, q[j] - written[j]);
        }
        assert_eq!(lp.loops[0].bodies, ["crank", "coupler", "rocker", "ground"]);
        // L: the largest distance between two points, here the ground pivot of the rocker
        // (the rocker's pin point) and the far end of the written coupler or crank.
        assert!(
            lp.length_scale > 0.3 && lp.length_scale < 0.8,
            "{}",
            lp.length_scale
        );
    }
}

/// A slider-crank closed by a slider joint (the rod's end on the x axis) and, with a piston
/// body, by a pin: the piston sits at `x = r cos θ + √(l² − r² sin² θ)`.
#[test]
fn a_slider_crank_assembles_onto_its_closed_form() {
    let head = "model SliderCrank \"a slider-crank\"
param r = 0.05 m
param l = 0.2 m
coord th = 0.7 rad \"crank\"
coord phi = -0.1 rad \"rod\"
body crank {
  mass 1 [kg]
  inertia 0.001 [kg*m^2]
  pose pin([-r/2, 0], [0, 0] [m])
  angle th
  point A = [r/2, 0]
}
body rod {
  mass 1 [kg]
  inertia 0.004 [kg*m^2]
  pose pin([-l/2, 0], crank.A)
  angle phi
  point B = [l/2, 0]
}
";
    let (r, l) = (0.05f64, 0.2f64);
    let closed = |th: f64| r * th.cos() + (l * l - r * r * th.sin().powi(2)).sqrt();
    let c = checked(&format!(
        "{head}join piston rod.B along [0, 0] [m], [2, 0]\n"
    ));
    let m = c.model();
    let q = &m.loops.assembled;
    let x = r * q[0].cos() + l * q[1].cos();
    assert!((x - closed(q[0])).abs() < 1e-12, "{x} vs {}", closed(q[0]));
    assert!((r * q[0].sin() + l * q[1].sin()).abs() < 1e-13);
    assert_eq!((m.loops.rank, m.loops.dof), (1, 1));
    assert_eq!(m.loops.loops[0].bodies, ["crank", "rod", "ground"]);
    let piston = "coord xp = 0.25 m \"piston\"
body piston {
  mass 0.5 [kg]
  inertia 0 [kg*m^2]
  pose free(xp, 0)
  angle 0
}
join wrist rod.B to piston.centre
";
    let c = checked(&format!("{head}{piston}"));
    let m = c.model();
    let q = &m.loops.assembled;
    assert!(
        (q[2] - closed(q[0])).abs() < 1e-12,
        "{} vs {}",
        q[2],
        closed(q[0])
    );
    assert_eq!((m.loops.rank, m.loops.dof), (2, 1));
    assert_eq!(
        m.loops.loops[0].bodies,
        ["crank", "rod", "piston", "ground"]
    );
}

/// A four-bar whose links are too short to reach: stretched along the ground line they still
/// miss by `d − a − b − c` = 500 − 100 − 150 − 200 = 50 mm.
#[test]
fn a_loop_that_cannot_close_says_by_how_much() {
    let src = four_bar([0.1, 0.15, 0.2, 0.5], [0.3, 0.1, 3.0], "");
    fails_at(
        &src,
        &["the loop `coupler_rocker` misses by 50.00 mm: coupler.B is 50.00 mm from rocker.B"],
        "join coupler_rocker",
    );
}

/// The same pin twice, and a parallelogram with a third crank: redundant at every
/// configuration, the dependent joints named.
#[test]
fn redundant_constraints_name_the_dependent_set() {
    let l = [0.1, 0.35, 0.3, 0.4];
    let (t3, t4) = freudenstein(l, 1.0)[0];
    let src = four_bar(l, [1.0, t3, t4], "join again rocker.B to coupler.B\n");
    fails_at(
        &src,
        &[
            "redundant constraints: the equations of `coupler_rocker` and `again` are dependent",
            "4 equations, 2 independent",
        ],
        "join again",
    );
    // A parallelogram (cranks 100 mm, coupler and ground 400 mm) with a third crank from
    // (200, 0) mm to the coupler's middle: one degree of freedom, four coordinates, four
    // equations of which three are independent.
    let third = "coord th5 = 1.0 rad
body third {
  mass 1 [kg]
  inertia 0.01 [kg*m^2]
  pose pin([-0.05, 0] [m], [0.2, 0] [m])
  angle th5
  point E = [0.05, 0] [m]
}
join middle third.E to coupler.at([0, 0] [m])
";
    let src = four_bar([0.1, 0.4, 0.1, 0.4], [1.0, 0.0, 1.0], third);
    fails_at(
        &src,
        &[
            "the equations of `coupler_rocker` and `middle` are dependent",
            "4 equations, 3 independent",
        ],
        "join middle",
    );
}

/// A four-bar with `a + b = c + d` written with every link on the ground line: its Jacobian
/// loses rank there and only there, a toggle, not redundancy.
#[test]
fn a_toggle_position_is_not_redundancy() {
    let src = four_bar([0.1, 0.35, 0.05, 0.4], [0.0, 0.0, 0.0], "");
    fails_at(
        &src,
        &[
            "the reference configuration is a toggle (dead-centre) position of `coupler_rocker`",
            "closing crank, coupler, rocker, ground",
            "rank 1 for 2 equations",
        ],
        "join coupler_rocker",
    );
    // Moved away from it, the same linkage assembles.
    let c = checked(&four_bar([0.1, 0.35, 0.05, 0.4], [0.3, 0.0, 0.0], ""));
    let m = c.model();
    assert_eq!(m.loops.dof, 1);
}

#[test]
fn constraints_are_scleronomic() {
    let l = [0.1, 0.35, 0.3, 0.4];
    let (t3, t4) = freudenstein(l, 1.0)[0];
    let base = four_bar(l, [1.0, t3, t4], "");
    let src = base.replace(
        "join coupler_rocker coupler.B to rocker.B",
        "join coupler_rocker coupler.B to rocker.B + [0.001 [m/s] * time, 0]",
    );
    fails_at(
        &src,
        &["`coupler_rocker` depends on `time`: a joint or constraint must be scleronomic"],
        "rocker.B + [",
    );
    let src = format!("{base}input u m \"a road\"\nconstraint lift crank.A.y = u\n");
    fails_at(&src, &["`lift` depends on the input `u`"], "u\n");
}

#[test]
fn misused_joints_and_constraints_are_located() {
    let l = [0.1, 0.35, 0.3, 0.4];
    let (t3, t4) = freudenstein(l, 1.0)[0];
    let base = four_bar(l, [1.0, t3, t4], "");
    let join = "join coupler_rocker coupler.B to rocker.B";
    let edit = |new: &str| base.replace(join, new);
    fails_at(
        &edit("join coupler_rocker coupler.B to rocker.D"),
        &["body `rocker` has no point `D`"],
        "D\n",
    );
    fails_at(
        &edit("join coupler_rocker coupler.B to rocker.angle"),
        &["a joint's point must be a vector `[x, y]` in m"],
        "rocker.angle",
    );
    fails_at(
        &edit("join coupler_rocker coupler.B to [1, 0]"),
        &["unit mismatch: a joint's point must be a vector in m"],
        "[1, 0]",
    );
    fails_at(
        &edit("join coupler_rocker coupler.B to coupler.centre"),
        &["both points of the pin `coupler_rocker` are on `coupler`"],
        "coupler.centre",
    );
    fails_at(
        &format!("{base}join coupler_rocker crank.A to rocker.B\n"),
        &["two joints or constraints are named `coupler_rocker`"],
        "coupler_rocker crank",
    );
    fails_at(
        &format!("{base}spring s between crank.A and rocker.B k 1 [N/m]\nconstraint s th2 = 1\n"),
        &["`s` already names a force element"],
        "s th2",
    );
    fails_at(
        &format!("{base}constraint c th2 = 1 [m]\n"),
        &["unit mismatch: the sides of the constraint `c` are in 1 (dimensionless) and m"],
        "constraint c",
    );
    fails_at(
        &format!("{base}constraint c th2 * 1 [kg] = 0\n"),
        &["the constraint `c` is in kg: a geometric constraint is a length, an angle"],
        "constraint c",
    );
    fails_at(
        &format!("{base}join fixed [0, 0] [m] to [d, 0]\n"),
        &["`fixed` depends on no coordinate"],
        "join fixed",
    );
    fails_at(
        &edit("join coupler_rocker coupler.B along rocker.B, [0, 0]"),
        &["the direction of a slider cannot be zero"],
        "[0, 0]\n",
    );
    fails_at(
        &edit("join coupler_rocker coupler.B along rocker.B, rocker.dir([0, 0])"),
        &["the direction of a slider cannot be zero"],
        "rocker.dir",
    );
    fails_at(
        &edit("join coupler_rocker coupler.B along rocker.B, crank.angle"),
        &["the direction of a slider must be a vector"],
        "crank.angle",
    );
}

/// Random edits of a model with every kind of loop statement: a model or errors, never a panic.
#[test]
fn random_edits_of_loops_never_panic() {
    let l = [0.1, 0.35, 0.3, 0.4];
    let (t3, t4) = freudenstein(l, 1.0)[0];
    let pin = four_bar(l, [1.0, t3 + 0.01, t4], "");
    let join = "join coupler_rocker coupler.B to rocker.B";
    let slider = pin.replace(
        join,
        "join slide coupler.B along rocker.centre, rocker.dir([1, 0])",
    );
    let reach = pin.replace(join, "constraint reach norm(coupler.B - [d, 0]) = c");
    for text in [pin, slider, reach] {
        let syntax = crate::compile::parse(&text).expect("parses");
        assert!(crate::compile::check(&text, &syntax).is_ok(), "{text}");
        assert!(errors(&text).is_empty(), "{text}");
        never_panics(&text, 100);
    }
}

/// A triangle of two links pinned to ground and to each other cannot move.
#[test]
fn a_loop_that_removes_every_degree_of_freedom_is_an_error() {
    let src = "model Truss \"two links\"
coord t1 = 1.0 rad
coord t2 = 2.0 rad
body left {
  mass 1 [kg]
  inertia 0.01 [kg*m^2]
  pose pin([-0.5, 0] [m], [0, 0] [m])
  angle t1
  point E = [0.5, 0] [m]
}
body right {
  mass 1 [kg]
  inertia 0.01 [kg*m^2]
  pose pin([-0.5, 0] [m], [1, 0] [m])
  angle t2
  point E = [0.5, 0] [m]
}
join apex left.E to right.E
";
    fails_at(
        src,
        &[
            "the loops remove every degree of freedom: 2 coordinates, 2 independent constraint equations",
        ],
        "join apex",
    );
}

/// A general constraint: the crank end held at a fixed distance from a ground point (a link
/// of zero mass written as an equation) is the four-bar again, with the same degrees of
/// freedom and the same assembled rocker angle as the joint.
#[test]
fn a_general_constraint_is_the_joint_it_describes() {
    let l = [0.1, 0.35, 0.3, 0.4];
    let t2 = 1.0;
    let (t3, t4) = freudenstein(l, t2)[0];
    // Coupler and crank only: the coupler's end 300 mm from the rocker's pivot.
    let src = four_bar(l, [t2, t3 + 0.01, t4], "").replace(
        "join coupler_rocker coupler.B to rocker.B",
        "constraint reach norm(coupler.B - [d, 0]) = c",
    );
    let c = checked(&src);
    let m = c.model();
    assert_eq!(
        m.loops.dof, 2,
        "th4 is free now: crank and coupler carry one equation"
    );
    let q = &m.loops.assembled;
    let (bx, by) = (
        0.1 * q[0].cos() + 0.35 * q[1].cos(),
        0.1 * q[0].sin() + 0.35 * q[1].sin(),
    );
    assert!(((bx - 0.4).hypot(by) - 0.3).abs() < 1e-12);
    assert_eq!(m.loops.loops[0].bodies, ["crank", "coupler", "ground"]);
    // A linear constraint is met in one minimum-norm step: the orthogonal projection of the
    // written values onto the plane th2 − th3 = 0.5, with th4 untouched.
    let w = [1.0, 0.2, 2.0];
    let src = four_bar(l, w, "").replace(
        "join coupler_rocker coupler.B to rocker.B",
        "constraint lin th2 - th3 = 0.5",
    );
    let c = checked(&src);
    let m = c.model();
    let e = (w[0] - w[1] - 0.5) / 2.0;
    let want = [w[0] - e, w[1] + e, w[2]];
    for (got, want) in m.loops.assembled.iter().zip(want) {
        assert!((got - want).abs() < 1e-15, "{got} vs {want}");
    }
    assert_eq!(
        m.loops.moved.iter().map(|p| p.0).collect::<Vec<_>>(),
        [0, 1]
    );
    assert_eq!((m.loops.iterations, m.loops.dof), (1, 2));
}

/// The derived outputs against central differences, for a pin, a slider and a general
/// constraint: `Φ_q` of `Φ`, `Σ λ_i ∂²Φ_i/∂q²` of `λᵀΦ_q`, and `γ = (Φ_q q̇)_q q̇` against the second
/// difference of `Φ` along `q̇` (`d²/dh² Φ(q + h q̇) = q̇ᵀ Φ_qq q̇ = γ`).
#[test]
fn constraint_derivatives_match_differences() {
    let l = [0.1, 0.35, 0.3, 0.4];
    let (t3, t4) = freudenstein(l, 1.0)[0];
    let pin = four_bar(l, [1.0, t3, t4], "");
    let join = "join coupler_rocker coupler.B to rocker.B";
    let slider = pin.replace(
        join,
        "join coupler_rocker coupler.B along rocker.centre, rocker.dir([3, 0])",
    );
    let reach = pin.replace(join, "constraint reach norm(coupler.B - [d, 0])^2 = c^2");
    for (src, rows) in [(pin, 2), (slider, 1), (reach, 1)] {
        let c = checked(&src);
        let m = c.model();
        let lp = &m.loops;
        let n = m.coords.len();
        assert_eq!(lp.phi.len(), rows);
        let params: Vec<f64> = m.params.iter().map(|p| p.default).collect();
        let q0 = [0.9, 0.4, 1.7];
        let qd = [0.3, -1.1, 0.7];
        let eval = |q: &[f64], ids: &[crate::graph::Id]| {
            m.graph.eval(
                ids,
                &crate::graph::Env {
                    params: params.clone(),
                    coords: q.to_vec(),
                    rates: qd.to_vec(),
                    ..Default::default()
                },
            )
        };
        let h = 1e-5;
        let shifted = |j: usize, s: f64| {
            let mut q = q0.to_vec();
            q[j] += s;
            q
        };
        let jac = eval(&q0, &lp.jacobian);
        for j in 0..n {
            let (p, mm) = (
                eval(&shifted(j, h), &lp.phi),
                eval(&shifted(j, -h), &lp.phi),
            );
            for i in 0..rows {
                let fd = (p[i] - mm[i]) / (2.0 * h);
                assert!((jac[i + j * rows] - fd).abs() < 1e-9, "Φ_q[{i},{j}]");
            }
        }
        // Σ λ_i ∂²Φ_i/∂q² against the differences of λᵀΦ_q.
        let lambda = [1.7, -0.6][..rows].to_vec();
        let k_geo = m.graph.eval(
            &lp.geometric_stiffness,
            &crate::graph::Env {
                params: params.clone(),
                coords: q0.to_vec(),
                locals: lambda.clone(),
                ..Default::default()
            },
        );
        for j in 0..n {
            let (p, mm) = (
                eval(&shifted(j, h), &lp.jacobian),
                eval(&shifted(j, -h), &lp.jacobian),
            );
            for k in 0..n {
                let fd: f64 = (0..rows)
                    .map(|i| lambda[i] * (p[i + k * rows] - mm[i + k * rows]) / (2.0 * h))
                    .sum();
                assert!((k_geo[k + j * n] - fd).abs() < 1e-8, "K_geo[{k},{j}]");
            }
        }
        let g = eval(&q0, &lp.velocity_product);
        let along = |s: f64| -> Vec<f64> {
            let q: Vec<f64> = (0..n).map(|k| q0[k] + s * qd[k]).collect();
            eval(&q, &lp.phi)
        };
        let h = 1e-4;
        let (p, c, mm) = (along(h), along(0.0), along(-h));
        for i in 0..rows {
            let fd = (p[i] - 2.0 * c[i] + mm[i]) / (h * h);
            assert!((g[i] - fd).abs() < 1e-6, "γ[{i}]: {} vs {fd}", g[i]);
        }
    }
}

/// A friction element: its magnitude a force (a torque on an angle), not a negative constant;
/// its creep rate a positive constant rate of the measure. Random edits never panic.
#[test]
fn friction_elements_are_checked_where_they_are_written() {
    let ok = with(
        "damper d on x c c\n",
        "friction f on x force 0.2 * m * g creep 2 [mm/s]\n",
    );
    assert_eq!(errors(&ok), Vec::new());
    let on_angle = with(
        "damper d on x c c\n",
        "friction f on x / x0 force 3 [N*m]\n",
    );
    assert_eq!(errors(&on_angle), Vec::new());
    let cases: [(&str, &[&str], &str); 6] = [
        (
            "friction f on x force m * g * x",
            &["unit mismatch", "must be in N"],
            "m * g * x",
        ),
        (
            "friction f on x / x0 force 3 [N]",
            &["must be in J (N m)"],
            "3 [N]",
        ),
        (
            "friction f on x force -m * g",
            &["must not be negative"],
            "-m * g",
        ),
        (
            "friction f on x force m * g creep 0 * c / m",
            &["must be positive"],
            "0 * c / m",
        ),
        (
            "friction f on x force m * g creep 1 [mm]",
            &["unit mismatch", "m/s"],
            "1 [mm]",
        ),
        (
            "friction f on x force m * g creep x / (1 [s])",
            &["must be a constant"],
            "x / (1 [s])",
        ),
    ];
    for (line, msg, needle) in cases {
        let src = with("damper d on x c c", line);
        fails_at(&src, msg, needle);
    }
    never_panics(&ok, 300);
}
