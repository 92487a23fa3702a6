//! A MATLAB MAT-file, level 5 (MATLAB 5 to 7.2's default format, read by `load` in MATLAB and
//! Octave and by `scipy.io.loadmat`), of named arrays, uncompressed and little-endian.
//!
//! The file is a 128-byte header (116 bytes of text, 8 bytes of subsystem offset, all zero,
//! the version `0x0100` and the endian indicator `IM`), then one data element per variable.
//! A data element is a tag (`u32` type, `u32` byte count) and its data, padded with zeros to a
//! multiple of 8 bytes. A variable is an `miMATRIX` element (type 14) of sub-elements: the
//! array flags (`miUINT32`: the class in the low byte, no flags; then `nzmax` 0), the
//! dimensions (`miINT32`), the name (`miINT8`), then
//! - for a double array (class `mxDOUBLE_CLASS`, 6): the real part as `miDOUBLE` (type 9) in
//!   column-major order; matrices are `rows x columns`, vectors `n x 1`;
//! - for a char row (class `mxCHAR_CLASS`, 4; a text): `1 x n` UTF-16 code units as
//!   `miUTF16` (type 17), `0 x 0` when empty;
//! - for a cell array (class `mxCELL_CLASS`, 1; a list of names): `n x 1`, its cells as
//!   `miMATRIX` elements with an empty name, each a char row.
//!
//! A byte count must fit in 32 bits: larger arrays are refused with an error.

use crate::arrays::{Array, Arrays};

const MI_INT8: u32 = 1;
const MI_INT32: u32 = 5;
const MI_UINT32: u32 = 6;
const MI_DOUBLE: u32 = 9;
const MI_MATRIX: u32 = 14;
const MI_UTF16: u32 = 17;

const MX_CELL_CLASS: u32 = 1;
const MX_CHAR_CLASS: u32 = 4;
const MX_DOUBLE_CLASS: u32 = 6;

/// The file's bytes, or what went wrong.
pub fn write(description: &str, arrays: &Arrays) -> Result<Vec<u8>, String> {
    let mut out = header(description);
    for (name, array) in arrays {
        out.extend(variable(name, array).map_err(|e| format!("`{name}`: {e}"))?);
    }
    Ok(out)
}

/// The 128-byte header: `description` (ASCII, cut to fit, padded with spaces), no subsystem
/// data, version 1 in little-endian order.
fn header(description: &str) -> Vec<u8> {
    let mut text: Vec<u8> = format!("MATLAB 5.0 MAT-file, {description}")
        .chars()
        .map(|c| {
            if c.is_ascii() && !c.is_ascii_control() {
                c as u8
            } else {
                b'?'
            }
        })
        .take(116)
        .collect();
    text.resize(116, b' ');
    text.extend([0; 8]);
    text.extend(0x0100u16.to_le_bytes());
    text.extend(*b"IM");
    text
}

/// The `miMATRIX` element of one variable called `name`.
fn variable(name: &str, array: &Array) -> Result<Vec<u8>, String> {
    match array {
        Array::Matrix(m) => double(name, m.nrows(), m.ncols(), m.as_slice()),
        Array::Vector(v) => double(name, v.len(), 1, v),
        Array::Text(t) => char_row(name, t),
        Array::Names(names) => {
            let mut body = flags_dims_name(MX_CELL_CLASS, &[names.len(), 1], name)?;
            for n in names {
                body.extend(char_row("", n)?);
            }
            element(MI_MATRIX, &body)
        }
    }
}

/// A double array, `rows x columns`, of `values` in column-major order.
fn double(name: &str, rows: usize, columns: usize, values: &[f64]) -> Result<Vec<u8>, String> {
    let mut body = flags_dims_name(MX_DOUBLE_CLASS, &[rows, columns], name)?;
    let data: Vec<u8> = values.iter().flat_map(|x| x.to_le_bytes()).collect();
    body.extend(element(MI_DOUBLE, &data)?);
    element(MI_MATRIX, &body)
}

/// A char row of `text` in UTF-16.
fn char_row(name: &str, text: &str) -> Result<Vec<u8>, String> {
    let units: Vec<u16> = text.encode_utf16().collect();
    let dims = if units.is_empty() {
        [0, 0]
    } else {
        [1, units.len()]
    };
    let mut body = flags_dims_name(MX_CHAR_CLASS, &dims, name)?;
    let data: Vec<u8> = units.iter().flat_map(|u| u.to_le_bytes()).collect();
    body.extend(element(MI_UTF16, &data)?);
    element(MI_MATRIX, &body)
}

/// The array flags, dimensions and name sub-elements of an array of `class`.
fn flags_dims_name(class: u32, dims: &[usize], name: &str) -> Result<Vec<u8>, String> {
    let mut out = element(
        MI_UINT32,
        &[class.to_le_bytes(), 0u32.to_le_bytes()].concat(),
    )?;
    let mut d = Vec::new();
    for &n in dims {
        let n =
            i32::try_from(n).map_err(|_| format!("a dimension of {n} does not fit in 32 bits"))?;
        d.extend(n.to_le_bytes());
    }
    out.extend(element(MI_INT32, &d)?);
    out.extend(element(MI_INT8, name.as_bytes())?);
    Ok(out)
}

/// One data element: its tag, `data`, and zeros up to a multiple of 8 bytes.
fn element(kind: u32, data: &[u8]) -> Result<Vec<u8>, String> {
    let count = u32::try_from(data.len()).map_err(|_| {
        format!(
            "{} bytes do not fit in a MAT-file's 32-bit count",
            data.len()
        )
    })?;
    let mut out = Vec::with_capacity(8 + data.len().next_multiple_of(8));
    out.extend(kind.to_le_bytes());
    out.extend(count.to_le_bytes());
    out.extend(data);
    out.resize(8 + data.len().next_multiple_of(8), 0);
    Ok(out)
}
