//! Numeric tables: what the run writes as `tables/<case>/<name>.csv` and what the
//! analysis reads back.
//!
//! ```
//! use granular_observe::table::Table;
//! let mut t = Table::new(&["t", "mean", "stderr", "count"]);
//! t.push(vec![1.0, 0.25, f64::NAN, 3.0]);
//! let text = t.to_csv();
//! assert_eq!(text, "t,mean,stderr,count\n1,0.25,NaN,3\n");
//! let back = Table::from_csv(&text).unwrap();
//! assert_eq!(back.to_csv(), text); // NaN != NaN, so compare the text
//! ```

/// A table of numbers with named columns.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Table {
    /// Column names.
    pub columns: Vec<String>,
    /// Rows, each with one value per column.
    pub rows: Vec<Vec<f64>>,
}

/// A CSV text that is not a numeric table.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TableError {
    /// No header line.
    #[error("empty table (no header line)")]
    Empty,
    /// A row with the wrong number of fields.
    #[error("line {line}: {found} fields, header has {expected}")]
    Width {
        /// 1-based line number.
        line: usize,
        /// Fields found.
        found: usize,
        /// Fields expected.
        expected: usize,
    },
    /// A field that is not a number.
    #[error("line {line}: '{field}' is not a number")]
    NotANumber {
        /// 1-based line number.
        line: usize,
        /// The offending field.
        field: String,
    },
}

impl Table {
    /// An empty table with the given columns.
    #[must_use]
    pub fn new(columns: &[&str]) -> Self {
        Table {
            columns: columns.iter().map(|c| (*c).to_string()).collect(),
            rows: Vec::new(),
        }
    }

    /// Appends a row (must have one value per column).
    pub fn push(&mut self, row: Vec<f64>) {
        debug_assert_eq!(row.len(), self.columns.len());
        self.rows.push(row);
    }

    /// Index of a column by name.
    #[must_use]
    pub fn column_index(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }

    /// All values of a column by name.
    #[must_use]
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let i = self.column_index(name)?;
        Some(self.rows.iter().map(|r| r[i]).collect())
    }

    /// The CSV text: a header line, then one line per row. Numbers are written in
    /// Rust's shortest round-trip form, so reading them back gives the same bits.
    #[must_use]
    pub fn to_csv(&self) -> String {
        let mut out = self.columns.join(",");
        out.push('\n');
        for row in &self.rows {
            for (i, v) in row.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                out.push_str(&format_number(*v));
            }
            out.push('\n');
        }
        out
    }

    /// Parses the CSV text written by [`Table::to_csv`].
    pub fn from_csv(text: &str) -> Result<Self, TableError> {
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty());
        let (_, header) = lines.next().ok_or(TableError::Empty)?;
        let columns: Vec<String> = header.split(',').map(|c| c.trim().to_string()).collect();
        let mut rows = Vec::new();
        for (i, line) in lines {
            let fields: Vec<&str> = line.split(',').collect();
            if fields.len() != columns.len() {
                return Err(TableError::Width {
                    line: i + 1,
                    found: fields.len(),
                    expected: columns.len(),
                });
            }
            let row = fields
                .iter()
                .map(|f| {
                    let f = f.trim();
                    f.parse::<f64>().map_err(|_| TableError::NotANumber {
                        line: i + 1,
                        field: f.to_string(),
                    })
                })
                .collect::<Result<Vec<f64>, _>>()?;
            rows.push(row);
        }
        Ok(Table { columns, rows })
    }
}

/// Shortest round-trip text of a number; integers without a decimal point.
#[must_use]
pub fn format_number(v: f64) -> String {
    if v.is_nan() {
        "NaN".to_string()
    } else {
        format!("{v}")
    }
}
