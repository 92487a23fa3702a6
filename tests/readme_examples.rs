//! The README shows `examples/quarter_car.rs` as it is: the study of a model of one's own is the
//! code that builds and runs here (`tests/study_zoo.rs` runs the same command line on the quarter
//! car to a report and exit 0).

#[test]
fn the_readme_shows_the_quarter_car_example_verbatim() {
    let root = env!("CARGO_MANIFEST_DIR");
    let readme = std::fs::read_to_string(format!("{root}/README.md")).expect("README.md");
    let example =
        std::fs::read_to_string(format!("{root}/examples/quarter_car.rs")).expect("the example");
    assert!(
        readme.contains(&format!("```rust\n{example}```")),
        "README.md must show examples/quarter_car.rs verbatim in a ```rust block"
    );
}
