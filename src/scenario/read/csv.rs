//! A small CSV reader for trajectories and load tables, keeping the line and column of every cell
//! so that a bad number is reported where it is written.
//!
//! The format is deliberately plain: comma-separated cells, surrounding whitespace ignored, no
//! quoting (names and numbers never need it); the first non-comment line is the header; blank
//! lines and lines starting with `#` are skipped; CRLF line ends and a UTF-8 byte-order mark are
//! accepted.

use crate::error::{Error, Result, SourcePos};
use std::path::{Path, PathBuf};

/// A parsed file: header and rows, every row as long as the header.
#[derive(Debug, Clone)]
pub struct Csv {
    pub file: PathBuf,
    pub header: Vec<Cell>,
    pub rows: Vec<Vec<Cell>>,
}

/// One cell's trimmed text and where it starts (1-based).
#[derive(Debug, Clone)]
pub struct Cell {
    pub text: String,
    pub line: u32,
    pub col: u32,
}

impl Csv {
    /// Read and split `file`. Problems with the shape (no header, an empty or repeated column
    /// name, a row of the wrong length) are errors at their position; cells are not yet numbers.
    pub fn parse(text: &str, file: &Path) -> Result<Csv> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut header: Option<Vec<Cell>> = None;
        let mut rows = Vec::new();
        for (k, raw) in text.split('\n').enumerate() {
            let line = k as u32 + 1;
            let raw = raw.strip_suffix('\r').unwrap_or(raw);
            let trimmed = raw.trim_start();
            if trimmed.is_empty() || trimmed.starts_with('#') {
                continue;
            }
            let cells = split_line(raw, line);
            match &header {
                None => {
                    check_header(&cells, file)?;
                    header = Some(cells);
                }
                Some(h) => {
                    if cells.len() != h.len() {
                        let (col, what) = if cells.len() > h.len() {
                            (cells[h.len()].col, "more")
                        } else {
                            (raw.chars().count() as u32 + 1, "fewer")
                        };
                        return Err(Error::input_at(
                            SourcePos::new(file, line, col),
                            format!(
                                "this row has {}, {what} than the {} columns of the header",
                                plural(cells.len(), "cell"),
                                h.len()
                            ),
                        ));
                    }
                    rows.push(cells);
                }
            }
        }
        let header = header.ok_or_else(|| {
            Error::input_at(
                SourcePos::new(file, 1, 1),
                "the file is empty: it needs a header line",
            )
        })?;
        Ok(Csv {
            file: file.to_path_buf(),
            header,
            rows,
        })
    }

    /// Index of the column named `name`.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|c| c.text == name)
    }

    /// The column names, for messages.
    pub fn names(&self) -> String {
        self.header
            .iter()
            .map(|c| c.text.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// Where `cell` is.
    pub fn pos(&self, cell: &Cell) -> SourcePos {
        SourcePos::new(&self.file, cell.line, cell.col)
    }

    /// An error at `cell`.
    pub fn error(&self, cell: &Cell, message: impl Into<String>) -> Error {
        Error::input_at(self.pos(cell), message)
    }

    /// The finite number in cell `col` of `row`.
    pub fn number(&self, row: &[Cell], col: usize) -> Result<f64> {
        let cell = &row[col];
        let column = &self.header[col].text;
        if cell.text.is_empty() {
            return Err(self.error(cell, format!("empty cell in column `{column}`")));
        }
        match cell.text.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            Ok(_) => Err(self.error(
                cell,
                format!(
                    "`{}` in column `{column}` is not a finite number",
                    cell.text
                ),
            )),
            Err(_) => Err(self.error(
                cell,
                format!("`{}` in column `{column}` is not a number", cell.text),
            )),
        }
    }
}

fn plural(n: usize, word: &str) -> String {
    if n == 1 {
        format!("1 {word}")
    } else {
        format!("{n} {word}s")
    }
}

fn split_line(raw: &str, line: u32) -> Vec<Cell> {
    let mut cells = Vec::new();
    let mut col = 1u32;
    for piece in raw.split(',') {
        let lead = piece.chars().take_while(|c| c.is_whitespace()).count() as u32;
        cells.push(Cell {
            text: piece.trim().to_string(),
            line,
            col: col + lead,
        });
        col += piece.chars().count() as u32 + 1;
    }
    cells
}

fn check_header(cells: &[Cell], file: &Path) -> Result<()> {
    let err = |c: &Cell, m: String| Error::input_at(SourcePos::new(file, c.line, c.col), m);
    for (k, c) in cells.iter().enumerate() {
        if c.text.is_empty() {
            return Err(err(
                c,
                format!("column {} of the header has no name", k + 1),
            ));
        }
        if let Some(first) = cells[..k].iter().find(|d| d.text == c.text) {
            return Err(err(
                c,
                format!(
                    "column `{}` appears twice in the header (also at column {})",
                    c.text, first.col
                ),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Csv> {
        Csv::parse(text, Path::new("t.csv"))
    }

    #[test]
    fn cells_keep_their_positions() {
        let c = parse("\u{feff}# comment\r\nx, y\r\n\r\n 1 ,2\r\n3,  4").unwrap();
        assert_eq!(c.names(), "x, y");
        assert_eq!((c.header[1].line, c.header[1].col), (2, 4));
        assert_eq!(c.rows.len(), 2);
        assert_eq!(
            (
                c.rows[0][0].text.as_str(),
                c.rows[0][0].line,
                c.rows[0][0].col
            ),
            ("1", 4, 2)
        );
        assert_eq!((c.rows[1][1].text.as_str(), c.rows[1][1].col), ("4", 5));
        assert_eq!(c.number(&c.rows[1], 1).unwrap(), 4.0);
        assert_eq!(c.column("y"), Some(1));
    }

    #[test]
    fn shape_errors_point_at_the_cell() {
        let e = parse("a,b\n1,2,3\n").unwrap_err().to_string();
        assert_eq!(
            e,
            "t.csv:2:5: this row has 3 cells, more than the 2 columns of the header"
        );
        let e = parse("a,b\n1\n").unwrap_err().to_string();
        assert_eq!(
            e,
            "t.csv:2:2: this row has 1 cell, fewer than the 2 columns of the header"
        );
        let e = parse("a,,b\n").unwrap_err().to_string();
        assert_eq!(e, "t.csv:1:3: column 2 of the header has no name");
        let e = parse("a,b,a\n").unwrap_err().to_string();
        assert_eq!(
            e,
            "t.csv:1:5: column `a` appears twice in the header (also at column 1)"
        );
        let e = parse("\n# only a comment\n").unwrap_err().to_string();
        assert_eq!(e, "t.csv:1:1: the file is empty: it needs a header line");
    }

    #[test]
    fn numbers_must_be_finite() {
        let c = parse("a,b\n1,x\n2,inf\n3,\n").unwrap();
        let e = c.number(&c.rows[0], 1).unwrap_err().to_string();
        assert_eq!(e, "t.csv:2:3: `x` in column `b` is not a number");
        let e = c.number(&c.rows[1], 1).unwrap_err().to_string();
        assert_eq!(e, "t.csv:3:3: `inf` in column `b` is not a finite number");
        let e = c.number(&c.rows[2], 1).unwrap_err().to_string();
        assert_eq!(e, "t.csv:4:3: empty cell in column `b`");
    }
}
