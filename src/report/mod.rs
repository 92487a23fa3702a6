//! Report building blocks usable with any model: pictures, plots, tables and an HTML page.
//!
//! * [`svg`]: a small SVG writer ([`Svg`]) and its PNG rasterization ([`svg_to_png`]) with a
//!   font compiled in, so PNGs need no system fonts;
//! * [`scene`]: the one interpreter of a model's drawing hints: its configurations' outlines,
//!   the viewport and the ground line, which every picture of the model (the report's and the
//!   page's) renders;
//! * [`drawing`]: configuration and mode-shape pictures (equilibrium in grey, deformed by a
//!   scaled mode in colour) rendered from a scene;
//! * [`plot`]: time-history plots with several series, event markers and shaded intervals;
//! * [`table`]: tables as aligned terminal text or HTML;
//! * [`tornado`]: tornado charts of the parameters that move a result most;
//! * [`sweep_plot`]: plots of a sweep's table (lines, heat maps, scatter panels) and their page;
//! * [`html`]: a self-contained HTML report (inline SVG and style sheet).
//!
//! [`write_figure`] writes one picture as `NAME.svg` and `NAME.png`; [`sig`] formats a number to
//! significant digits for tables.

use std::fmt;
use std::path::{Path, PathBuf};

pub mod drawing;
pub mod html;
pub mod plot;
pub mod scene;
pub mod svg;
pub mod sweep_plot;
pub mod table;
pub mod tornado;

pub use drawing::{Configuration, configuration, configuration_svg, mode_shape_svg};
pub use html::{Block, HtmlReport};
pub use plot::{Interval, Marker, Series, TimePlot};
pub use svg::{Svg, svg_to_png};
pub use sweep_plot::{
    Layout, ResultColumn, SweepCase, SweepFactor, SweepPage, SweepPlotError, SweepSampling,
    SweepTable,
};
pub use table::Table;
pub use tornado::{Bar, Tornado};

/// Why a report part could not be made.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ReportError {
    /// The data to draw is inconsistent or not finite.
    Data(String),
    /// Rasterizing failed.
    Render(String),
    /// A file could not be written.
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's message.
        message: String,
    },
}

impl fmt::Display for ReportError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ReportError::Data(m) => write!(f, "cannot draw: {m}"),
            ReportError::Render(m) => write!(f, "cannot render: {m}"),
            ReportError::Io { path, message } => {
                write!(f, "cannot write {}: {message}", path.display())
            }
        }
    }
}

impl std::error::Error for ReportError {}

/// `x` with `digits` significant digits, in plain notation for moderate magnitudes and in
/// scientific notation otherwise (`0.000123` → `1.23e-4`): the one rounding rule of every view,
/// [`mbody_core::display::significant`] (the exact decimal value rounded, ties away from zero, as
/// the page's script rounds). The magnitude is that of the rounded value, so a rounding that
/// carries into the next power of ten keeps the digit count (`9.9995` to three digits is
/// `10.0`).
pub fn sig(x: f64, digits: usize) -> String {
    mbody_core::display::significant(x, digits)
}

/// Writes `bytes` to `path`, creating its directory.
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), ReportError> {
    let io = |e: std::io::Error| ReportError::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(io)?;
    }
    std::fs::write(path, bytes).map_err(io)
}

/// Writes `svg` as `dir/name.svg` and, rasterized, `dir/name.png`; returns both paths.
pub fn write_figure(dir: &Path, name: &str, svg: &Svg) -> Result<(PathBuf, PathBuf), ReportError> {
    let doc = svg.finish();
    let svg_path = dir.join(format!("{name}.svg"));
    let png_path = dir.join(format!("{name}.png"));
    write_file(&svg_path, doc.as_bytes())?;
    write_file(&png_path, &svg_to_png(&doc, 1.5)?)?;
    Ok((svg_path, png_path))
}

#[cfg(test)]
mod tests {
    use super::sig;

    #[test]
    fn significant_digits_survive_a_carry() {
        for (x, digits, shown) in [
            (9.9995, 3, "10.0"),
            (0.099_96, 3, "0.100"),
            (0.000_999_96, 3, "0.00100"),
            (0.000_099_996, 3, "1.00e-4"),
            (999_999.5, 3, "1.00e6"),
            (99_999.6, 3, "100000"),
            (1.234_56, 3, "1.23"),
            (-0.012_345, 2, "-0.012"),
            (123_456.0, 6, "123456"),
            (1_234_567.0, 3, "1.23e6"),
            (12_345.0, 3, "12345"),
            (0.125, 2, "0.13"),
            (2.5, 1, "3"),
            (-2.5, 1, "-3"),
            (0.0, 3, "0"),
            (f64::INFINITY, 3, "inf"),
        ] {
            assert_eq!(sig(x, digits), shown, "{x} to {digits} digits");
        }
    }
}
