//! A NumPy `.npz` archive of named arrays, as `numpy.savez` writes it: a zip archive (stored,
//! not compressed) with one `NAME.npy` entry per array, read by `numpy.load(path)` as a mapping
//! from `NAME` to the array, with no pickle (`allow_pickle=False` is enough).
//!
//! Each `.npy` (format 1.0, written by npyz) is little-endian: matrices as float64 `<f8` of
//! shape `(rows, columns)` in C order, vectors of shape `(n,)`, lists of names as unicode
//! `<UK` of shape `(n,)` where `K` is the longest name's number of code points (at least 1),
//! and one text as a unicode scalar of shape `()`.

use std::io::{Cursor, Write};

use npyz::WriterBuilder;

use crate::arrays::{Array, Arrays};

/// The archive's bytes, or what went wrong.
pub fn write(arrays: &Arrays) -> Result<Vec<u8>, String> {
    let mut zip = zip::ZipWriter::new(Cursor::new(Vec::new()));
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Stored)
        .large_file(false);
    for (name, array) in arrays {
        let npy = npy(array).map_err(|e| format!("`{name}`: {e}"))?;
        zip.start_file(format!("{name}.npy"), options)
            .and_then(|()| zip.write_all(&npy).map_err(Into::into))
            .map_err(|e| format!("`{name}.npy` in the archive: {e}"))?;
    }
    zip.finish()
        .map(Cursor::into_inner)
        .map_err(|e| format!("the archive: {e}"))
}

/// The `.npy` bytes of one array.
fn npy(array: &Array) -> std::io::Result<Vec<u8>> {
    let mut bytes = Vec::new();
    match array {
        Array::Matrix(m) => {
            let mut w = npyz::WriteOptions::new()
                .default_dtype()
                .shape(&[m.nrows() as u64, m.ncols() as u64])
                .writer(&mut bytes)
                .begin_nd()?;
            for i in 0..m.nrows() {
                for j in 0..m.ncols() {
                    w.push(&m[(i, j)])?;
                }
            }
            w.finish()?;
        }
        Array::Vector(v) => {
            let mut w = npyz::WriteOptions::new()
                .default_dtype()
                .shape(&[v.len() as u64])
                .writer(&mut bytes)
                .begin_nd()?;
            w.extend(v.iter().copied())?;
            w.finish()?;
        }
        Array::Names(names) => {
            let mut w = npyz::WriteOptions::<str>::new()
                .dtype(unicode(names.iter().map(String::as_str)))
                .shape(&[names.len() as u64])
                .writer(&mut bytes)
                .begin_nd()?;
            for n in names {
                w.push(n)?;
            }
            w.finish()?;
        }
        Array::Text(text) => {
            let mut w = npyz::WriteOptions::<str>::new()
                .dtype(unicode([text.as_str()]))
                .shape(&[])
                .writer(&mut bytes)
                .begin_nd()?;
            w.push(text)?;
            w.finish()?;
        }
    }
    Ok(bytes)
}

/// The little-endian unicode dtype `<UK` wide enough for every one of `texts`.
fn unicode<'a>(texts: impl IntoIterator<Item = &'a str>) -> npyz::DType {
    let width = texts
        .into_iter()
        .map(|t| t.chars().count())
        .max()
        .unwrap_or(0)
        .max(1);
    npyz::DType::Plain(
        format!("<U{width}")
            .parse()
            .expect("`<U` and a positive width is a type string"),
    )
}
