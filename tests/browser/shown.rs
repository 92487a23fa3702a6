//! Numbers as the page shows them: a cell's text read back as a value with the rounding of its
//! digits, and compared with a reference to within that rounding.
//!
//! A cell shows `d₁d₂…dₖ` significant digits in fixed (`-1234.6`, `0.00100`) or exponent
//! (`1.00e-12`) notation; its last digit has the place `10^p`, so the value it stands for is
//! within `½·10^p` of the shown one (the half unit of the last place). A reference known to a
//! rounding of its own (a spec table's six digits) adds its half unit. Leading zeros are not
//! significant; every other digit is, trailing zeros included.

/// A number read from the page's text.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shown {
    /// The value of the text.
    pub value: f64,
    /// Half a unit of its last digit's place.
    pub half_unit: f64,
    /// Its significant digits (0 for a zero).
    pub digits: usize,
}

/// Parses a cell's text, or says why it is not a number in the page's notation.
pub fn parse(text: &str) -> Result<Shown, String> {
    let t = text.trim();
    let (mantissa, exponent) = match t.split_once('e') {
        Some((m, e)) => (
            m,
            e.parse::<i32>()
                .map_err(|_| format!("`{t}`: the exponent is not an integer"))?,
        ),
        None => (t, 0),
    };
    let unsigned = mantissa.strip_prefix('-').unwrap_or(mantissa);
    if unsigned.is_empty() || !unsigned.chars().all(|c| c.is_ascii_digit() || c == '.') {
        return Err(format!("`{t}` is not a number in the page's notation"));
    }
    let decimals = unsigned.split_once('.').map_or(0, |(_, d)| d.len()) as i32;
    let all: String = unsigned.chars().filter(char::is_ascii_digit).collect();
    let digits = all.trim_start_matches('0').len();
    let value: f64 = t
        .parse()
        .map_err(|_| format!("`{t}` does not parse as a number"))?;
    Ok(Shown {
        value,
        half_unit: 0.5 * 10f64.powi(exponent - decimals),
        digits,
    })
}

/// Asserts that the cell `text` shows at least `min_digits` significant digits (or an exact
/// zero when `reference` is zero) and stands for `reference` to within its rounding plus
/// `reference_half_unit` (the rounding of the reference itself; 0 for a computed value) and a
/// relative 1e-12 for the reference's own floating-point error.
#[track_caller]
pub fn assert_shows(
    what: &str,
    text: &str,
    reference: f64,
    reference_half_unit: f64,
    min_digits: usize,
) {
    let shown = parse(text).unwrap_or_else(|e| panic!("{what}: {e}"));
    assert!(
        shown.digits >= min_digits || (shown.value == 0.0 && reference == 0.0),
        "{what}: `{text}` shows {} significant digits, at least {min_digits} expected",
        shown.digits
    );
    let tolerance = shown.half_unit + reference_half_unit + 1e-12 * reference.abs();
    assert!(
        (shown.value - reference).abs() <= tolerance,
        "{what}: the page shows `{text}`, the reference is {reference:e} (off by {:e}, the \
         rounding allows {tolerance:e})",
        (shown.value - reference).abs()
    );
}

#[test]
fn shown_numbers_parse_with_their_rounding() {
    let s = parse("-1234.6").expect("fixed");
    assert_eq!((s.value, s.digits), (-1234.6, 5));
    assert!((s.half_unit - 0.05).abs() < 1e-15);
    let s = parse("0.00100").expect("leading zeros");
    assert_eq!((s.value, s.digits), (0.001, 3));
    assert!((s.half_unit - 5e-6).abs() < 1e-20);
    let s = parse("1.00e-12").expect("exponent");
    assert_eq!((s.value, s.digits), (1e-12, 3));
    assert!((s.half_unit - 5e-15).abs() < 1e-28);
    let s = parse("123457").expect("integer");
    assert_eq!((s.digits, s.half_unit), (6, 0.5));
    assert_eq!(parse("0").expect("zero").digits, 0);
    for bad in ["", "-", "1,5", "NaN", "inf", "1e", "2 Hz"] {
        assert!(parse(bad).is_err(), "`{bad}` is not a shown number");
    }
}
