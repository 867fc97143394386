//! Minimal CSV writing (RFC 4180 quoting), safe to open in a spreadsheet: a text cell that
//! would start a formula gets a leading `'` and is quoted (OWASP, "CSV Injection").

/// Whether a cell would be read as a formula by a spreadsheet: it starts with `=`, `+`, `-`,
/// `@`, a tab or a carriage return and is not a (finite) number.
pub fn is_formula(s: &str) -> bool {
    s.starts_with(['=', '+', '-', '@', '\t', '\r']) && !s.parse::<f64>().is_ok_and(f64::is_finite)
}

/// Quotes a field when needed; neutralises a formula.
pub fn field(s: &str) -> String {
    if is_formula(s) {
        return format!("\"'{}\"", s.replace('"', "\"\""));
    }
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Writes one row (CRLF-terminated) into `w`.
pub fn write_row<I: IntoIterator<Item = String>>(
    w: &mut dyn std::io::Write,
    cells: I,
) -> std::io::Result<()> {
    let line: Vec<String> = cells.into_iter().map(|c| field(&c)).collect();
    w.write_all(line.join(",").as_bytes())?;
    w.write_all(b"\r\n")
}

/// A CSV document built row by row.
#[derive(Debug, Default)]
pub struct Csv {
    out: String,
}

impl Csv {
    /// A document with a header row.
    pub fn with_header(cols: &[&str]) -> Self {
        let mut c = Csv::default();
        c.row(cols.iter().map(|s| s.to_string()));
        c
    }
    /// Appends a row.
    pub fn row<I: IntoIterator<Item = String>>(&mut self, cells: I) {
        let line: Vec<String> = cells.into_iter().map(|c| field(&c)).collect();
        self.out.push_str(&line.join(","));
        self.out.push_str("\r\n");
    }
    /// The text.
    pub fn finish(self) -> String {
        self.out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formulas_are_neutralised_and_numbers_kept() {
        assert_eq!(field("=HYPERLINK(\"x\")"), "\"'=HYPERLINK(\"\"x\"\")\"");
        assert_eq!(field("+1+2 train"), "\"'+1+2 train\"");
        assert_eq!(field("@SUM(A1)"), "\"'@SUM(A1)\"");
        assert_eq!(field("-x"), "\"'-x\"");
        assert_eq!(field("\tcmd"), "\"'\tcmd\"");
        assert_eq!(field("-inf"), "\"'-inf\"");
        for n in ["-1.5", "+2", "-3e-7", "0.25", "HSLM-A1"] {
            assert_eq!(field(n), n);
        }
        assert_eq!(field("a,b"), "\"a,b\"");
    }
}
