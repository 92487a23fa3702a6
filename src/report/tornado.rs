//! Tornado charts: how much each parameter moves one result across its range, largest first.
//!
//! A [`Tornado`] has one horizontal [`Bar`] per parameter, drawn from `low` to `high` about a
//! vertical line at zero: the change of the result when the parameter goes from its value to
//! the bottom and to the top of its range. The bars come in the order given (the caller ranks
//! them, longest first, so the chart narrows downwards like a tornado); the part of a bar
//! towards the top of the range is dark, the part towards the bottom light, and a bar whose
//! range is assumed rather than declared is drawn hatched (dashed outline, paler fill). The
//! horizontal axis is symmetric about zero with "nice" ticks
//! ([`nice_ticks`](super::plot::nice_ticks)).

use super::ReportError;
use super::plot::{nice_ticks, tick_label};
use super::svg::{Anchor, Style, Svg};

/// One parameter's bar.
#[derive(Debug, Clone, PartialEq)]
pub struct Bar {
    /// The parameter's label (its name, with its range).
    pub label: String,
    /// The change of the result at the bottom of the range.
    pub low: f64,
    /// The change of the result at the top of the range.
    pub high: f64,
    /// `true` when the range is assumed, not declared by the model.
    pub assumed: bool,
}

/// A tornado chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Tornado {
    /// The title, above the bars.
    pub title: String,
    /// The label of the horizontal axis (the result's change, with its unit).
    pub axis: String,
    /// The bars, top to bottom.
    pub bars: Vec<Bar>,
}

/// Height of one bar's row (px).
const ROW: f64 = 22.0;
/// Colour of the part of a bar towards the top of the range.
const HIGH: &str = "#1f3b73";
/// Colour of the part of a bar towards the bottom of the range.
const LOW: &str = "#8fb3e8";

impl Tornado {
    /// The chart as SVG, `width` px wide and as tall as its bars need. Non-finite bar ends and
    /// a chart without bars are [`ReportError::Data`].
    pub fn to_svg(&self, width: f64) -> Result<Svg, ReportError> {
        if self.bars.is_empty() {
            return Err(ReportError::Data(format!(
                "the tornado chart `{}` has no bars",
                self.title
            )));
        }
        if let Some(b) = self
            .bars
            .iter()
            .find(|b| !(b.low.is_finite() && b.high.is_finite()))
        {
            return Err(ReportError::Data(format!(
                "the bar of `{}` in `{}` is not finite ({} to {})",
                b.label, self.title, b.low, b.high
            )));
        }
        let extent = self
            .bars
            .iter()
            .map(|b| b.low.abs().max(b.high.abs()))
            .fold(0.0, f64::max);
        let extent = if extent > 0.0 { extent * 1.05 } else { 1.0 };
        let (left, right, top) = (width * 0.34, 16.0, 48.0);
        let height = top + ROW * self.bars.len() as f64 + 64.0;
        let mut svg = Svg::new(width, height);
        let plot_w = width - left - right;
        let x_of = |v: f64| left + plot_w * (v + extent) / (2.0 * extent);
        let bottom = top + ROW * self.bars.len() as f64;
        svg.text(14.0, 22.0, 14.0, Anchor::Start, "#222", &self.title);
        let ticks = nice_ticks(-extent, extent, 6);
        let step = if ticks.len() > 1 {
            ticks[1] - ticks[0]
        } else {
            extent
        };
        for &t in &ticks {
            let x = x_of(t);
            svg.line(x, top - 4.0, x, bottom, &Style::stroke("#e4e4e4", 1.0));
            svg.text(
                x,
                bottom + 16.0,
                11.0,
                Anchor::Middle,
                "#444",
                &tick_label(t, step),
            );
        }
        svg.line(
            x_of(0.0),
            top - 6.0,
            x_of(0.0),
            bottom,
            &Style::stroke("#444", 1.2),
        );
        svg.text(
            left + plot_w / 2.0,
            bottom + 34.0,
            12.0,
            Anchor::Middle,
            "#222",
            &self.axis,
        );
        for (i, b) in self.bars.iter().enumerate() {
            let y = top + ROW * i as f64;
            svg.text(
                left - 8.0,
                y + ROW * 0.68,
                11.0,
                Anchor::End,
                "#222",
                &b.label,
            );
            let opacity = if b.assumed { 0.5 } else { 1.0 };
            for (v, colour) in [(b.low, LOW), (b.high, HIGH)] {
                let (a, z) = (x_of(0.0), x_of(v));
                let mut style = Style::fill(colour, opacity);
                if b.assumed {
                    style.stroke = colour.to_string();
                    style.width = 1.0;
                    style = style.dashed("3 2");
                }
                svg.rect(a.min(z), y + 4.0, (z - a).abs(), ROW - 8.0, &style);
            }
        }
        let ly = height - 12.0;
        svg.rect(14.0, ly - 9.0, 12.0, 10.0, &Style::fill(HIGH, 1.0));
        svg.text(
            30.0,
            ly,
            11.0,
            Anchor::Start,
            "#222",
            "parameter at the top of its range",
        );
        svg.rect(230.0, ly - 9.0, 12.0, 10.0, &Style::fill(LOW, 1.0));
        svg.text(246.0, ly, 11.0, Anchor::Start, "#222", "at the bottom");
        if self.bars.iter().any(|b| b.assumed) {
            let style = Style {
                stroke: HIGH.to_string(),
                width: 1.0,
                ..Style::fill(HIGH, 0.5)
            }
            .dashed("3 2");
            svg.rect(340.0, ly - 9.0, 12.0, 10.0, &style);
            svg.text(356.0, ly, 11.0, Anchor::Start, "#222", "range assumed");
        }
        Ok(svg)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bars_are_drawn_from_zero_to_their_ends() {
        let chart = Tornado {
            title: "mode 1".into(),
            axis: "change of f (Hz)".into(),
            bars: vec![
                Bar {
                    label: "k".into(),
                    low: -2.0,
                    high: 1.0,
                    assumed: false,
                },
                Bar {
                    label: "m".into(),
                    low: 0.5,
                    high: -0.5,
                    assumed: true,
                },
            ],
        };
        let svg = chart.to_svg(600.0).expect("svg").finish();
        // Four bar rectangles, the background and three legend boxes.
        assert_eq!(svg.matches("<rect").count(), 1 + 4 + 3);
        assert!(svg.contains(">k</text>") && svg.contains(">range assumed</text>"));
        // Zero is in the middle of the plot area: left 204, width 380, extent 2.1.
        assert!(svg.contains(r#"x1="394" y1="42" x2="394""#), "{svg}");
        let empty = Tornado {
            bars: Vec::new(),
            ..chart.clone()
        };
        assert!(empty.to_svg(600.0).is_err());
        let mut bad = chart;
        bad.bars[0].high = f64::NAN;
        assert!(bad.to_svg(600.0).is_err());
    }
}
