//! Minimal CSV writing (RFC 4180 quoting).

/// Quotes a field when needed.
pub fn field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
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
