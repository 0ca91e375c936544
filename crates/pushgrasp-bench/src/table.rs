//! The suites' tables: a measurement's row written as Markdown and as CSV from the same
//! cells (each cell with its own format in each), and the header of a wide Markdown table
//! whose columns repeat per planner.

use std::fmt::Display;

/// One row of cells, each as shown in Markdown and as written in CSV (the CSV keeps more
/// digits: the README tables are generated from it).
#[derive(Default)]
pub struct Row {
    md: Vec<String>,
    csv: Vec<String>,
}

impl Row {
    /// A cell written the same in both.
    pub fn same(self, v: impl Display) -> Self {
        let s = v.to_string();
        self.cell(&s, s.clone())
    }

    /// A number with `md` decimals in Markdown and `csv` in CSV.
    pub fn num(self, v: f64, md: usize, csv: usize) -> Self {
        self.cell(format!("{v:.md$}"), format!("{v:.csv$}"))
    }

    /// A cell shown as `md` in Markdown and written as `csv` in CSV.
    pub fn cell(mut self, md: impl Display, csv: impl Display) -> Self {
        self.md.push(md.to_string());
        self.csv.push(csv.to_string());
        self
    }

    /// The Markdown row, `| a | b |`, with its newline.
    pub fn md(&self) -> String {
        format!("| {} |\n", self.md.join(" | "))
    }

    /// The CSV line, `a,b`, with its newline.
    pub fn csv(&self) -> String {
        format!("{}\n", self.csv.join(","))
    }
}

/// The header of a Markdown table with the `lead` columns, then for each of `groups` the
/// `per` columns named `column, group`; every column right-aligned.
pub fn grouped_header(lead: &[&str], groups: &[&str], per: &[&str]) -> String {
    let mut names: Vec<String> = lead.iter().map(|s| s.to_string()).collect();
    names.extend(groups.iter().flat_map(|g| per.iter().map(move |c| format!("{c}, {g}"))));
    format!("| {} |\n|{}\n", names.join(" | "), "---:|".repeat(names.len()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A row's formats (the push table's first cells), and the horizon header as the
    /// loops wrote it.
    #[test]
    fn rows_and_headers_read_as_the_suites_wrote_them() {
        let r = Row::default().same(50).num(1.23456, 2, 3).cell(format!("{:.0}x", 3.44), format!("{:.1}", 3.44));
        assert_eq!(r.md(), "| 50 | 1.23 | 3x |\n");
        assert_eq!(r.csv(), "50,1.235,3.4\n");
        assert_eq!(
            grouped_header(&["task", "N"], &["H = 1", "H = 2"], &["actions", "ms"]),
            "| task | N | actions, H = 1 | ms, H = 1 | actions, H = 2 | ms, H = 2 |\n|---:|---:|---:|---:|---:|---:|\n"
        );
    }
}
