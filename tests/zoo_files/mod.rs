//! The zoo: every model file of `models/`, by name and evaluated from its text.
#![allow(dead_code)]

use mbody_compiler::EvaluatedModel;

/// The file names of `models/*.mbd`, sorted.
pub fn names() -> Vec<String> {
    let dir = format!("{}/models", env!("CARGO_MANIFEST_DIR"));
    let mut files: Vec<String> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{dir}: {e}"))
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|f| f.ends_with(".mbd"))
        .collect();
    files.sort();
    files
}

/// Every model of `models/`, evaluated, with its file name; a model that does not compile
/// panics with its first diagnostic rendered.
pub fn evaluated() -> Vec<(String, EvaluatedModel)> {
    names()
        .into_iter()
        .map(|name| {
            let path = format!("{}/models/{name}", env!("CARGO_MANIFEST_DIR"));
            let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
            let m = EvaluatedModel::compile(&text)
                .unwrap_or_else(|e| panic!("{name}: {}", e[0].render(&name, &text)));
            (name, m)
        })
        .collect()
}
