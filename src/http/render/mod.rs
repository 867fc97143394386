//! Non-JSON representations: a small SVG plot writer and CSV.

pub mod csv;
pub mod sections_svg;
pub mod svg;
