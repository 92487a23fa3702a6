//! `mbody linearize --format npz|mat`, read back by readers other than the writers: the
//! `.npz`'s float arrays by ndarray-npy (its own `.npy` parser) and its names by the strict
//! `.npy` reader below; the `.mat`'s doubles by matfile and by matrw, its cell arrays of names
//! by matrw. Every entry is compared with the JSON output of another run of the same command
//! (to 1e-12 per matrix norm: two runs of the mud bike's equilibrium search differ in the last
//! bits), the names exactly, and the first-order A, B, C, D with the ones built here from
//! M, K, C, B_u, B_ud by a solve of their own.

use std::collections::BTreeSet;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use nalgebra::DMatrix;
use serde_json::Value;

fn mbody(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mbody"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run mbody")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A fresh directory for one test's files.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mbody-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The variables of every binary export, with their names in JSON: the path of keys.
const NUMBERS: [(&str, &[&str]); 11] = [
    ("M", &["M"]),
    ("K", &["K"]),
    ("C", &["C"]),
    ("B_u", &["B_u"]),
    ("B_ud", &["B_ud"]),
    ("ss_A", &["state_space", "A"]),
    ("ss_B", &["state_space", "B"]),
    ("ss_C", &["state_space", "C"]),
    ("ss_D", &["state_space", "D"]),
    ("q0", &["q0"]),
    ("u0", &["u0"]),
];

const NAMES: [(&str, &[&str]); 5] = [
    ("coordinates", &["coordinates"]),
    ("inputs", &["inputs"]),
    ("ss_states", &["state_space", "states"]),
    ("ss_inputs", &["state_space", "inputs"]),
    ("ss_outputs", &["state_space", "outputs"]),
];

fn at<'a>(j: &'a Value, path: &[&str]) -> &'a Value {
    path.iter().fold(j, |v, k| &v[*k])
}

/// The row and column names of a matrix.
type Labels = (Vec<String>, Vec<String>);

/// A JSON matrix `{"rows", "columns", "values"}` or vector as a matrix (a vector: `n x 1`),
/// with its row and column names where it has them.
fn json_matrix(v: &Value) -> (DMatrix<f64>, Option<Labels>) {
    let f = |x: &Value| x.as_f64().expect("a number");
    if let Some(values) = v.get("values") {
        let names = |k: &str| -> Vec<String> {
            v[k].as_array()
                .unwrap()
                .iter()
                .map(|s| s.as_str().unwrap().to_string())
                .collect()
        };
        let (rows, columns) = (names("rows"), names("columns"));
        let m = DMatrix::from_fn(rows.len(), columns.len(), |i, j| f(&values[i][j]));
        (m, Some((rows, columns)))
    } else {
        let x: Vec<f64> = v.as_array().unwrap().iter().map(f).collect();
        (DMatrix::from_column_slice(x.len(), 1, &x), None)
    }
}

fn json_names(v: &Value) -> Vec<String> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_str().unwrap().to_string())
        .collect()
}

/// The JSON of `mbody linearize FILE ARGS`.
fn json_of(file: &str, args: &[&str]) -> Value {
    let mut a = vec!["linearize", file];
    a.extend(args);
    let o = mbody(&a);
    assert_eq!(o.status.code(), Some(0), "{file}: {}", stderr(&o));
    serde_json::from_slice(&o.stdout).unwrap()
}

/// Runs `mbody linearize FILE ARGS --format FORMAT --out OUT` and returns the file's bytes.
fn export(file: &str, args: &[&str], format: &str, out: &Path) -> Vec<u8> {
    let out_s = out.to_str().unwrap();
    let mut a = vec!["linearize", file];
    a.extend(args);
    a.extend(["--format", format, "--out", out_s]);
    let o = mbody(&a);
    assert_eq!(o.status.code(), Some(0), "{file} {format}: {}", stderr(&o));
    assert!(o.stdout.is_empty(), "nothing on standard output with --out");
    std::fs::read(out).unwrap()
}

