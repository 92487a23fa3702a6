//! What the one rounding rule costs: [`mbody_core::display::significant`] rounds the exact
//! decimal expansion of a double (ties away from zero), which it writes out in full first. A
//! report or a page prints a few thousand numbers; this measures a thousand of the magnitudes
//! they hold (frequencies, stiffness eigenvalues, damping ratios, small residuals) at the
//! tables' 6 digits and the page's 4.

use criterion::{Criterion, criterion_group, criterion_main};
use mbody_core::display::significant;
use std::hint::black_box;

fn values() -> Vec<f64> {
    let mut state = 0x9E37_79B9_7F4A_7C15_u64;
    (0..1000)
        .map(|_| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let fraction = (state >> 11) as f64 / (1u64 << 53) as f64;
            let exponent = (state % 17) as i32 - 8;
            (1.0 + 9.0 * fraction) * 10f64.powi(exponent)
        })
        .collect()
}

fn display(c: &mut Criterion) {
    let xs = values();
    for digits in [4, 6] {
        c.bench_function(&format!("significant x1000, {digits} digits"), |b| {
            b.iter(|| {
                for &x in &xs {
                    black_box(significant(black_box(x), digits));
                }
            })
        });
    }
}

criterion_group!(benches, display);
criterion_main!(benches);
