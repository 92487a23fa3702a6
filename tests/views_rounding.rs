//! One rounding rule for every number shown: the page's `significant(x, digits)` (page.js), run
//! in headless Chromium, and Rust's `report::sig` give the same text for several hundred values
//! and digit counts: exact binary ties at the rounded digit (`m / 2ⁿ`, whose decimal expansion
//! ends in 5, rounded to one digit fewer than it has), values next to a carry into the next
//! power of ten, the notation boundaries 1e-3 and 1e6, subnormals, the largest double, and
//! pseudo-random values over 40 decades. Both round the double's exact decimal expansion with
//! ties away from zero; each exact tie is also checked to round away from zero in Rust's text.
//!
//! Chromium missing is a failure with a message that says how to install it, never a skip.

#[allow(dead_code)]
mod browser;
#[allow(dead_code)]
mod serve_support;
mod zoo_support;

use std::path::PathBuf;
use std::time::Duration;

use browser::Browser;
use mbody::core::Model;
use mbody::report::sig;
use mbody::serve::ServeOptions;
use mbody::study::StudyOptions;
use mbody_compiler::EvaluatedModel;

/// A double's exact decimal digits (no leading zeros, no trailing zeros) and the exponent of
/// its leading digit, from Rust's exact formatting.
fn exact(x: f64) -> (String, i32) {
    let text = format!("{:.780e}", x.abs());
    let (m, e) = text.split_once('e').unwrap();
    let digits: String = m.chars().filter(char::is_ascii_digit).collect();
    (digits.trim_end_matches('0').to_string(), e.parse().unwrap())
}

/// A value and a digit count.
type Case = (f64, usize);

/// `(value, digits)` cases, and which of them are exact ties.
fn cases() -> (Vec<Case>, Vec<Case>) {
    let mut cases = Vec::new();
    let mut ties = Vec::new();
    // Exact ties: m / 2^n for odd m has a decimal expansion ending in 5.
    for n in 1..=12 {
        for m in [
            1u64, 3, 5, 7, 11, 13, 25, 99, 125, 199, 999, 1001, 4095, 123_457,
        ] {
            let x = m as f64 / 2f64.powi(n);
            let (digits, _) = exact(x);
            if digits.len() >= 2 && digits.len() <= 17 {
                for v in [x, -x] {
                    ties.push((v, digits.len() - 1));
                    cases.push((v, digits.len() - 1));
                }
            }
        }
    }
    for &x in &[
        0.125,
        2.5,
        0.5,
        1.5,
        999_999.5,
        99_999.5,
        9.5,
        0.0625,
        1234.5,
        0.000_976_562_5,
    ] {
        for d in 1..=8 {
            cases.push((x, d));
        }
    }
    // Carries, notation boundaries, extremes.
    for &x in &[
        9.9995,
        0.0995,
        0.95,
        0.96,
        0.001,
        0.000_999_96,
        0.000_999_4,
        999_999.0,
        999_999.4,
        123_456.7,
        1e6,
        1e21,
        1e-12,
        5e-324,
        2.225_073_858_507_201e-308,
        f64::MAX,
        0.1,
        0.2 + 0.1,
        1.0 / 3.0,
        2.0f64.sqrt(),
        std::f64::consts::PI,
    ] {
        for d in [1, 2, 3, 4, 6, 10, 17] {
            cases.push((x, d));
            cases.push((-x, d));
        }
    }
    // Pseudo-random values over 40 decades (xorshift64*).
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    for k in 0..200 {
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        let u = (state.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64;
        let x = 10f64.powf(40.0 * u - 20.0) * if k % 2 == 0 { 1.0 } else { -1.0 };
        cases.push((x, 1 + k % 9));
    }
    (cases, ties)
}

#[test]
fn rust_and_the_page_round_alike() {
    let (cases, ties) = cases();
    assert!(cases.len() >= 300, "{} cases", cases.len());
    assert!(ties.len() >= 100, "{} ties", ties.len());
    // Each exact tie rounds away from zero: the shown magnitude is above the value's.
    for &(x, d) in &ties {
        let shown: f64 = sig(x, d).parse().unwrap();
        assert!(
            shown.abs() > x.abs(),
            "{x:e} to {d} digits: `{}`, not away from zero",
            sig(x, d)
        );
    }

    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/pendulum.mbd"),
    )
    .unwrap();
    let model: &'static EvaluatedModel =
        Box::leak(Box::new(EvaluatedModel::compile(&text).unwrap()));
    assert!(!model.info().coordinates.is_empty());
    let server = serve_support::start(model, ServeOptions::new(StudyOptions::default()), None);
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("views_rounding");
    let mut b = Browser::start(&dir, 800, 600);
    b.open(&format!("http://{}/", server.addr));
    b.wait_for(
        "Number(document.body.dataset.computed || 0) > 0",
        "the first computation",
        Duration::from_secs(60),
    );
    // `{:e}` of a double is its shortest text that reads back exactly, in JavaScript too.
    let calls: Vec<String> = cases
        .iter()
        .map(|(x, d)| format!("significant({x:e}, {d})"))
        .collect();
    let got = b.eval(&format!("[{}]", calls.join(", ")));
    let got = got.as_array().expect("the page's texts");
    assert_eq!(got.len(), cases.len());
    let wrong: Vec<String> = cases
        .iter()
        .zip(got)
        .filter(|((x, d), page)| page.as_str() != Some(sig(*x, *d).as_str()))
        .map(|((x, d), page)| format!("{x:e} to {d}: page {page}, Rust \"{}\"", sig(*x, *d)))
        .collect();
    assert!(
        wrong.is_empty(),
        "{} of {} differ:\n{}",
        wrong.len(),
        cases.len(),
        wrong.join("\n")
    );
    let errors = b.take_console_errors();
    assert!(errors.is_empty(), "console errors: {errors:?}");
    server.stop();
}
