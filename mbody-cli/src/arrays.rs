//! The named arrays of a binary export (`linearize --format npz|mat`): each an entry of an
//! archive or a variable of a MAT-file, written by [`crate::npz`] and [`crate::mat`].

use nalgebra::DMatrix;

/// One named array.
#[derive(Debug, Clone, PartialEq)]
pub enum Array {
    /// A real matrix, `rows x columns`.
    Matrix(DMatrix<f64>),
    /// A real vector: NumPy's shape `(n,)`, MATLAB's `n x 1`.
    Vector(Vec<f64>),
    /// A list of names: NumPy's unicode array of shape `(n,)`, MATLAB's `n x 1` cell array of
    /// char rows.
    Names(Vec<String>),
    /// One text: NumPy's unicode scalar, MATLAB's char row.
    Text(String),
}

/// An export: the arrays in the order they are written, each with its name (a MATLAB
/// identifier: a letter, then letters, digits and underscores, at most 63 of them).
pub type Arrays = Vec<(&'static str, Array)>;
