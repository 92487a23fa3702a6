//! Hostile model text: the compiler answers every input with tokens or located errors, never a
//! panic, a stack overflow or a hang. Each input runs in a child process on a small stack under a
//! deadline (see `support`).
//!
//! - One test per class of input that once crashed, hung or was wrongly accepted.
//! - A seeded stream of mutations of every model in `models/`: deleted, duplicated and swapped
//!   tokens and lines, extreme numbers, units and exponents, long chains, truncations. The
//!   default is a few dozen per model, seconds in CI; `MBODY_MUTATIONS=5000` runs that many per
//!   model and `MBODY_MUTATION_SEED=n` another stream.

mod support;

use support::{DEADLINE, Outcome, run};

/// A valid one-body model; `{}` is where each test adds its lines.
const BASE: &str = "model Osc \"a mass on a spring\"
param m = 2 kg \"mass\"
param k = 800 N/m \"stiffness\"
coord x = 0.1 m \"height\"
body block {
  mass m
  inertia m * (0.1 [m])^2
  pose free(0 * x, x)
  angle 0
}
spring s on x k k
";

fn outcomes(inputs: &[String]) -> Vec<Outcome> {
    run(inputs).into_iter().map(|(o, _)| o).collect()
}

/// Asserts that every input fails with one error that contains `msg` at `line`.
#[track_caller]
fn each_fails(inputs: &[String], msg: &str, line: usize) {
    for (i, o) in outcomes(inputs).into_iter().enumerate() {
        match &o {
            Outcome::Errors(es)
                if es.iter().any(|(m, l, _)| m.contains(msg) && *l == line) && es.len() <= 2 => {}
            _ => panic!(
                "input {i}: expected an error `{msg}` on line {line}, got {o:?}\n{}",
                &inputs[i].chars().take(300).collect::<String>()
            ),
        }
    }
}

fn with_let(expr: &str) -> String {
    format!("{BASE}let a = {expr}\n")
}

#[test]
fn long_operator_chains_are_located_errors() {
    let n = 20_000;
    let inputs = [
        with_let(&format!("{}1", "-".repeat(n))),
        with_let(&format!("1{}", "^1".repeat(n))),
        with_let(&format!("x{}", " + x".repeat(n))),
        with_let(&format!("x{}", " * 2".repeat(n))),
        with_let(&format!("[x, x]{}", ".x".repeat(n))),
        with_let(&format!("{}x{}", "(".repeat(n), ")".repeat(n))),
        with_let(&format!("{}x{}", "[".repeat(n), "]".repeat(n))),
        with_let(&format!("{}x{}", "sin(".repeat(n), ")".repeat(n))),
    ];
    each_fails(&inputs, "nested deeper than", 12);
}

#[test]
fn the_deepest_accepted_expressions_compile_on_a_small_stack() {
    // 64 brackets and 200 levels are the limits.
    let (brackets, n) = (64, 199);
    let sines = |inner: &str| {
        format!(
            "{}{inner}{}",
            "sin(".repeat(brackets - 1),
            ")".repeat(brackets - 1)
        )
    };
    let inputs = [
        with_let(&sines("x / 1 [m]")),
        with_let(&format!(
            "{}x{}",
            "(".repeat(brackets),
            ")".repeat(brackets)
        )),
        with_let(&format!("{}x", "-".repeat(n))),
        with_let(&format!("x{}", " + x".repeat(n))),
        with_let(&format!("2{}", "^1".repeat(n))),
        with_let(&sines(&format!(
            "x / 1 [m]{}",
            " + 1".repeat(n - brackets - 1)
        ))),
    ];
    assert_eq!(outcomes(&inputs), vec![Outcome::Compiled; inputs.len()]);
    // Deep expressions through a cycle of bodies: resolution recurses until its bound.
    let deep = sines(&format!("x / 1 [m]{}", " + 1".repeat(n - brackets - 1)));
    let mut bodies = String::new();
    for i in 0..50 {
        bodies.push_str(&format!(
            "body b{i} {{\n  mass m\n  inertia 1 [kg*m^2]\n  pose at b{}.centre + [{deep}, 0] [m]\n  angle 0\n}}\n",
            (i + 1) % 50
        ));
    }
    let o = outcomes(&[format!("{BASE}{bodies}")]);
    assert!(
        matches!(&o[0], Outcome::Errors(es) if es.iter().any(|e| e.0.contains("nested deeper"))),
        "{o:?}"
    );
}

