//! Hyper-dual numbers `v + a ε₁ + b ε₂ + ab ε₁ε₂` (`ε₁² = ε₂² = 0`): a function evaluated at
//! `q + ε₁ eᵢ + ε₂ eⱼ` carries `∂f/∂qᵢ` in `a`, `∂f/∂qⱼ` in `b` and `∂²f/∂qᵢ∂qⱼ` in `ab`, exact
//! to round-off with no step size. The zoo tests write a model's kinematics out by hand in them
//! and differentiate it with these, independently of the model compiler.

use std::ops::{Add, Mul, Neg, Sub};

/// A hyper-dual number `v + a ε₁ + b ε₂ + ab ε₁ε₂`.
#[derive(Debug, Clone, Copy)]
pub struct H {
    pub v: f64,
    pub a: f64,
    pub b: f64,
    pub ab: f64,
}

impl H {
    pub fn c(v: f64) -> H {
        H {
            v,
            a: 0.0,
            b: 0.0,
            ab: 0.0,
        }
    }

    /// `f(self)` from `f`, `f'`, `f''` at the real part.
    pub fn chain(self, f: f64, d1: f64, d2: f64) -> H {
        H {
            v: f,
            a: d1 * self.a,
            b: d1 * self.b,
            ab: d1 * self.ab + d2 * self.a * self.b,
        }
    }

    pub fn sin(self) -> H {
        let (s, c) = self.v.sin_cos();
        self.chain(s, c, -s)
    }

    pub fn cos(self) -> H {
        let (s, c) = self.v.sin_cos();
        self.chain(c, -s, -c)
    }

    pub fn sqrt(self) -> H {
        let r = self.v.sqrt();
        self.chain(r, 0.5 / r, -0.25 / (r * self.v))
    }
}

impl Add for H {
    type Output = H;
    fn add(self, o: H) -> H {
        H {
            v: self.v + o.v,
            a: self.a + o.a,
            b: self.b + o.b,
            ab: self.ab + o.ab,
        }
    }
}

impl Sub for H {
    type Output = H;
    fn sub(self, o: H) -> H {
        self + (-o)
    }
}

impl Neg for H {
    type Output = H;
    fn neg(self) -> H {
        self * -1.0
    }
}

impl Mul for H {
    type Output = H;
    fn mul(self, o: H) -> H {
        H {
            v: self.v * o.v,
            a: self.a * o.v + self.v * o.a,
            b: self.b * o.v + self.v * o.b,
            ab: self.ab * o.v + self.a * o.b + self.b * o.a + self.v * o.ab,
        }
    }
}

impl Mul<f64> for H {
    type Output = H;
    fn mul(self, k: f64) -> H {
        H {
            v: self.v * k,
            a: self.a * k,
            b: self.b * k,
            ab: self.ab * k,
        }
    }
}

pub type P2 = [H; 2];

pub fn add(p: P2, q: P2) -> P2 {
    [p[0] + q[0], p[1] + q[1]]
}

pub fn sub(p: P2, q: P2) -> P2 {
    [p[0] - q[0], p[1] - q[1]]
}

/// `R(θ) r` for a body-axes vector of constants `r`.
pub fn rot(th: H, r: [f64; 2]) -> P2 {
    let (c, s) = (th.cos(), th.sin());
    [c * r[0] - s * r[1], s * r[0] + c * r[1]]
}

pub fn distance(p: P2, q: P2) -> H {
    let d = sub(p, q);
    (d[0] * d[0] + d[1] * d[1]).sqrt()
}

/// A rigid body: mass, inertia, centre and absolute angle.
pub struct Body {
    pub m: f64,
    pub i: f64,
    pub c: P2,
    pub th: H,
}

/// `q` as hyper-duals with `ε₁` on coordinate `i` and `ε₂` on `j` (`None`: no seed).
pub fn seeded<const N: usize>(q: &[f64], i: Option<usize>, j: Option<usize>) -> [H; N] {
    std::array::from_fn(|r| H {
        v: q[r],
        a: if Some(r) == i { 1.0 } else { 0.0 },
        b: if Some(r) == j { 1.0 } else { 0.0 },
        ab: 0.0,
    })
}

/// `M = Σ m J_cᵀ J_c + I j_θᵀ j_θ` from the bodies evaluated with `ε₁` on each coordinate in
/// turn (`columns[i]`: the bodies at `q + ε₁ eᵢ`, so `.a` is column `i` of each Jacobian).
pub fn mass_matrix(columns: &[&[Body]]) -> nalgebra::DMatrix<f64> {
    let n = columns.len();
    nalgebra::DMatrix::from_fn(n, n, |i, j| {
        columns[i]
            .iter()
            .zip(columns[j])
            .map(|(bi, bj)| {
                bi.m * (bi.c[0].a * bj.c[0].a + bi.c[1].a * bj.c[1].a) + bi.i * bi.th.a * bj.th.a
            })
            .sum()
    })
}