/// One `.npy` of unicode strings (`<UK`, C order, one dimension), read strictly: the magic,
/// version 1.0, the header dictionary, then `K` little-endian UTF-32 code units per string,
/// NUL-padded.
fn npy_strings(bytes: &[u8]) -> Vec<String> {
    assert_eq!(&bytes[..6], b"\x93NUMPY", "the magic");
    assert_eq!(&bytes[6..8], &[1, 0], "format 1.0");
    let len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    assert_eq!(
        (10 + len) % 64,
        0,
        "the data starts on a multiple of 64 bytes"
    );
    let header = std::str::from_utf8(&bytes[10..10 + len]).unwrap();
    let field = |key: &str| -> &str {
        let start = header.find(&format!("'{key}': ")).expect(key) + key.len() + 4;
        &header[start..]
    };
    let descr = field("descr");
    assert!(descr.starts_with("'<U"), "{header}");
    let width: usize = descr[3..descr[1..].find('\'').unwrap() + 1]
        .parse()
        .unwrap();
    assert!(field("fortran_order").starts_with("False"), "{header}");
    let shape = field("shape");
    let shape = &shape[1..shape.find(')').unwrap()];
    let n: usize = shape.trim().trim_end_matches(',').trim().parse().unwrap();
    let data = &bytes[10 + len..];
    assert_eq!(data.len(), 4 * width * n, "{header}");
    data.chunks(4 * width)
        .map(|s| {
            s.chunks(4)
                .map(|c| u32::from_le_bytes(c.try_into().unwrap()))
                .take_while(|&c| c != 0)
                .map(|c| char::from_u32(c).unwrap())
                .collect()
        })
        .collect()
}

/// The first-order form of `M q'' + C q' + K q = B_u u + B_ud u'`, from an LU inverse of M
/// (the command uses a Cholesky solve): A, and B with the rate columns where B_ud ≠ 0.
fn first_order(
    m: &DMatrix<f64>,
    k: &DMatrix<f64>,
    c: &DMatrix<f64>,
    bu: &DMatrix<f64>,
    bud: &DMatrix<f64>,
) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = m.nrows();
    let minv = m.clone().lu().try_inverse().expect("M is invertible");
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    a.view_mut((0, n), (n, n)).fill_with_identity();
    a.view_mut((n, 0), (n, n)).copy_from(&(-&minv * k));
    a.view_mut((n, n), (n, n)).copy_from(&(-&minv * c));
    let u = bu.ncols();
    let rates = bud.iter().any(|&x| x != 0.0);
    let mut b = DMatrix::zeros(2 * n, if rates { 2 * u } else { u });
    b.view_mut((n, 0), (n, u)).copy_from(&(&minv * bu));
    if rates {
        b.view_mut((n, u), (n, u)).copy_from(&(&minv * bud));
    }
    (a, b)
}

fn close(what: &str, a: &DMatrix<f64>, b: &DMatrix<f64>) {
    assert_eq!(a.shape(), b.shape(), "{what}");
    let scale = b.norm().max(1.0);
    assert!((a - b).norm() <= 1e-12 * scale, "{what}: {a} against {b}");
}

/// The exported matrices, by name, checked against their own M, K, C, B_u, B_ud.
fn check_first_order(what: &str, get: &dyn Fn(&str) -> DMatrix<f64>) {
    let (a, b) = first_order(&get("M"), &get("K"), &get("C"), &get("B_u"), &get("B_ud"));
    close(&format!("{what} ss_A"), &get("ss_A"), &a);
    close(&format!("{what} ss_B"), &get("ss_B"), &b);
    let n2 = a.nrows();
    assert_eq!(get("ss_C"), DMatrix::identity(n2, n2), "{what} ss_C");
    assert_eq!(get("ss_D"), DMatrix::zeros(n2, b.ncols()), "{what} ss_D");
}

/// The models and their options: inputs with and without forces on input rates, none at all,
/// a pinned wheel.
const CASES: [(&str, &[&str]); 5] = [
    ("../models/quarter_car.mbd", &[]),
    ("../models/mudbike.mbd", &["--pin", "th_tF"]),
    ("../models/pendulum.mbd", &[]),
    ("../models/half_car_wheels.mbd", &[]),
    ("../models/two_mass_chain.mbd", &["--set", "k=800"]),
];

