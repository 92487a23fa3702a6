//! Time-history plots: several series against time, with event markers and shaded intervals.
//!
//! A [`TimePlot`] holds [`Series`] (time and value vectors), vertical [`Marker`] lines (the
//! rear wheel reaching a step, say) and shaded [`Interval`]s (a tire off the ground). Axes get
//! "nice" ticks (1, 2 or 5 times a power of ten); non-finite samples break a line instead of
//! being drawn. With [`TimePlot::log_x`] the horizontal axis is logarithmic (a spectrum against
//! frequency, say): ticks at 1, 2 and 5 times the powers of ten, samples at `x ≤ 0` left out. [`TimePlot::to_svg`] gives an [`Svg`] that [`svg_to_png`](super::svg_to_png)
//! rasterizes.

use super::ReportError;
use super::svg::{Anchor, Style, Svg};

/// The colours given to series without one, in order.
pub const PALETTE: [&str; 8] = [
    "#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf",
];

/// One curve.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Legend text.
    pub name: String,
    /// Sample times.
    pub t: Vec<f64>,
    /// Sample values, as many as `t`.
    pub y: Vec<f64>,
    /// Colour; `None` takes the next one of [`PALETTE`].
    pub colour: Option<String>,
    /// Dashed instead of solid.
    pub dashed: bool,
}

/// A vertical line at one time.
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    /// Its time.
    pub t: f64,
    /// Its label, written at the top.
    pub label: String,
}

/// A shaded time interval.
#[derive(Debug, Clone, PartialEq)]
pub struct Interval {
    /// Start time.
    pub start: f64,
    /// End time.
    pub end: f64,
    /// Label (the legend shows each distinct label once).
    pub label: String,
    /// Fill colour.
    pub colour: String,
}

/// A plot of series against time.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TimePlot {
    /// Title above the plot.
    pub title: String,
    /// Horizontal axis label.
    pub x_label: String,
    /// Vertical axis label.
    pub y_label: String,
    /// The curves.
    pub series: Vec<Series>,
    /// Vertical event lines.
    pub markers: Vec<Marker>,
    /// Shaded intervals.
    pub intervals: Vec<Interval>,
    /// A logarithmic horizontal axis (samples at `x ≤ 0` are not drawn).
    pub log_x: bool,
}

/// Ticks at 1, 2 or 5 times a power of ten covering `[lo, hi]`, about `target` of them.
pub fn nice_ticks(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo || target == 0 {
        return vec![lo];
    }
    let raw = (hi - lo) / target as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|f| f * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// The points of a polyline in screen coordinates, reduced to at most four per pixel column
/// (the first, lowest, highest and last, in their order): what a line of a dense time history
/// looks like at that width, with its peaks kept. Non-finite points (line breaks) stay.
pub fn decimate(pts: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(pts.len().min(4096));
    let mut i = 0;
    while i < pts.len() {
        let (x, _) = pts[i];
        if !x.is_finite() {
            out.push(pts[i]);
            i += 1;
            continue;
        }
        let column = x.floor();
        let mut j = i;
        let (mut lo, mut hi) = (i, i);
        while j < pts.len() && pts[j].0.is_finite() && pts[j].0.floor() == column {
            if pts[j].1 < pts[lo].1 {
                lo = j;
            }
            if pts[j].1 > pts[hi].1 {
                hi = j;
            }
            j += 1;
        }
        let mut keep = [i, lo, hi, j - 1];
        keep.sort_unstable();
        let mut last = usize::MAX;
        for k in keep {
            if k != last {
                out.push(pts[k]);
                last = k;
            }
        }
        i = j;
    }
    out
}

/// Ticks of a logarithmic axis over `[lo, hi]` (`0 < lo < hi`): 1, 2 and 5 times the powers of
/// ten, or only the powers of ten when the range spans more than three decades.
pub fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    if !(lo > 0.0 && hi > lo && hi.is_finite()) {
        return vec![lo];
    }
    let (first, last) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    let factors: &[f64] = if last - first > 3 {
        &[1.0]
    } else {
        &[1.0, 2.0, 5.0]
    };
    let mut out = Vec::new();
    for e in first..=last {
        for f in factors {
            let v = f * 10f64.powi(e);
            if v >= lo * (1.0 - 1e-12) && v <= hi * (1.0 + 1e-12) {
                out.push(v);
            }
        }
    }
    out
}

/// A tick label: short, no `-0`.
pub(crate) fn tick_label(v: f64, step: f64) -> String {
    let decimals = if step >= 1.0 {
        0
    } else {
        (-step.log10().floor()) as usize
    };
    let v = if v.abs() < step * 1e-9 { 0.0 } else { v };
    if v != 0.0 && (v.abs() >= 1e5 || v.abs() < 1e-3) {
        format!("{v:.1e}")
    } else {
        format!("{v:.decimals$}")
    }
}

