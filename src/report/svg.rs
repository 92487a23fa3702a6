//! A minimal SVG document writer and its PNG rasterization.
//!
//! [`Svg`] collects elements (lines, polylines, circles, rectangles, text) in user units with the
//! y axis pointing down, as SVG has it; callers map their own coordinates first. Every string is
//! XML-escaped. [`Svg::finish`] gives the document, which the HTML report inlines as it is.
//!
//! [`svg_to_png`] rasterizes a document with resvg. Text is shaped with the one font that is
//! compiled into the library (Ubuntu Light from `epaint_default_fonts`), registered as the
//! `sans-serif` family, so PNGs are the same on every machine, with or without system fonts.

use std::fmt::Write as _;
use std::sync::OnceLock;

use super::ReportError;

/// The font family name that [`Svg`] writes on text elements.
pub const FONT_FAMILY: &str = "sans-serif";

/// Escapes `&`, `<`, `>`, `"` and `'` for XML text and attributes.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// Horizontal anchoring of a text element.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Anchor {
    /// The text starts at the point.
    Start,
    /// The text is centred on the point.
    Middle,
    /// The text ends at the point.
    End,
}

impl Anchor {
    fn as_str(self) -> &'static str {
        match self {
            Anchor::Start => "start",
            Anchor::Middle => "middle",
            Anchor::End => "end",
        }
    }
}

/// Stroke and fill of a shape.
#[derive(Debug, Clone, PartialEq)]
pub struct Style {
    /// Stroke colour (any SVG colour), or `none`.
    pub stroke: String,
    /// Stroke width in user units.
    pub width: f64,
    /// Fill colour, or `none`.
    pub fill: String,
    /// Opacity of the fill, 0 to 1.
    pub fill_opacity: f64,
    /// Dash pattern such as `6 3`, or empty for a solid line.
    pub dash: String,
}

impl Style {
    /// A solid stroke of `colour` and `width`, no fill.
    pub fn stroke(colour: &str, width: f64) -> Self {
        Style {
            stroke: colour.to_string(),
            width,
            fill: "none".to_string(),
            fill_opacity: 1.0,
            dash: String::new(),
        }
    }

    /// A fill of `colour` with `opacity`, no stroke.
    pub fn fill(colour: &str, opacity: f64) -> Self {
        Style {
            stroke: "none".to_string(),
            width: 0.0,
            fill: colour.to_string(),
            fill_opacity: opacity,
            dash: String::new(),
        }
    }

    /// This style with the dash pattern `dash`.
    pub fn dashed(mut self, dash: &str) -> Self {
        self.dash = dash.to_string();
        self
    }

