//! Designs of experiments: which parameter values each case of a sweep uses.
//!
//! A design varies `d` factors, each a parameter with a range `[lo, hi]` in SI units (by default
//! the range its model file declares, `in [lo, hi]`). Every design first gives a point `x` of the
//! unit cube `[0, 1]^d` for a case index `i`, and the case's values are `lo + x (hi − lo)`. A case
//! is a pure function of the design, its seed and its index, so any slice of a design can be run
//! anywhere ([`Design::shard`]) and the results are the same.
//!
//! - **Full factorial grid** with `L_j ≥ 1` levels per factor: `N = Π L_j` cases; case `i` is the
//!   mixed-radix number `i = Σ k_j Π_{l<j} L_l` (the first factor varies fastest), at
//!   `x_j = k_j / (L_j − 1)` (`½` for one level).
//! - **Halton sequence**, extensible and addressable by index: `x_j = φ_{b_j}(i + 1)` with the
//!   radical inverse `φ_b(n) = Σ a_k b^{−k−1}` of the base-`b` digits `a_k` of `n`, `b_j` the
//!   `j`-th prime. Unscrambled, so it needs no seed; index 0 is skipped (it is the origin). Its
//!   projections onto pairs of high bases correlate; for more than about ten factors prefer the
//!   Latin hypercube.
//! - **Sobol sequence**, extensible and addressable by index, Owen-scrambled from a seed:
//!   `x_j = S_j(i)`, the `j`-th coordinate of point `i` of the Sobol sequence with Joe and Kuo's
//!   direction numbers, index-shuffled and nested-uniform (Owen) scrambled by hashing (Burley,
//!   "Practical hash-based Owen scrambling", JCGT 2020; the `sobol_burley` crate). Its first `2^m`
//!   points are a `(t, m, d)`-net: every one-dimensional projection puts one point in each of
//!   the `2^m` equal intervals, and the points' discrepancy falls nearly as `1/N`, where Monte
//!   Carlo's falls as `1/√N`. Up to 2¹⁶ cases and 256 factors, seeds below 2³², each coordinate
//!   of 24 bits (the crate's `f32`), far finer than the `2^{−16}` spacing of its points.
//! - **Latin hypercube** of `N` cases: each factor's range is cut into `N` equal strata and
//!   every stratum holds exactly one case: `x_j = (π_j(i) + U_ij) / N` with `π_j` a random
//!   permutation of `0..N` and `U_ij` uniform in `[0, 1)`.
//! - **Monte Carlo**: `x_j = U_ij`, independent uniforms.
//!
//! Random numbers come from ChaCha20 (`rand_chacha`) keyed by the seed, one stream per factor
//! (the stream number) so that adding a factor leaves the others' numbers unchanged, read as
//! 53-bit fractions of the raw 64-bit words: `U = (w >> 11) 2⁻⁵³`. The permutations of the Latin
//! hypercube are Fisher–Yates shuffles with their own streams.

use rand_chacha::ChaCha20Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};

use crate::model::ModelInfo;

/// Why a design cannot be made or read.
#[derive(Debug, Clone, PartialEq)]
pub enum DesignError {
    /// No parameter has that name.
    UnknownParameter {
        /// The name given.
        name: String,
        /// The model's parameters.
        valid: Vec<String>,
    },
    /// The parameter declares no range and none was given.
    NoRange(String),
    /// A range that is not finite with `low < high`.
    BadRange {
        /// The factor.
        name: String,
        /// The range given.
        low: f64,
        /// The range given.
        high: f64,
    },
    /// A design without factors.
    NoFactors,
    /// A factor given twice.
    DuplicateFactor(String),
    /// A grid's level counts do not fit its factors.
    GridLevels {
        /// Number of factors.
        factors: usize,
        /// The level counts given.
        levels: Vec<usize>,
    },
    /// More factors than a Halton design has bases, or a Sobol design dimensions.
    TooManyFactors {
        /// The sampling (`Halton`, `Sobol`).
        sampling: &'static str,
        /// The most the sampling takes.
        max: usize,
        /// The number given.
        found: usize,
    },
    /// More cases than a Sobol design has points ([`MAX_SOBOL_CASES`]).
    TooManySobolCases(usize),
    /// A Sobol seed of more than 32 bits.
    SobolSeed(u64),
    /// No cases, or more than [`MAX_CASES`].
    CaseCount(u128),
    /// A case index outside the design.
    NoSuchCase {
        /// The index asked for.
        index: usize,
        /// The design's size.
        cases: usize,
    },
    /// A shard that does not exist.
    NoSuchShard {
        /// The shard asked for (0-based).
        shard: usize,
        /// The shard count.
        count: usize,
    },
}

