//! Reading numeric CSV tables tolerantly ([`Table`]: unparsable cells are
//! NaN, rows of the wrong length are skipped), as the plots and campaign
//! reports read a run's `timeseries.csv` and `msd.csv`. (The fit's strict
//! reader, which reports every bad row with its line, is
//! [`crate::fit_report::read_csv_columns`].)

/// A numeric CSV table (header line, then rows; unparsable cells are NaN).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    /// Column names.
    pub columns: Vec<String>,
    /// Rows with exactly `columns.len()` values.
    pub rows: Vec<Vec<f64>>,
}

impl Table {
    /// Parse CSV text; rows of the wrong length are skipped.
    pub fn parse(text: &str) -> Table {
        let mut lines = text.lines();
        let columns: Vec<String> = lines
            .next()
            .map(|h| h.split(',').map(|c| c.trim().to_string()).collect())
            .unwrap_or_default();
        let rows = lines
            .filter(|l| !l.trim().is_empty())
            .map(|l| {
                l.split(',')
                    .map(|v| v.trim().parse::<f64>().unwrap_or(f64::NAN))
                    .collect::<Vec<_>>()
            })
            .filter(|r| r.len() == columns.len())
            .collect();
        Table { columns, rows }
    }

    /// The values of column `name`, if present.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let k = self.columns.iter().position(|c| c == name)?;
        Some(self.rows.iter().map(|r| r[k]).collect())
    }

    /// (x, y) pairs of two columns, if both are present.
    pub fn xy(&self, x: &str, y: &str) -> Option<Vec<(f64, f64)>> {
        Some(self.column(x)?.into_iter().zip(self.column(y)?).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_parsing_tolerates_garbage() {
        let t = Table::parse("a,b\n1,2\n3\nx,4\n\n");
        assert_eq!(t.rows.len(), 2);
        assert_eq!(t.column("a").map(|v| v[0]), Some(1.0));
        assert!(t.column("a").unwrap()[1].is_nan());
        assert_eq!(t.column("c"), None);
        assert_eq!(Table::parse(""), Table::default());
    }
}
