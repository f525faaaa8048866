//! `report.md`: the evaluation's measured numbers, figure by figure, as Markdown. Every
//! number in it is computed by this run; the paper's published values appear only in
//! columns or sentences marked "PG07".

use std::fmt::Write as _;

/// A Markdown document being written.
#[derive(Debug, Default, Clone)]
pub struct Report {
    text: String,
    /// Every measured number written through [`Report::value`] / tables, for the finiteness
    /// check of the figure test and the summary on stderr.
    values: Vec<(String, f64)>,
    /// The image files referenced, in order.
    images: Vec<String>,
}

/// A number with the precision that suits it: 4 significant digits, scientific notation
/// outside `[1e-3, 1e5)`.
#[must_use]
pub fn num(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e5).contains(&a) {
        format!("{v:.3e}")
    } else {
        let digits = if a >= 100.0 {
            1
        } else if a >= 1.0 {
            3
        } else {
            4
        };
        format!("{v:.digits$}")
    }
}

/// A percentage of a fraction, 4 significant digits.
#[must_use]
pub fn percent(fraction: f64) -> String {
    format!("{}%", num(100.0 * fraction))
}

impl Report {
    /// A report titled `title`.
    #[must_use]
    pub fn new(title: &str) -> Self {
        let mut r = Self::default();
        let _ = writeln!(r.text, "# {title}\n");
        r
    }

    /// A section heading.
    pub fn section(&mut self, title: &str) {
        let _ = writeln!(self.text, "\n## {title}\n");
    }

    /// A paragraph of text.
    pub fn paragraph(&mut self, text: &str) {
        let _ = writeln!(self.text, "{text}\n");
    }

    /// An image reference (relative path).
    pub fn image(&mut self, alt: &str, file: &str) {
        let _ = writeln!(self.text, "![{alt}]({file})\n");
        self.images.push(file.to_owned());
    }

    /// Records a measured value under `name` and returns it formatted.
    pub fn value(&mut self, name: &str, v: f64) -> String {
        self.values.push((name.to_owned(), v));
        num(v)
    }

    /// Records a measured fraction and returns it as a percentage.
    pub fn value_percent(&mut self, name: &str, fraction: f64) -> String {
        self.values.push((name.to_owned(), fraction));
        percent(fraction)
    }

    /// A table; cells are already formatted (record their values with [`Self::value`]).
    pub fn table(&mut self, header: &[&str], rows: &[Vec<String>]) {
        let _ = writeln!(self.text, "| {} |", header.join(" | "));
        let _ = writeln!(self.text, "|{}|", header.iter().map(|_| "---").collect::<Vec<_>>().join("|"));
        for row in rows {
            let _ = writeln!(self.text, "| {} |", row.join(" | "));
        }
        self.text.push('\n');
    }

    /// The Markdown text.
    #[must_use]
    pub fn text(&self) -> &str {
        &self.text
    }

    /// Every image file referenced.
    #[must_use]
    pub fn images(&self) -> &[String] {
        &self.images
    }

    /// Every recorded value.
    #[must_use]
    pub fn values(&self) -> &[(String, f64)] {
        &self.values
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_keep_four_significant_digits() {
        assert_eq!(num(0.000_016), "1.600e-5");
        assert_eq!(num(0.123_456), "0.1235");
        assert_eq!(num(12.345_6), "12.346");
        assert_eq!(num(1234.5), "1234.5");
        assert_eq!(percent(0.000_001_6), "1.600e-4%");
    }

    #[test]
    fn tables_and_values_are_recorded() {
        let mut r = Report::new("t");
        let v = r.value("x", 2.0);
        r.table(&["a", "b"], &[vec![v, "y".into()]]);
        assert!(r.text().contains("| a | b |\n|---|---|\n| 2.000 | y |"));
        assert_eq!(r.values(), &[("x".to_owned(), 2.0)]);
    }
}
