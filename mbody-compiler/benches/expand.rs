//! How long the compiler takes to expand a model: the mud bike, from text to Rust tokens (parse,
//! check, derive, differentiate, emit), as `model!` does at build time.

use criterion::{Criterion, criterion_group, criterion_main};
use mbody_compiler::{Source, compile, parse};
use std::hint::black_box;

fn expand(c: &mut Criterion) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../models/mudbike.mbd");
    let text = std::fs::read_to_string(path).expect("the mud bike model");
    let source = Source {
        name: "models/mudbike.mbd",
        path: None,
    };
    c.bench_function("expand mudbike", |b| {
        b.iter(|| {
            let tokens = compile(black_box(&text), &source).expect("compiles");
            black_box(tokens.to_string().len())
        })
    });
    c.bench_function("parse mudbike", |b| {
        b.iter(|| black_box(parse(black_box(&text)).is_ok()))
    });
}

criterion_group!(benches, expand);
criterion_main!(benches);