impl std::fmt::Display for DesignError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            DesignError::UnknownParameter { name, valid } => write!(
                f,
                "no parameter is named `{name}`; the parameters are: {}",
                valid.join(", ")
            ),
            DesignError::NoRange(name) => write!(
                f,
                "the parameter `{name}` declares no range: declare one in the model file \
                 (`param {name} = … in [lo, hi]`) or give the factor's range"
            ),
            DesignError::BadRange { name, low, high } => write!(
                f,
                "the range of factor `{name}` must be finite with low < high, got [{low}, {high}]"
            ),
            DesignError::NoFactors => write!(f, "a design needs at least one factor"),
            DesignError::DuplicateFactor(name) => {
                write!(
                    f,
                    "the factor `{name}` is given twice; give each factor once"
                )
            }
            DesignError::GridLevels { factors, levels } => write!(
                f,
                "a grid needs one level count of at least 1 per factor: {factors} factors, levels \
                 {levels:?}"
            ),
            DesignError::TooManyFactors {
                sampling,
                max,
                found,
            } => write!(
                f,
                "a {sampling} design takes at most {max} factors, got {found}; use a Latin \
                 hypercube"
            ),
            DesignError::TooManySobolCases(n) => write!(
                f,
                "a Sobol design has at most {MAX_SOBOL_CASES} cases, got {n}; use a Halton design \
                 or a Latin hypercube for more"
            ),
            DesignError::SobolSeed(seed) => write!(
                f,
                "the seed of a Sobol design is from 0 to {}, got {seed}",
                u32::MAX
            ),
            DesignError::CaseCount(n) => write!(
                f,
                "a design has from 1 to {MAX_CASES} cases, this one would have {n}"
            ),
            DesignError::NoSuchCase { index, cases } => write!(
                f,
                "case {index} is not in the design, whose cases are 0 to {}",
                cases - 1
            ),
            DesignError::NoSuchShard { shard, count } => write!(
                f,
                "shard {shard} of {count} does not exist: the count must be at least 1 and the \
                 shard below it"
            ),
        }
    }
}

impl std::error::Error for DesignError {}

/// A parameter varied by a design, with its range (SI).
#[derive(Debug, Clone, PartialEq)]
pub struct Factor {
    /// The parameter's name.
    pub name: String,
    /// The lower end of its range (SI).
    pub low: f64,
    /// The upper end (SI).
    pub high: f64,
}

impl Factor {
    /// The factor `name` of `info` over the range its model file declares; an error names the
    /// parameters and says which have ranges.
    pub fn declared(info: &ModelInfo, name: &str) -> Result<Factor, DesignError> {
        let sym = info.params.iter().find(|s| s.name == name).ok_or_else(|| {
            DesignError::UnknownParameter {
                name: name.to_string(),
                valid: info.params.iter().map(|s| s.name.clone()).collect(),
            }
        })?;
        let (low, high) = sym
            .range
            .ok_or_else(|| DesignError::NoRange(name.to_string()))?;
        Factor::new(name, low, high)
    }

    /// The factor `name` over `[low, high]` (SI); the range must be finite with `low < high`.
    pub fn new(name: &str, low: f64, high: f64) -> Result<Factor, DesignError> {
        if !(low.is_finite() && high.is_finite() && low < high) {
            return Err(DesignError::BadRange {
                name: name.to_string(),
                low,
                high,
            });
        }
        Ok(Factor {
            name: name.to_string(),
            low,
            high,
        })
    }
}

