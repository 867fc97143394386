//! Non-JSON representations: a small SVG plot writer and CSV.

pub mod csv;
pub mod svg;
pub mod sections_svg;
