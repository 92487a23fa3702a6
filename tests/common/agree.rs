//! Two studies' JSON compared value by value ([`same`]): strings, keys, array lengths and
//! booleans identical, numbers equal to 1e-12 relative, or 1e-12 absolute where both are that
//! close to zero; and the study's JSON of a model ([`study_json`]).

use mbody::core::derivatives::ParameterDerivatives;
use mbody::study::{StudyOptions, run};
use serde_json::Value;

/// The study's JSON: `study::run`, then every step case with its nonlinear run.
pub fn study_json<M: ParameterDerivatives>(model: &M, options: &StudyOptions) -> Value {
    let p = model.params();
    let name = &model.info().name;
    let study = run(model, &p, options).unwrap_or_else(|e| panic!("{name}: {e}"));
    study.to_json()
}

/// How many numbers were compared, and how many of them belong to a nonlinear run.
#[derive(Default)]
pub struct Count {
    /// Numbers compared.
    pub numbers: usize,
    /// Of them, those of a nonlinear run.
    pub nonlinear: usize,
}

/// `a` (evaluated) against `b` (generated) at `path`, counting the numbers compared.
pub fn same(path: &str, a: &Value, b: &Value, count: &mut Count) {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            let close = (x - y).abs() <= 1e-12 * x.abs().max(y.abs()) || (x - y).abs() <= 1e-12;
            assert!(close, "{path}: evaluated {x:e}, generated {y:e}");
            count.numbers += 1;
            count.nonlinear += usize::from(path.contains(".nonlinear."));
        }
        (Value::Array(x), Value::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{path}: lengths");
            for (k, (x, y)) in x.iter().zip(y).enumerate() {
                same(&format!("{path}[{k}]"), x, y, count);
            }
        }
        (Value::Object(x), Value::Object(y)) => {
            let (kx, ky): (Vec<_>, Vec<_>) = (x.keys().collect(), y.keys().collect());
            assert_eq!(kx, ky, "{path}: keys");
            for (k, v) in x {
                same(&format!("{path}.{k}"), v, &y[k], count);
            }
        }
        _ => assert_eq!(a, b, "{path}"),
    }
}