#[test]
fn long_chains_of_definitions_compile() {
    // Thousands of lets, each defined by the next.
    let n = 3000;
    let mut lets = String::new();
    for i in 0..n {
        lets.push_str(&format!("let a{i} = a{} + 1 [m]\n", i + 1));
    }
    // Gravity is resolved after the definitions it names.
    lets.push_str(&format!(
        "let a{n} = x\nspring t on a0 k k\ngravity a0 / 1 [s^2]\n"
    ));
    // A thousand bodies, each posed on the next.
    let n = 1000;
    let mut bodies = String::new();
    for i in 0..n {
        bodies.push_str(&format!(
            "body b{i} {{\n  mass m\n  inertia m * (0.1 [m])^2\n  point p = [0.1, 0] [m]\n  pose at b{}.p\n  angle 0\n}}\n",
            i + 1
        ));
    }
    bodies.push_str(&format!(
        "body b{n} {{\n  mass m\n  inertia m * (0.1 [m])^2\n  point p = [0.1, 0] [m]\n  pose free(0 * x, x)\n  angle 0\n}}\n"
    ));
    let inputs = [format!("{BASE}{lets}"), format!("{BASE}{bodies}")];
    assert_eq!(
        outcomes(&inputs),
        vec![Outcome::Compiled, Outcome::Compiled]
    );
}

#[test]
fn cycles_of_many_definitions_are_located_errors() {
    let n = 5000;
    let mut lets = String::new();
    for i in 0..n {
        lets.push_str(&format!("let a{i} = a{} + 1 [m]\n", (i + 1) % n));
    }
    let o = outcomes(&[format!("{BASE}{lets}")]);
    let Outcome::Errors(es) = &o[0] else {
        panic!("{o:?}")
    };
    assert!(es.iter().all(|(_, l, _)| *l > 11), "{es:?}");
    assert!(es.iter().any(|(m, _, _)| m.contains("cycle")), "{es:?}");
}

#[test]
fn unit_exponents_that_overflow_are_located_errors() {
    let p = |u: &str| format!("{BASE}param q = 1 {u}\n");
    each_fails(
        &[
            p("m^2147483647*m"),
            p("1/kg^-2147483648"),
            p("m^99999999999"),
            p("m^-99999999999"),
        ],
        "exponent",
        12,
    );
    each_fails(
        &[
            with_let("(((((x^64)^64)^64)^64)^64)^64"),
            with_let("1 [m^2147483647] * 1 [m]"),
        ],
        "exponent",
        12,
    );
}

#[test]
fn unphysical_defaults_are_located_errors() {
    each_fails(
        &[format!("{BASE}param kk = 1e306 kN/m\n")],
        "not finite",
        12,
    );
    // `block` and `third` keep the mass matrix positive definite; `other` is still wrong.
    let second = |mass: &str, inertia: &str| {
        format!(
            "{BASE}coord th = 0 rad\nbody other {{\n  mass {mass}\n  inertia {inertia}\n  pose at block.centre\n  angle th\n}}\n\
             body third {{\n  mass m\n  inertia 2 [kg*m^2]\n  pose at block.centre\n  angle th\n}}\n"
        )
    };
    each_fails(&[second("-0.5 * m", "1 [kg*m^2]")], "mass", 14);
    // A turning body with an inertia may be a massless rotor; one that does not turn may not.
    assert_eq!(
        outcomes(&[second("0 [kg]", "1 [kg*m^2]")]),
        vec![Outcome::Compiled]
    );
    each_fails(
        &[format!(
            "{BASE}body other {{\n  mass 0 [kg]\n  inertia 1 [kg*m^2]\n  pose at block.centre\n  angle 0\n}}\n"
        )],
        "mass",
        13,
    );
    each_fails(&[second("m", "-1 [kg*m^2]")], "inertia", 15);
    each_fails(&[second("m", "0 [kg*m^2]")], "inertia", 15);
    each_fails(&[second("m", "0 / 0 [kg*m^2]")], "inertia", 15);
    // A body that never turns needs no inertia.
    let o = outcomes(&[format!(
        "{BASE}body other {{\n  mass m\n  inertia 0 [kg*m^2]\n  pose at block.centre\n  angle 0\n}}\n"
    )]);
    assert_eq!(o, vec![Outcome::Compiled]);
}