impl TimePlot {
    /// The data range `(t_min, t_max, y_min, y_max)` over every finite sample, with a margin.
    fn ranges(&self) -> Result<(f64, f64, f64, f64), ReportError> {
        let mut t = (f64::INFINITY, f64::NEG_INFINITY);
        let mut y = (f64::INFINITY, f64::NEG_INFINITY);
        for s in &self.series {
            if s.t.len() != s.y.len() {
                return Err(ReportError::Data(format!(
                    "series `{}` has {} times but {} values",
                    s.name,
                    s.t.len(),
                    s.y.len()
                )));
            }
            for (&ti, &yi) in s.t.iter().zip(&s.y) {
                if ti.is_finite() && yi.is_finite() && (ti > 0.0 || !self.log_x) {
                    t = (t.0.min(ti), t.1.max(ti));
                    y = (y.0.min(yi), y.1.max(yi));
                }
            }
        }
        if !t.0.is_finite() {
            return Err(ReportError::Data(format!(
                "plot `{}` has no finite sample to draw",
                self.title
            )));
        }
        if t.1 <= t.0 {
            t.1 = if self.log_x { 10.0 * t.0 } else { t.0 + 1.0 };
        }
        if y.1 - y.0 <= 1e-12 * y.0.abs().max(y.1.abs()).max(1e-300) {
            let pad = if y.0 == 0.0 { 1.0 } else { 0.1 * y.0.abs() };
            y = (y.0 - pad, y.1 + pad);
        }
        let pad = 0.05 * (y.1 - y.0);
        Ok((t.0, t.1, y.0 - pad, y.1 + pad))
    }

