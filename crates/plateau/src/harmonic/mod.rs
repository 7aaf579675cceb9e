//! Discrete harmonic maps and their conjugates (Polthier §2.2–2.4).
//!
//! [`conjugate`] integrates the discrete Cauchy–Riemann equations (Definition 33) in both
//! directions, S_h → S*_h and S*_h → S_h (Theorem 37), and reports closedness defects and periods.

pub mod conjugate;

pub use conjugate::{conjugate_cr, conjugate_p1, CrConjugate, P1Conjugate};

use crate::mesh::FaceId;

/// Errors of harmonic-map computations.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum HarmonicError {
    /// A per-element array has the wrong length.
    #[error("{what}: expected {expected} values, got {got}")]
    DimensionMismatch {
        /// Which input.
        what: &'static str,
        /// The required length.
        expected: usize,
        /// The given length.
        got: usize,
    },
    /// An input value is NaN or infinite.
    #[error("{what}: entry {index} is not finite")]
    NonFinite {
        /// Which input.
        what: &'static str,
        /// Index of the first offending entry.
        index: usize,
    },
    /// A triangle has zero area, so its gradient and rotation J are undefined.
    #[error("{face} is degenerate (area {area:e}); J∇u is undefined there")]
    DegenerateFace {
        /// The face.
        face: FaceId,
        /// Its area.
        area: f64,
    },
}