#[test]
fn too_many_inputs_and_no_degrees_of_freedom_are_located_errors() {
    let mut inputs = String::new();
    for i in 0..65_537 {
        inputs.push_str(&format!("input u{i} m\n"));
    }
    each_fails(&[format!("{BASE}{inputs}")], "inputs", 12 + 65_536);
    let still = BASE
        .replace("coord x = 0.1 m \"height\"\n", "")
        .replace("free(0 * x, x)", "at [0, 0] [m]")
        .replace("spring s on x k k\n", "");
    each_fails(&[still], "no degrees of freedom", 1);
}

#[test]
fn name_suggestions_take_bounded_time() {
    let long = |c: char| c.to_string().repeat(40_000);
    let two = format!("{BASE}let {} = 1\nlet z = {}\n", long('a'), long('b'));
    let mut many = BASE.to_string();
    for i in 0..8000 {
        many.push_str(&format!("let d{i} = u{i}\n"));
    }
    let o = outcomes(&[two, many]);
    assert!(
        matches!(&o[0], Outcome::Errors(es) if es.len() == 1 && es[0].0.contains("unknown name")),
        "{o:?}"
    );
    let Outcome::Errors(es) = &o[1] else {
        panic!("{o:?}")
    };
    assert!(es.len() <= 50, "{}", es.len());
    let last = &es[es.len() - 1].0;
    assert!(last.contains("more unknown names"), "{last}");
}

/// A small, seeded generator (splitmix64): the same stream on every machine.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }

    fn pick<'a>(&mut self, xs: &[&'a str]) -> &'a str {
        xs[self.below(xs.len())]
    }
}

/// Words, numbers, white space and single other characters.
fn tokens(text: &str) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    let class = |c: char| {
        if c.is_alphanumeric() || c == '_' || c == '.' {
            0
        } else if c.is_whitespace() {
            1
        } else {
            2
        }
    };
    for c in text.chars() {
        match out.last_mut() {
            Some(t) if class(c) != 2 && t.chars().last().map(class) == Some(class(c)) => t.push(c),
            _ => out.push(c.to_string()),
        }
    }
    out
}

const NUMBERS: &[&str] = &[
    "0",
    "-0",
    "1e308",
    "1e306",
    "1e-320",
    "1e999",
    "99999999999",
    "2147483647",
    "-2147483648",
    "4294967296",
    "65536",
    "0.0",
];

/// Words that start a statement or a clause.
const KEYWORDS: &[&str] = &[
    "model",
    "gravity",
    "param",
    "coord",
    "input",
    "let",
    "body",
    "spring",
    "torsion",
    "damper",
    "ring",
    "contact",
    "potential",
    "dissipation",
    "generalized",
    "draw",
    "mass",
    "inertia",
    "point",
    "pose",
    "angle",
    "between",
    "and",
    "rest",
    "force",
    "energy",
    "radii",
    "deflection",
    "radius",
    "k",
    "c",
    "on",
    "free",
    "pin",
    "slider",
    "rolling",
    "at",
    "line",
    "circle",
];

const UNITS: &[&str] = &[
    "m^2147483647*m",
    "kg^-2147483648/kg",
    "m^99999999999",
    "kN^1000",
    "s^-1000000",
    "mm^40",
    "1^5",
    "kg^0",
];