/// How the cases of a design are placed in the unit cube (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub enum Sampling {
    /// A full factorial grid with these levels per factor.
    Grid(Vec<usize>),
    /// The first `count` points of the Halton sequence.
    Halton(usize),
    /// The first `count` points of the Sobol sequence scrambled by a seed.
    Sobol {
        /// Number of cases, at most [`MAX_SOBOL_CASES`].
        count: usize,
        /// The seed of the scrambling, below 2³².
        seed: u64,
    },
    /// A Latin hypercube of `count` cases from a seed.
    LatinHypercube {
        /// Number of cases.
        count: usize,
        /// The seed.
        seed: u64,
    },
    /// `count` independent uniform cases from a seed.
    MonteCarlo {
        /// Number of cases.
        count: usize,
        /// The seed.
        seed: u64,
    },
}

/// The most cases a design may have.
pub const MAX_CASES: usize = u32::MAX as usize;

/// The most cases a Sobol design may have: the length of the scrambled sequence.
pub const MAX_SOBOL_CASES: usize = 1 << 16;

/// The first 64 primes, the Halton bases.
const PRIMES: [u64; 64] = [
    2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53, 59, 61, 67, 71, 73, 79, 83, 89, 97,
    101, 103, 107, 109, 113, 127, 131, 137, 139, 149, 151, 157, 163, 167, 173, 179, 181, 191, 193,
    197, 199, 211, 223, 227, 229, 233, 239, 241, 251, 257, 263, 269, 271, 277, 281, 283, 293, 307,
    311,
];

/// A design: factors and a sampling, with the Latin hypercube's permutations drawn once.
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    factors: Vec<Factor>,
    sampling: Sampling,
    cases: usize,
    permutations: Vec<Vec<u32>>,
}

