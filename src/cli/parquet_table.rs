//! `mbody sweep --parquet FILE.parquet`: a sweep's table as an Apache Parquet file, for pandas,
//! Polars, DuckDB or Spark.
//!
//! One row group, one column per column of the CSV table, named as its `name` in the sidecar
//! (the header without its unit): `case` a required `INT64`, each factor a required `DOUBLE`,
//! `error` an optional `BYTE_ARRAY` of logical type `STRING` (null where the case ran), every
//! result an optional `DOUBLE` (null where the CSV field is empty). Pages are plain-encoded and
//! uncompressed. The file's key-value metadata holds `mbody.units`, a JSON object of each
//! column's SI unit (`""` for none, `"1"` for a ratio), and `mbody.sweep`, the sidecar's JSON.
//! The schema depends only on the model, the design's factors and the result groups, never on
//! the shard, so the files of a design's shards are one dataset. A number is the `f64` the CSV
//! field spells (Rust's shortest round-trip form), so both tables hold the same values.

use parquet::basic::{LogicalType, Repetition, Type as PhysicalType};
use parquet::data_type::{ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;
use serde_json::{Map, Value, json};
use std::path::Path;
use std::sync::Arc;

/// The kind of a column, by its place in the table.
enum Kind {
    Case,
    Factor,
    Error,
    Result,
}

fn kind(k: usize, factors: usize) -> Kind {
    match k {
        0 => Kind::Case,
        k if k <= factors => Kind::Factor,
        k if k == factors + 1 => Kind::Error,
        _ => Kind::Result,
    }
}

/// The schema of a table of `names` whose first `factors` columns after `case` are factors.
fn schema(names: &[String], factors: usize) -> parquet::errors::Result<Type> {
    let fields = names
        .iter()
        .enumerate()
        .map(|(k, name)| {
            let (physical, repetition) = match kind(k, factors) {
                Kind::Case => (PhysicalType::INT64, Repetition::REQUIRED),
                Kind::Factor => (PhysicalType::DOUBLE, Repetition::REQUIRED),
                Kind::Error => (PhysicalType::BYTE_ARRAY, Repetition::OPTIONAL),
                Kind::Result => (PhysicalType::DOUBLE, Repetition::OPTIONAL),
            };
            let mut t = Type::primitive_type_builder(name, physical).with_repetition(repetition);
            if matches!(kind(k, factors), Kind::Error) {
                t = t.with_logical_type(Some(LogicalType::String));
            }
            t.build().map(Arc::new)
        })
        .collect::<parquet::errors::Result<Vec<_>>>()?;
    Type::group_type_builder("mbody_sweep")
        .with_fields(fields)
        .build()
}

/// A field of the table as a number, or what is wrong with it.
fn number(field: &str, name: &str) -> Result<f64, String> {
    field
        .parse::<f64>()
        .map_err(|_| format!("the field `{field}` of column `{name}` is not a number"))
}

/// Writes `rows` (each the case index and its CSV fields) of a table with `names` and `units`,
/// `factors` of them factors, to `path` with `meta` (the sidecar) in its metadata.
pub fn write(
    path: &Path,
    names: &[String],
    units: &[String],
    factors: usize,
    rows: &[(usize, Vec<String>)],
    meta: &Value,
) -> Result<(), String> {
    let fail = |e: String| format!("cannot write `{}`: {e}", path.display());
    let units: Map<String, Value> = names
        .iter()
        .zip(units)
        .map(|(n, u)| (n.clone(), json!(u)))
        .collect();
    let properties = WriterProperties::builder()
        .set_dictionary_enabled(false)
        .set_key_value_metadata(Some(vec![
            KeyValue::new("mbody.units".into(), Value::Object(units).to_string()),
            KeyValue::new("mbody.sweep".into(), meta.to_string()),
        ]))
        .build();
    let schema = schema(names, factors).map_err(|e| fail(e.to_string()))?;
    let file = std::fs::File::create(path).map_err(|e| fail(e.to_string()))?;
    let mut writer = SerializedFileWriter::new(file, Arc::new(schema), Arc::new(properties))
        .map_err(|e| fail(e.to_string()))?;
    let mut group = writer.next_row_group().map_err(|e| fail(e.to_string()))?;
    let mut k = 0;
    while let Some(mut column) = group.next_column().map_err(|e| fail(e.to_string()))? {
        let name = &names[k];
        let fields = rows.iter().map(|(_, row)| row[k].as_str());
        let present: Vec<i16> = fields.clone().map(|f| i16::from(!f.is_empty())).collect();
        let written = match kind(k, factors) {
            Kind::Case => {
                let v: Vec<i64> = rows.iter().map(|(i, _)| *i as i64).collect();
                column.typed::<Int64Type>().write_batch(&v, None, None)
            }
            Kind::Factor => {
                let v = fields
                    .map(|f| number(f, name))
                    .collect::<Result<Vec<f64>, _>>()
                    .map_err(fail)?;
                column.typed::<DoubleType>().write_batch(&v, None, None)
            }
            Kind::Error => {
                let v: Vec<ByteArray> = fields
                    .filter(|f| !f.is_empty())
                    .map(|f| ByteArray::from(f.as_bytes().to_vec()))
                    .collect();
                column
                    .typed::<ByteArrayType>()
                    .write_batch(&v, Some(&present), None)
            }
            Kind::Result => {
                let v = fields
                    .filter(|f| !f.is_empty())
                    .map(|f| number(f, name))
                    .collect::<Result<Vec<f64>, _>>()
                    .map_err(fail)?;
                column
                    .typed::<DoubleType>()
                    .write_batch(&v, Some(&present), None)
            }
        };
        written.map_err(|e| fail(e.to_string()))?;
        column.close().map_err(|e| fail(e.to_string()))?;
        k += 1;
    }
    group.close().map_err(|e| fail(e.to_string()))?;
    writer.close().map_err(|e| fail(e.to_string()))?;
    Ok(())
}
