//! `mbody sweep --parquet`: the file, read back with the parquet crate's own reader, holds the
//! numbers of the table (the same f64, nulls where the table is empty, a failed case's error),
//! typed and named columns, the units in its key-value metadata; and the shards' files have one
//! schema and together hold the rows of one run.

use parquet::basic::{LogicalType, Repetition, Type as PhysicalType};
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::record::Field;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_mbody");

fn quarter_car() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the workspace")
        .join("models/quarter_car.mbd")
        .to_string_lossy()
        .into_owned()
}

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("mbody-cli-sweep-parquet")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a scratch directory");
    dir
}

fn run(extra: &[&str], dir: &Path) -> Output {
    let qc = quarter_car();
    // Masses from -100 kg (a case that fails) to 400 kg.
    let mut args = vec![
        "sweep",
        &qc,
        "--vary",
        "m_s=-100:400:6",
        "--vary",
        "k_s=1e4:3e4:2",
        "--results",
        "equilibrium,modes,damping,poles",
    ];
    args.extend(extra);
    let o = Command::new(BIN)
        .args(&args)
        .current_dir(dir)
        .output()
        .expect("the mbody binary runs");
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

/// The rows of a Parquet file as (column name, field) lists.
fn rows(path: &Path) -> Vec<Vec<(String, Field)>> {
    let reader = SerializedFileReader::new(std::fs::File::open(path).unwrap()).unwrap();
    reader
        .get_row_iter(None)
        .unwrap()
        .map(|r| {
            r.unwrap()
                .get_column_iter()
                .map(|(n, f)| (n.clone(), f.clone()))
                .collect()
        })
        .collect()
}

#[test]
fn the_parquet_file_holds_the_table_typed_with_its_units() {
    let dir = scratch("whole");
    let o = run(
        &["--out", "t.csv", "--parquet", "t.parquet", "--json"],
        &dir,
    );
    let json: Value = serde_json::from_slice(&o.stdout).expect("JSON");
    let cases = json["cases"].as_array().unwrap();
    let read = rows(&dir.join("t.parquet"));
    assert_eq!(read.len(), cases.len());
    assert_eq!(read.len(), 12);
    let mut failed = 0;
    for (row, case) in read.iter().zip(cases) {
        let names: Vec<&str> = json["sweep"]["columns"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c["name"].as_str().unwrap())
            .collect();
        assert_eq!(
            row.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>(),
            names
        );
        for (name, field) in row {
            let want = &case[name];
            match field {
                Field::Long(i) => assert_eq!(want.as_i64(), Some(*i), "{name}"),
                Field::Double(x) => assert_eq!(want.as_f64(), Some(*x), "{name}"),
                Field::Str(s) => {
                    assert_eq!(want.as_str(), Some(s.as_str()), "{name}");
                    failed += 1;
                }
                Field::Null => assert!(want.is_null(), "{name}: {want}"),
                other => panic!("{name}: an unexpected field {other:?}"),
            }
        }
    }
    // The negative and the zero mass fail, at both stiffnesses.
    assert_eq!(failed, 4);

    let reader =
        SerializedFileReader::new(std::fs::File::open(dir.join("t.parquet")).unwrap()).unwrap();
    let meta = reader.metadata().file_metadata();
    let schema = meta.schema_descr();
    let column = |name: &str| {
        (0..schema.num_columns())
            .map(|k| schema.column(k))
            .find(|c| c.name() == name)
            .unwrap_or_else(|| panic!("no column `{name}`"))
    };
    assert_eq!(column("case").physical_type(), PhysicalType::INT64);
    assert_eq!(
        column("case").self_type().get_basic_info().repetition(),
        Repetition::REQUIRED
    );
    assert_eq!(column("k_s").physical_type(), PhysicalType::DOUBLE);
    assert_eq!(column("error").physical_type(), PhysicalType::BYTE_ARRAY);
    assert_eq!(
        column("error").logical_type_ref(),
        Some(&LogicalType::String)
    );
    assert_eq!(
        column("mode_1_hz")
            .self_type()
            .get_basic_info()
            .repetition(),
        Repetition::OPTIONAL
    );
    let kv = |key: &str| -> Value {
        let v = meta
            .key_value_metadata()
            .and_then(|kv| kv.iter().find(|e| e.key == key))
            .and_then(|e| e.value.clone())
            .unwrap_or_else(|| panic!("no `{key}` in the metadata"));
        serde_json::from_str(&v).unwrap()
    };
    let units = kv("mbody.units");
    assert_eq!(units["k_s"], "N/m");
    assert_eq!(units["m_s"], "kg");
    assert_eq!(units["q0_z_s"], "m");
    assert_eq!(units["mode_1_hz"], "Hz");
    assert_eq!(units["pole_1_zeta"], "1");
    let sidecar: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("t.csv.json")).unwrap()).unwrap();
    assert_eq!(kv("mbody.sweep"), sidecar);
}

#[test]
fn the_shards_files_are_one_dataset() {
    let dir = scratch("shards");
    run(&["--parquet", "whole.parquet", "--json"], &dir);
    for i in 0..3 {
        let shard = format!("{i}/3");
        let file = format!("part{i}.parquet");
        run(&["--shard", &shard, "--parquet", &file, "--json"], &dir);
    }
    let schema = |name: &str| {
        let r = SerializedFileReader::new(std::fs::File::open(dir.join(name)).unwrap()).unwrap();
        r.metadata().file_metadata().schema().clone()
    };
    let mut joined = Vec::new();
    for i in 0..3 {
        let file = format!("part{i}.parquet");
        assert_eq!(schema(&file), schema("whole.parquet"), "{file}");
        joined.extend(rows(&dir.join(&file)));
    }
    assert_eq!(joined, rows(&dir.join("whole.parquet")));
}