    fn attributes(&self) -> String {
        let mut s = format!(
            r#"stroke="{}" stroke-width="{}" fill="{}""#,
            escape(&self.stroke),
            num(self.width),
            escape(&self.fill)
        );
        if self.fill_opacity < 1.0 {
            let _ = write!(s, r#" fill-opacity="{}""#, num(self.fill_opacity));
        }
        if !self.dash.is_empty() {
            let _ = write!(s, r#" stroke-dasharray="{}""#, escape(&self.dash));
        }
        s
    }
}

/// A number as SVG wants it: finite, short. Non-finite values become 0 so the document stays
/// valid; callers drop non-finite data before drawing.
fn num(x: f64) -> String {
    if !x.is_finite() {
        return "0".to_string();
    }
    let s = format!("{x:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" || s.is_empty() {
        "0".to_string()
    } else {
        s.to_string()
    }
}

/// An SVG document under construction.
#[derive(Debug, Clone, PartialEq)]
pub struct Svg {
    width: f64,
    height: f64,
    body: String,
}

impl Svg {
    /// An empty white document of `width x height` user units (pixels in the PNG).
    pub fn new(width: f64, height: f64) -> Self {
        let mut svg = Svg {
            width,
            height,
            body: String::new(),
        };
        svg.rect(0.0, 0.0, width, height, &Style::fill("white", 1.0));
        svg
    }

    /// Width in user units.
    pub fn width(&self) -> f64 {
        self.width
    }

    /// Height in user units.
    pub fn height(&self) -> f64 {
        self.height
    }

    /// A straight segment.
    pub fn line(&mut self, x1: f64, y1: f64, x2: f64, y2: f64, style: &Style) {
        let _ = writeln!(
            self.body,
            r#"<line x1="{}" y1="{}" x2="{}" y2="{}" {} stroke-linecap="round"/>"#,
            num(x1),
            num(y1),
            num(x2),
            num(y2),
            style.attributes()
        );
    }

    /// A polyline through `points`; points with a non-finite coordinate split it.
    pub fn polyline(&mut self, points: &[(f64, f64)], style: &Style) {
        for run in points.split(|(x, y)| !(x.is_finite() && y.is_finite())) {
            if run.len() < 2 {
                continue;
            }
            let pts: Vec<String> = run
                .iter()
                .map(|(x, y)| format!("{},{}", num(*x), num(*y)))
                .collect();
            let _ = writeln!(
                self.body,
                r#"<polyline points="{}" {} stroke-linejoin="round" stroke-linecap="round"/>"#,
                pts.join(" "),
                style.attributes()
            );
        }
    }

    /// A circle.
    pub fn circle(&mut self, cx: f64, cy: f64, r: f64, style: &Style) {
        let _ = writeln!(
            self.body,
            r#"<circle cx="{}" cy="{}" r="{}" {}/>"#,
            num(cx),
            num(cy),
            num(r.abs()),
            style.attributes()
        );
    }

    /// An axis-aligned rectangle from its top-left corner.
    pub fn rect(&mut self, x: f64, y: f64, w: f64, h: f64, style: &Style) {
        let _ = writeln!(
            self.body,
            r#"<rect x="{}" y="{}" width="{}" height="{}" {}/>"#,
            num(x),
            num(y),
            num(w.abs()),
            num(h.abs()),
            style.attributes()
        );
    }

    /// A text label with its baseline at `y`.
    pub fn text(&mut self, x: f64, y: f64, size: f64, anchor: Anchor, colour: &str, text: &str) {
        let _ = writeln!(
            self.body,
            r#"<text x="{}" y="{}" font-family="{FONT_FAMILY}" font-size="{}" text-anchor="{}" fill="{}">{}</text>"#,
            num(x),
            num(y),
            num(size),
            anchor.as_str(),
            escape(colour),
            escape(text)
        );
    }

    /// A text label rotated by −90° about its anchor point (a vertical axis label).
    pub fn vertical_text(&mut self, x: f64, y: f64, size: f64, colour: &str, text: &str) {
        let _ = writeln!(
            self.body,
            r#"<text x="0" y="0" transform="translate({} {}) rotate(-90)" font-family="{FONT_FAMILY}" font-size="{}" text-anchor="middle" fill="{}">{}</text>"#,
            num(x),
            num(y),
            num(size),
            escape(colour),
            escape(text)
        );
    }

    /// Opens a group (`<g>`) whose `data-NAME="VALUE"` attributes say what the elements up to
    /// [`Svg::end_group`] show (a plotted case and its value), for readers of the document.
    /// Characters of a name other than ASCII letters, digits and `-` become `-`.
    pub fn group(&mut self, data: &[(&str, String)]) {
        self.body.push_str("<g");
        for (name, value) in data {
            let name: String = name
                .chars()
                .map(|c| {
                    if c.is_ascii_alphanumeric() || c == '-' {
                        c
                    } else {
                        '-'
                    }
                })
                .collect();
            let _ = write!(self.body, r#" data-{name}="{}""#, escape(value));
        }
        self.body.push_str(">\n");
    }

    /// Closes the group that [`Svg::group`] opened.
    pub fn end_group(&mut self) {
        self.body.push_str("</g>\n");
    }

    /// The finished document.
    pub fn finish(&self) -> String {
        format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\">\n{}</svg>\n",
            self.body,
            w = num(self.width),
            h = num(self.height)
        )
    }
}

/// The parse options with the embedded font as the only font, built once.
fn options() -> &'static resvg::usvg::Options<'static> {
    static OPTIONS: OnceLock<resvg::usvg::Options<'static>> = OnceLock::new();
    OPTIONS.get_or_init(|| {
        let mut opt = resvg::usvg::Options::default();
        let db = opt.fontdb_mut();
        db.load_font_data(epaint_default_fonts::UBUNTU_LIGHT.to_vec());
        let family = db
            .faces()
            .next()
            .and_then(|f| f.families.first().map(|(name, _)| name.clone()));
        if let Some(family) = family {
            db.set_sans_serif_family(family.clone());
            opt.font_family = family;
        }
        opt
    })
}

/// Rasterizes an SVG document to PNG bytes at its own size (one pixel per user unit) times
/// `scale`.
pub fn svg_to_png(svg: &str, scale: f32) -> Result<Vec<u8>, ReportError> {
    if !(scale.is_finite() && scale > 0.0) {
        return Err(ReportError::Render(format!(
            "the PNG scale must be positive and finite, got {scale}"
        )));
    }
    let tree = resvg::usvg::Tree::from_str(svg, options())
        .map_err(|e| ReportError::Render(format!("the SVG could not be parsed: {e}")))?;
    let size = tree.size();
    let w = (size.width() * scale).ceil() as u32;
    let h = (size.height() * scale).ceil() as u32;
    let mut pixmap = resvg::tiny_skia::Pixmap::new(w, h).ok_or_else(|| {
        ReportError::Render(format!("a {w} x {h} pixel image cannot be allocated"))
    })?;
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::from_scale(scale, scale),
        &mut pixmap.as_mut(),
    );
    pixmap
        .encode_png()
        .map_err(|e| ReportError::Render(format!("PNG encoding failed: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_and_renders_text() {
        let mut svg = Svg::new(120.0, 40.0);
        svg.text(10.0, 25.0, 14.0, Anchor::Start, "black", "ω < 2π & ζ");
        let doc = svg.finish();
        assert!(doc.contains("ω &lt; 2π &amp; ζ"));
        let png = svg_to_png(&doc, 1.0).expect("png");
        assert_eq!(&png[1..4], b"PNG");
    }

    #[test]
    fn bad_scale_is_an_error() {
        assert!(svg_to_png(&Svg::new(10.0, 10.0).finish(), 0.0).is_err());
        assert!(svg_to_png("<svg", 1.0).is_err());
    }
}
