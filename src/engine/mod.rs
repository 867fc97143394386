//! The numerical engines: numbers only, no HTTP, no JSON, no async.
//!
//! * [`span`]: per-span wave parameters and the scaled basis of Table 1 (Eqs. 13-17);
//! * [`frequency`]: the dynamic flexibility form of the frequency equation and its mode count;
//! * [`global`]: the whole boundary system (Eq. 23), mode shapes and the mass inner product;
//! * [`modes`]: root finding, completeness, shapes, symmetry, groups;
//! * [`cutoff`]: the EN 1990 mode cut-off, max(30 Hz, 1.5 f1, f3).

pub mod cutoff;
pub mod frequency;
pub mod global;
pub mod modes;
pub mod progress;
pub mod quadrature;
pub mod response;
pub mod span;
pub mod statics;
pub mod study;
pub mod sweep;
pub mod trains;

pub use frequency::Symmetry;
pub use modes::{Mode, ModeLimit, ModesError, Spectrum, natural_modes};