/// A uniform number in `[0, 1)` from a 64-bit word: its top 53 bits as a fraction.
pub(crate) fn unit(word: u64) -> f64 {
    (word >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// The generator of `seed` on `stream`, positioned at word `index`.
fn stream(seed: u64, stream: u64, index: u64) -> ChaCha20Rng {
    let mut key = [0u8; 32];
    key[..8].copy_from_slice(&seed.to_le_bytes());
    let mut rng = ChaCha20Rng::from_seed(key);
    rng.set_stream(stream);
    // Each 64-bit word is two 32-bit words of the keystream.
    rng.set_word_pos(u128::from(index) * 2);
    rng
}

/// `φ_b(n)`, the radical inverse of `n` in base `b`.
fn radical_inverse(mut n: u64, b: u64) -> f64 {
    let (mut x, mut scale) = (0.0, 1.0 / b as f64);
    while n > 0 {
        x += (n % b) as f64 * scale;
        n /= b;
        scale /= b as f64;
    }
    x
}

impl Design {
    /// The design of `factors` sampled by `sampling`.
    pub fn new(factors: Vec<Factor>, sampling: Sampling) -> Result<Design, DesignError> {
        if factors.is_empty() {
            return Err(DesignError::NoFactors);
        }
        for (i, f) in factors.iter().enumerate() {
            Factor::new(&f.name, f.low, f.high)?;
            if factors[..i].iter().any(|g| g.name == f.name) {
                return Err(DesignError::DuplicateFactor(f.name.clone()));
            }
        }
        let d = factors.len();
        let cases: u128 = match &sampling {
            Sampling::Grid(levels) => {
                if levels.len() != d || levels.contains(&0) {
                    return Err(DesignError::GridLevels {
                        factors: d,
                        levels: levels.clone(),
                    });
                }
                levels
                    .iter()
                    .try_fold(1u128, |n, &l| n.checked_mul(l as u128))
                    .unwrap_or(u128::MAX)
            }
            Sampling::Halton(count) => {
                if d > PRIMES.len() {
                    return Err(DesignError::TooManyFactors {
                        sampling: "Halton",
                        max: PRIMES.len(),
                        found: d,
                    });
                }
                *count as u128
            }
            Sampling::Sobol { count, seed } => {
                let max = sobol_burley::NUM_DIMENSIONS as usize;
                if d > max {
                    return Err(DesignError::TooManyFactors {
                        sampling: "Sobol",
                        max,
                        found: d,
                    });
                }
                if *count > MAX_SOBOL_CASES {
                    return Err(DesignError::TooManySobolCases(*count));
                }
                if u32::try_from(*seed).is_err() {
                    return Err(DesignError::SobolSeed(*seed));
                }
                *count as u128
            }
            Sampling::LatinHypercube { count, .. } | Sampling::MonteCarlo { count, .. } => {
                *count as u128
            }
        };
        if cases == 0 || cases > MAX_CASES as u128 {
            return Err(DesignError::CaseCount(cases));
        }
        let cases = cases as usize;
        let permutations = match sampling {
            Sampling::LatinHypercube { seed, .. } => (0..d)
                .map(|j| {
                    let mut rng = stream(seed, 2 * j as u64 + 1, 0);
                    let mut p: Vec<u32> = (0..cases as u32).collect();
                    for i in (1..cases).rev() {
                        let k = (unit(rng.next_u64()) * (i + 1) as f64) as usize;
                        p.swap(i, k.min(i));
                    }
                    p
                })
                .collect(),
            _ => Vec::new(),
        };
        Ok(Design {
            factors,
            sampling,
            cases,
            permutations,
        })
    }

    /// The factors.
    pub fn factors(&self) -> &[Factor] {
        &self.factors
    }

    /// The sampling.
    pub fn sampling(&self) -> &Sampling {
        &self.sampling
    }

    /// The number of cases.
    pub fn len(&self) -> usize {
        self.cases
    }

    /// `false`: a design has at least one case.
    pub fn is_empty(&self) -> bool {
        self.cases == 0
    }

    /// The point of case `index` in the unit cube.
    pub fn unit_point(&self, index: usize) -> Result<Vec<f64>, DesignError> {
        if index >= self.cases {
            return Err(DesignError::NoSuchCase {
                index,
                cases: self.cases,
            });
        }
        let d = self.factors.len();
        Ok(match &self.sampling {
            Sampling::Grid(levels) => {
                let mut rest = index;
                levels
                    .iter()
                    .map(|&l| {
                        let k = rest % l;
                        rest /= l;
                        if l == 1 {
                            0.5
                        } else {
                            k as f64 / (l - 1) as f64
                        }
                    })
                    .collect()
            }
            Sampling::Halton(_) => (0..d)
                .map(|j| radical_inverse(index as u64 + 1, PRIMES[j]))
                .collect(),
            // The bounds were checked by `Design::new`: index < 2¹⁶, d ≤ 256, seed < 2³².
            Sampling::Sobol { seed, .. } => (0..d)
                .map(|j| f64::from(sobol_burley::sample(index as u32, j as u32, *seed as u32)))
                .collect(),
            Sampling::LatinHypercube { seed, .. } => (0..d)
                .map(|j| {
                    let u = unit(stream(*seed, 2 * j as u64, index as u64).next_u64());
                    (f64::from(self.permutations[j][index]) + u) / self.cases as f64
                })
                .collect(),
            Sampling::MonteCarlo { seed, .. } => (0..d)
                .map(|j| unit(stream(*seed, j as u64, index as u64).next_u64()))
                .collect(),
        })
    }

    /// The factor values (SI) of case `index`, in the order of [`Design::factors`].
    pub fn case(&self, index: usize) -> Result<Vec<f64>, DesignError> {
        Ok(self
            .unit_point(index)?
            .iter()
            .zip(&self.factors)
            .map(|(x, f)| f.low + x * (f.high - f.low))
            .collect())
    }

    /// The case indices of shard `i` of `n` (0-based): the `i`-th of `n` contiguous, disjoint
    /// slices that together cover the design, their sizes differing by at most one.
    pub fn shard(&self, i: usize, n: usize) -> Result<std::ops::Range<usize>, DesignError> {
        if n == 0 || i >= n {
            return Err(DesignError::NoSuchShard { shard: i, count: n });
        }
        let start = |k: usize| (k as u128 * self.cases as u128 / n as u128) as usize;
        Ok(start(i)..start(i + 1))
    }
}