    /// Draws the plot in a `width x height` document.
    pub fn to_svg(&self, width: f64, height: f64) -> Result<Svg, ReportError> {
        let (t0, t1, y0, y1) = self.ranges()?;
        let (left, right, top, bottom) = (70.0, 20.0, 36.0, 48.0);
        let pw = (width - left - right).max(10.0);
        let ph = (height - top - bottom).max(10.0);
        // The horizontal position: linear in t, or in log t on a logarithmic axis.
        let axis = |t: f64| if self.log_x { t.ln() } else { t };
        let (a0, a1) = (axis(t0), axis(t1));
        let sx = |t: f64| left + (axis(t) - a0) / (a1 - a0) * pw;
        let sy = |y: f64| top + (y1 - y) / (y1 - y0) * ph;
        let mut svg = Svg::new(width, height);
        svg.text(
            width / 2.0,
            22.0,
            15.0,
            Anchor::Middle,
            "black",
            &self.title,
        );
        for iv in &self.intervals {
            let a = iv.start.max(t0);
            let b = iv.end.min(t1);
            if b > a {
                svg.rect(
                    sx(a),
                    top,
                    sx(b) - sx(a),
                    ph,
                    &Style::fill(&iv.colour, 0.25),
                );
            }
        }
        let grid = Style::stroke("#dddddd", 1.0);
        let xt = if self.log_x {
            log_ticks(t0, t1)
        } else {
            nice_ticks(t0, t1, 8)
        };
        let xstep = if xt.len() > 1 { xt[1] - xt[0] } else { 1.0 };
        for &t in &xt {
            svg.line(sx(t), top, sx(t), top + ph, &grid);
            // On a logarithmic axis each label gets the decimals of its own power of ten.
            let step = if self.log_x {
                10f64.powf(t.log10().floor())
            } else {
                xstep
            };
            let label = tick_label(t, step);
            svg.text(sx(t), top + ph + 16.0, 11.0, Anchor::Middle, "#333", &label);
        }
        let yt = nice_ticks(y0, y1, 6);
        let ystep = if yt.len() > 1 { yt[1] - yt[0] } else { 1.0 };
        for &y in &yt {
            svg.line(left, sy(y), left + pw, sy(y), &grid);
            let label = tick_label(y, ystep);
            svg.text(left - 6.0, sy(y) + 4.0, 11.0, Anchor::End, "#333", &label);
        }
        svg.rect(left, top, pw, ph, &Style::stroke("#444", 1.0));
        let x_label_y = top + ph + 38.0;
        svg.text(
            left + pw / 2.0,
            x_label_y,
            12.0,
            Anchor::Middle,
            "black",
            &self.x_label,
        );
        svg.vertical_text(16.0, top + ph / 2.0, 12.0, "black", &self.y_label);
        for m in &self.markers {
            if m.t >= t0 && m.t <= t1 {
                svg.line(
                    sx(m.t),
                    top,
                    sx(m.t),
                    top + ph,
                    &Style::stroke("#555", 1.0).dashed("5 4"),
                );
                svg.text(
                    sx(m.t) + 4.0,
                    top + 12.0,
                    11.0,
                    Anchor::Start,
                    "#555",
                    &m.label,
                );
            }
        }
        let mut legend: Vec<(String, Style)> = Vec::new();
        for (i, s) in self.series.iter().enumerate() {
            let colour = s
                .colour
                .clone()
                .unwrap_or_else(|| PALETTE[i % PALETTE.len()].to_string());
            let mut style = Style::stroke(&colour, 1.6);
            if s.dashed {
                style = style.dashed("6 3");
            }
            let pts: Vec<(f64, f64)> =
                s.t.iter()
                    .zip(&s.y)
                    .map(|(&t, &y)| {
                        if t.is_finite() && y.is_finite() && (t > 0.0 || !self.log_x) {
                            (sx(t), sy(y))
                        } else {
                            (f64::NAN, f64::NAN)
                        }
                    })
                    .collect();
            svg.polyline(&decimate(&pts), &style);
            legend.push((s.name.clone(), style));
        }
        let mut seen: Vec<&str> = Vec::new();
        for iv in &self.intervals {
            if !seen.contains(&iv.label.as_str()) {
                seen.push(&iv.label);
                legend.push((iv.label.clone(), Style::fill(&iv.colour, 0.25)));
            }
        }
        let lx = left + pw - 150.0;
        for (i, (name, style)) in legend.iter().enumerate() {
            let ly = top + 14.0 + 15.0 * i as f64;
            if style.stroke == "none" {
                svg.rect(lx, ly - 8.0, 22.0, 9.0, style);
            } else {
                svg.line(lx, ly - 4.0, lx + 22.0, ly - 4.0, style);
            }
            svg.text(lx + 28.0, ly, 11.0, Anchor::Start, "black", name);
        }
        Ok(svg)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimation_keeps_peaks_and_breaks() {
        let pts: Vec<(f64, f64)> = (0..1000)
            .map(|k| (k as f64 / 100.0, ((k * 7) % 13) as f64))
            .chain([(f64::NAN, f64::NAN), (10.5, 3.0)])
            .collect();
        let d = decimate(&pts);
        assert!(d.len() <= 4 * 11 + 2, "{}", d.len());
        let max = d
            .iter()
            .filter(|p| p.1.is_finite())
            .map(|p| p.1)
            .fold(0.0, f64::max);
        assert_eq!(max, 12.0);
        assert!(d.iter().any(|p| p.0.is_nan()));
        assert_eq!(d.last(), Some(&(10.5, 3.0)));
    }

    #[test]
    fn log_axis_has_decade_ticks() {
        assert_eq!(
            log_ticks(0.5, 80.0),
            vec![0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0]
        );
        assert_eq!(
            log_ticks(0.01, 1000.0),
            vec![0.01, 0.1, 1.0, 10.0, 100.0, 1000.0]
        );
        let f: Vec<f64> = (0..50).map(|i| 0.5 * 1.1f64.powi(i)).collect();
        let plot = TimePlot {
            title: "spectrum".into(),
            series: vec![Series {
                name: "s".into(),
                y: f.iter().map(|f| 1.0 / f).collect(),
                t: std::iter::once(0.0).chain(f[1..].iter().copied()).collect(),
                ..Series::default()
            }],
            log_x: true,
            ..TimePlot::default()
        };
        let svg = plot.to_svg(640.0, 360.0).expect("svg").finish();
        assert!(svg.contains("<polyline") && svg.contains(">10<") && svg.contains(">0.5<"));
    }

    #[test]
    fn ticks_are_nice() {
        assert_eq!(
            nice_ticks(0.0, 1.0, 5),
            vec![0.0, 0.2, 0.4, 0.6000000000000001, 0.8, 1.0]
        );
        assert_eq!(nice_ticks(-3.0, 7.0, 2), vec![0.0, 5.0]);
    }

    #[test]
    fn plots_series_markers_and_intervals() {
        let t: Vec<f64> = (0..200).map(|i| i as f64 * 0.01).collect();
        let plot = TimePlot {
            title: "test".into(),
            x_label: "t (s)".into(),
            y_label: "y (m)".into(),
            series: vec![Series {
                name: "sin".into(),
                y: t.iter().map(|t| (6.0 * t).sin()).collect(),
                t: t.clone(),
                ..Series::default()
            }],
            markers: vec![Marker {
                t: 0.5,
                label: "t0".into(),
            }],
            intervals: vec![Interval {
                start: 1.0,
                end: 1.2,
                label: "lift-off".into(),
                colour: "orange".into(),
            }],
            log_x: false,
        };
        let svg = plot.to_svg(640.0, 360.0).expect("svg").finish();
        assert!(svg.contains("<polyline") && svg.contains("lift-off") && svg.contains("t0"));
        let bad = TimePlot {
            series: vec![Series {
                name: "x".into(),
                t: vec![0.0],
                y: vec![],
                ..Series::default()
            }],
            ..TimePlot::default()
        };
        assert!(bad.to_svg(100.0, 100.0).is_err());
    }
}