#[test]
fn npz_holds_every_matrix_and_name_of_the_json() {
    use ndarray_npy::NpzReader;
    let dir = scratch("npz");
    for (file, args) in CASES {
        let j = json_of(file, args);
        let path = dir.join("lin.npz");
        let bytes = export(file, args, "npz", &path);
        let mut npz = NpzReader::new(std::fs::File::open(&path).unwrap()).unwrap();
        let expected: BTreeSet<String> = NUMBERS
            .iter()
            .chain(&NAMES)
            .map(|(n, _)| n.to_string())
            .chain(["model".to_string()])
            .collect();
        let names: BTreeSet<String> = npz.names().unwrap().into_iter().collect();
        assert_eq!(names, expected, "{file}");
        let mut matrices = std::collections::HashMap::new();
        for (name, key) in NUMBERS {
            let (m, _) = json_matrix(at(&j, key));
            let read = if name == "q0" || name == "u0" {
                let v: ndarray::Array1<f64> = npz.by_name(name).unwrap();
                DMatrix::from_column_slice(v.len(), 1, v.as_slice().unwrap())
            } else {
                let a: ndarray::Array2<f64> = npz.by_name(name).unwrap();
                DMatrix::from_fn(a.nrows(), a.ncols(), |i, k| a[[i, k]])
            };
            close(
                &format!("{file} {name}: the npz against the JSON"),
                &read,
                &m,
            );
            matrices.insert(name, read);
        }
        check_first_order(file, &|n| matrices[n].clone());
        // The names, read from the archive with zip and the strict reader above.
        let mut zip = zip::ZipArchive::new(std::io::Cursor::new(bytes)).unwrap();
        let mut entry = |name: &str| {
            let mut b = Vec::new();
            zip.by_name(&format!("{name}.npy"))
                .unwrap()
                .read_to_end(&mut b)
                .unwrap();
            b
        };
        for (name, key) in NAMES {
            assert_eq!(
                npy_strings(&entry(name)),
                json_names(at(&j, key)),
                "{file} {name}"
            );
        }
        // The rows and columns that each JSON matrix names are the name arrays.
        let names_of = |n: &str| json_names(at(&j, NAMES.iter().find(|x| x.0 == n).unwrap().1));
        for (m, rows, columns) in [
            ("M", "coordinates", "coordinates"),
            ("B_ud", "coordinates", "inputs"),
            ("ss_B", "ss_states", "ss_inputs"),
            ("ss_D", "ss_outputs", "ss_inputs"),
        ] {
            let key = NUMBERS.iter().find(|x| x.0 == m).unwrap().1;
            let (_, Some((r, c))) = json_matrix(at(&j, key)) else {
                panic!("{m} has names")
            };
            assert_eq!((r, c), (names_of(rows), names_of(columns)), "{file} {m}");
        }
        // The model's name: a 0-d unicode array.
        let model = entry("model");
        let header = String::from_utf8_lossy(&model[10..128]).into_owned();
        assert!(header.contains("'shape': ()"), "{header}");
        let text: String = model[128..]
            .chunks(4)
            .map(|c| char::from_u32(u32::from_le_bytes(c.try_into().unwrap())).unwrap())
            .filter(|&c| c != '\0')
            .collect();
        assert_eq!(text, j["model"].as_str().unwrap(), "{file}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The text of a char array as matrw reads it (UTF-16 data).
fn chars(v: &matrw::MatVariable) -> Option<String> {
    match v {
        matrw::MatVariable::NumericArray(matrw::NumericArray {
            value: matrw::MatlabType::UTF16(c),
            ..
        }) => Some(c.iter().collect()),
        _ => None,
    }
}

#[test]
fn mat_holds_every_matrix_and_name_of_the_json() {
    let dir = scratch("mat");
    for (file, args) in CASES {
        let j = json_of(file, args);
        let path = dir.join("lin.mat");
        let bytes = export(file, args, "mat", &path);
        assert!(
            bytes[..116].starts_with(b"MATLAB 5.0 MAT-file"),
            "the header"
        );
        let mf = matfile::MatFile::parse(bytes.as_slice()).unwrap();
        let mr = matrw::load_matfile_from_u8(&bytes).unwrap();
        let mut matrices = std::collections::HashMap::new();
        for (name, key) in NUMBERS {
            let (m, _) = json_matrix(at(&j, key));
            let a = mf
                .find_by_name(name)
                .unwrap_or_else(|| panic!("{file}: {name}"));
            assert_eq!(a.size(), &vec![m.nrows(), m.ncols()], "{file} {name}");
            let matfile::NumericData::Double { real, imag: None } = a.data() else {
                panic!("{file} {name}: a real double matrix")
            };
            let read = DMatrix::from_column_slice(m.nrows(), m.ncols(), real);
            close(
                &format!("{file} {name}: matfile against the JSON"),
                &read,
                &m,
            );
            let b = &mr[name];
            assert_eq!(b.dim(), vec![m.nrows(), m.ncols()], "{file} {name}: matrw");
            if !m.is_empty() {
                let other = b.to_vec_f64().unwrap_or_else(|| panic!("{file} {name}"));
                assert_eq!(&other, real, "{file} {name}: matrw against matfile");
            }
            matrices.insert(name, read);
        }
        check_first_order(file, &|n| matrices[n].clone());
        for (name, key) in NAMES {
            let expected = json_names(at(&j, key));
            let cell = &mr[name];
            assert!(
                matches!(cell, matrw::MatVariable::CellArray(_)),
                "{file} {name}: a cell array, got {cell:?}"
            );
            assert_eq!(cell.dim(), vec![expected.len(), 1], "{file} {name}");
            let read: Vec<String> = (0..expected.len())
                .map(|i| {
                    let c = &cell[i];
                    assert_eq!(c.dim(), vec![1, expected[i].chars().count()]);
                    chars(c).unwrap_or_else(|| panic!("{file} {name}: chars, got {c:?}"))
                })
                .collect();
            assert_eq!(read, expected, "{file} {name}");
        }
        let model = chars(&mr["model"]).unwrap_or_else(|| panic!("{file}: a char row"));
        assert_eq!(model, j["model"].as_str().unwrap(), "{file}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_format_follows_the_extension_and_goes_to_a_pipe() {
    let dir = scratch("ext");
    let file = "../models/quarter_car.mbd";
    for (ext, format) in [
        ("mat", "mat"),
        ("npz", "npz"),
        ("npy", "npz"),
        ("json", "json"),
    ] {
        let path = dir.join(format!("lin.{ext}"));
        let o = mbody(&["linearize", file, "--out", path.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let by_extension = std::fs::read(&path).unwrap();
        let piped = mbody(&["linearize", file, "--format", format]);
        assert_eq!(piped.status.code(), Some(0), "{}", stderr(&piped));
        assert_eq!(
            piped.stdout, by_extension,
            "{ext}: the same bytes on standard output"
        );
    }
    // `npy` names the same format as `npz`; an unknown extension gives JSON.
    let npy = mbody(&["linearize", file, "--format", "npy"]);
    assert_eq!(npy.stdout, std::fs::read(dir.join("lin.npz")).unwrap());
    let path = dir.join("lin.txt");
    let o = mbody(&["linearize", file, "--out", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0));
    let _: Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_bad_format_is_a_usage_error_that_lists_the_formats() {
    for args in [
        &["linearize", "../models/quarter_car.mbd", "--format", "csv"][..],
        &["linearize", "../models/quarter_car.mbd", "--format=xlsx"],
        &["linearize", "../models/quarter_car.mbd", "--format", ""],
    ] {
        let o = mbody(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let e = stderr(&o);
        assert!(
            e.contains("the formats are json, npz (or npy: NumPy) and mat (MATLAB)"),
            "{e}"
        );
        assert!(e.contains("usage: mbody linearize"), "{e}");
        assert!(o.stdout.is_empty());
    }
    let o = mbody(&["linearize", "../models/quarter_car.mbd", "--format"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--format needs a value"),
        "{}",
        stderr(&o)
    );
    // An output that cannot be written: exit 1, with the path.
    let o = mbody(&[
        "linearize",
        "../models/quarter_car.mbd",
        "--out",
        "/nonexistent-dir/lin.mat",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("/nonexistent-dir/lin.mat"),
        "{}",
        stderr(&o)
    );
}