/// One random mutation of `text`.
fn mutate(text: &str, rng: &mut Rng) -> String {
    if text.is_empty() {
        return rng.pick(NUMBERS).to_string();
    }
    let mut t = tokens(text);
    let lines: Vec<&str> = text.split_inclusive('\n').collect();
    let n = t.len();
    let chain = [300, 3000, 30_000][rng.below(3)];
    let word = |t: &[String], rng: &mut Rng| {
        let words: Vec<usize> = (0..t.len())
            .filter(|&i| t[i].chars().next().is_some_and(char::is_alphanumeric))
            .collect();
        words.get(rng.below(words.len())).copied()
    };
    // A name or number inside an expression: not a keyword, not a name being declared.
    let operand = |t: &[String], rng: &mut Rng| {
        let next = |i: usize| t[i + 1..].iter().find(|x| !x.trim().is_empty());
        let spots: Vec<usize> = (0..t.len())
            .filter(|&i| {
                t[i].chars().next().is_some_and(char::is_alphanumeric)
                    && !KEYWORDS.contains(&t[i].as_str())
                    && !next(i).is_some_and(|n| n == "=" || n == "{" || n == "\"")
            })
            .collect();
        spots.get(rng.below(spots.len())).copied()
    };
    match rng.below(14) {
        0 => {
            t.remove(rng.below(n));
        }
        1 => {
            let i = rng.below(n);
            let x = t[i].clone();
            t.insert(i, x);
        }
        2 => {
            let (i, j) = (rng.below(n), rng.below(n));
            t.swap(i, j);
        }
        3..=5 => {
            let mut ls: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
            let (i, j) = (rng.below(ls.len()), rng.below(ls.len()));
            match rng.below(3) {
                0 => {
                    ls.remove(i);
                }
                1 => {
                    let l = ls[i].clone();
                    ls.insert(j, l);
                }
                _ => ls.swap(i, j),
            }
            return ls.concat();
        }
        6 => {
            let nums: Vec<usize> = (0..n)
                .filter(|&i| t[i].starts_with(|c: char| c.is_ascii_digit()))
                .collect();
            if let Some(&i) = nums.get(rng.below(nums.len())) {
                t[i] = rng.pick(NUMBERS).to_string();
            }
        }
        7 => {
            let units: Vec<usize> = (0..n)
                .filter(|&i| ["m", "kg", "s", "N", "rad", "mm"].contains(&t[i].as_str()))
                .collect();
            if let Some(&i) = units.get(rng.below(units.len())) {
                t[i] = rng.pick(UNITS).to_string();
            }
        }
        8 => {
            if let Some(i) = operand(&t, rng) {
                t[i] = match rng.below(6) {
                    0 => format!("{}{}", "-".repeat(chain), t[i]),
                    1 => format!("{}{}", t[i], "^1".repeat(chain)),
                    2 => format!("{}{}", t[i], " + 1".repeat(chain)),
                    3 => format!("{}{}", t[i], ".x".repeat(chain)),
                    4 => format!("{}{}{}", "(".repeat(chain), t[i], ")".repeat(chain)),
                    _ => format!("{}{}", "[".repeat(chain), t[i]),
                };
            }
        }
        9 => {
            let cut = rng.below(text.len());
            let cut = (0..=cut)
                .rev()
                .find(|&c| text.is_char_boundary(c))
                .unwrap_or(0);
            return text[..cut].to_string();
        }
        10 => {
            let junk = rng.pick(&[
                "\"", "{", "}", "(", ")", "[", "]", ",", "^", "#", "°", "\0", "é",
            ]);
            t.insert(rng.below(n + 1), junk.to_string());
        }
        11 => {
            if let Some(i) = word(&t, rng) {
                t[i] = t[i].repeat(2 + rng.below(chain));
            }
        }
        12 => {
            if let (Some(i), Some(j)) = (word(&t, rng), word(&t, rng)) {
                t[i] = t[j].clone();
            }
        }
        _ => {
            let l = lines[rng.below(lines.len())];
            return format!("{text}{}", l.repeat(2 + rng.below(200)));
        }
    }
    t.concat()
}

#[test]
fn mutations_of_every_model_never_crash_hang_or_misplace_an_error() {
    let per_model: usize = std::env::var("MBODY_MUTATIONS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(30);
    let seed: u64 = std::env::var("MBODY_MUTATION_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(9);
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../models");
    let mut models: Vec<_> = std::fs::read_dir(dir)
        .expect("the models directory")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "mbd"))
        .collect();
    models.sort();
    assert!(models.len() >= 5, "{models:?}");
    let mut rng = Rng(seed);
    let mut inputs = Vec::new();
    for m in &models {
        let text = std::fs::read_to_string(m).expect("a model");
        inputs.push(text.clone());
        for _ in 0..per_model {
            let mut t = mutate(&text, &mut rng);
            // Some mutations are stacked.
            while rng.below(3) == 0 {
                t = mutate(&t, &mut rng);
            }
            inputs.push(t);
        }
    }
    let results = run(&inputs);
    let mut failures = Vec::new();
    for (i, ((o, took), text)) in results.iter().zip(&inputs).enumerate() {
        let lines = text.split('\n').count();
        let located = |(_, l, c): &(String, usize, usize)| {
            let line = text.split('\n').nth(l.saturating_sub(1)).unwrap_or("");
            *l >= 1 && *l <= lines && *c >= 1 && *c <= line.chars().count() + 1
        };
        let ok = match o {
            Outcome::Compiled => true,
            Outcome::Errors(es) => !es.is_empty() && es.iter().all(located),
            _ => false,
        };
        if !ok || *took >= DEADLINE {
            failures.push(format!(
                "input {i} ({took:?}): {o:?}\n{}",
                text.chars().take(400).collect::<String>()
            ));
        }
    }
    // The unmutated models compile.
    for k in 0..models.len() {
        assert_eq!(
            results[k * (per_model + 1)].0,
            Outcome::Compiled,
            "{:?}",
            models[k]
        );
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}
