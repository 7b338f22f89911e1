//! Reading a table of numbers from CSV text: a header naming the columns, then rows.
//!
//! Why one reader: the axis's data and a robot's data are both such tables, and a user's
//! logger writes them the same way whichever is read — a byte-order mark, `;` or tab as
//! the delimiter, quoted headers, a label or note column beside the numbers, a trailing
//! delimiter. The robot's first reader was a second, minimal parser that refused all of
//! these and took a duplicated column silently; both now read through this one.

/// What a row's field must hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Numbers {
    /// Anything `f64` parses (NaN and inf included: the caller's range check names them).
    Parsed,
    /// A finite number; anything else is refused with the line and the column.
    Finite,
}

/// The columns of a CSV table that were asked for, with each row's line number.
#[derive(Debug, Clone, PartialEq)]
pub struct NumericTable {
    /// The header's names, trimmed and unquoted, in order.
    pub names: Vec<String>,
    /// Column by column: the numbers of a column asked for, None for one left unread.
    pub columns: Vec<Option<Vec<f64>>>,
    /// The line number of each row read.
    pub line_numbers: Vec<usize>,
    /// The delimiter the header uses.
    pub delimiter: u8,
}

impl NumericTable {
    /// The numbers of column `name`, taken out of the table (None when it has none, or
    /// they were taken already).
    pub fn take(&mut self, name: &str) -> Option<Vec<f64>> {
        let j = self.names.iter().position(|n| n == name)?;
        self.columns[j].take()
    }

    /// The delimiter as a person reads it (`,`, `;`, `tab`).
    pub fn delimiter_name(&self) -> String {
        delimiter_name(self.delimiter)
    }
}

/// Reads `text` (a UTF-8 byte-order mark skipped; `#` lines are comments) as a table whose
/// columns `wanted` says are read; the others are left unread, whatever they hold. The
/// delimiter is the header's most frequent of `,`, `;` and tab. An error says what is
/// wrong, at which line and column: the header as `check_header` finds it (called before
/// any row is read, so that a file of another kind is named as such), a wanted column
/// named twice, a row of another length than the header (empty fields past it are
/// allowed), a field that is not a number.
pub fn read_numeric_table(
    text: &str,
    wanted: impl Fn(&str) -> bool,
    check_header: impl FnOnce(&[String]) -> Result<(), String>,
    numbers: Numbers,
) -> Result<NumericTable, String> {
    read_table(text, HeaderLine::First, wanted, check_header, numbers)
}

/// Reads `text` as [`read_numeric_table`] does, but from a file with no header: its columns
/// are named by their positions from 1 (`"1"`, `"2"`, …), as many as its first row has
/// fields, and `check_header` sees those names.
pub fn read_headerless_table(
    text: &str,
    wanted: impl Fn(&str) -> bool,
    check_header: impl FnOnce(&[String]) -> Result<(), String>,
    numbers: Numbers,
) -> Result<NumericTable, String> {
    read_table(text, HeaderLine::None, wanted, check_header, numbers)
}

/// Reads `text` as one number a line (`#` lines and blank ones skipped), sample by sample,
/// `per_sample` values a sample: the table whose column "p" holds the p-th value (from 1)
/// of every sample, for the columns `wanted` says. A line of more than one field, a number
/// that is not finite, or a count that is not whole samples is named.
pub fn read_sample_major(
    text: &str,
    per_sample: usize,
    wanted: impl Fn(&str) -> bool,
) -> Result<NumericTable, String> {
    if per_sample == 0 {
        return Err(
            "0 values a sample: expected 1 or more (one value a line, sample by sample)".into(),
        );
    }
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let names: Vec<String> = (1..=per_sample).map(|k| k.to_string()).collect();
    let mut values = Vec::new();
    let mut line_numbers = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let field = line.trim();
        if field.is_empty() || field.starts_with('#') {
            continue;
        }
        let value = field.parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| {
            format!("line {}: expected one finite number a line (the file holds one value a line, {per_sample} a sample), found `{}`", k + 1, crate::error::control_escaped(field))
        })?;
        if values.len() % per_sample == 0 {
            line_numbers.push(k + 1);
        }
        values.push(value);
    }
    if values.len() % per_sample != 0 {
        return Err(format!(
            "{} values: not a whole number of samples of {per_sample} values (one value a line, sample by sample)",
            values.len()
        ));
    }
    let columns = names
        .iter()
        .enumerate()
        .map(|(p, name)| {
            wanted(name).then(|| values.iter().skip(p).step_by(per_sample).copied().collect())
        })
        .collect();
    Ok(NumericTable {
        names,
        columns,
        line_numbers,
        delimiter: b',',
    })
}

/// Whether a table's first line names its columns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum HeaderLine {
    First,
    None,
}

fn read_table(
    text: &str,
    header_line: HeaderLine,
    wanted: impl Fn(&str) -> bool,
    check_header: impl FnOnce(&[String]) -> Result<(), String>,
    numbers: Numbers,
) -> Result<NumericTable, String> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let delimiter = detect_delimiter(text);
    let mut reader = csv::ReaderBuilder::new()
        .delimiter(delimiter)
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .flexible(true)
        .has_headers(header_line == HeaderLine::First)
        .from_reader(text.as_bytes());
    let (names, first_row) = match header_line {
        HeaderLine::First => (header_names(&mut reader)?, None),
        HeaderLine::None => positional_names(&mut reader)?,
    };
    check_header(&names)?;
    let read: Vec<bool> = names.iter().map(|n| wanted(n)).collect();
    check_no_wanted_twice(&names, &read)?;
    let mut columns: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    let mut line_numbers = Vec::new();
    for record in first_row.into_iter().map(Ok).chain(reader.records()) {
        let record = record.map_err(|e: csv::Error| {
            let line = e
                .position()
                .map_or(String::new(), |p| format!("line {}: ", p.line()));
            format!("{line}cannot read the row: {e}")
        })?;
        let line = record.position().map_or(0, |p| p.line() as usize);
        if record.iter().all(str::is_empty) {
            continue;
        }
        check_row_length(&record, (names.len(), header_line), line, delimiter)?;
        for (j, field) in record.iter().enumerate().take(names.len()) {
            if read[j] {
                columns[j].push(number(field, &names[j], line, numbers)?);
            }
        }
        line_numbers.push(line);
    }
    Ok(NumericTable {
        columns: columns
            .into_iter()
            .zip(&read)
            .map(|(c, &r)| r.then_some(c))
            .collect(),
        names,
        line_numbers,
        delimiter,
    })
}

/// The header's names.
fn header_names(reader: &mut csv::Reader<&[u8]>) -> Result<Vec<String>, String> {
    Ok(reader
        .headers()
        .map_err(|e| format!("cannot read the header: {e}"))?
        .iter()
        // A quoted name may hold a line break: escaped, so that an error naming it stays
        // on one line (no name a reader wants has one).
        .map(crate::error::control_escaped)
        .collect())
}

/// A headerless table's names, its positions "1" to the first row's field count, and that
/// first row (which the names are not taken from, but counted on).
fn positional_names(
    reader: &mut csv::Reader<&[u8]>,
) -> Result<(Vec<String>, Option<csv::StringRecord>), String> {
    for record in reader.records() {
        let record = record.map_err(|e| format!("cannot read the first row: {e}"))?;
        if !record.iter().all(str::is_empty) {
            let names = (1..=record.len()).map(|k| k.to_string()).collect();
            return Ok((names, Some(record)));
        }
    }
    Ok((Vec::new(), None))
}

/// A column that is read may be named once only: which of two would be meant?
fn check_no_wanted_twice(names: &[String], read: &[bool]) -> Result<(), String> {
    match names
        .iter()
        .enumerate()
        .find(|(j, n)| read[*j] && names[..*j].contains(n))
    {
        Some((j, name)) => Err(format!(
            "column `{name}` appears twice in the header (columns {} and {})",
            names.iter().position(|n| n == name).unwrap_or(0) + 1,
            j + 1
        )),
        None => Ok(()),
    }
}

/// A row has the header's fields (a trailing delimiter's empty fields allowed).
fn check_row_length(
    record: &csv::StringRecord,
    (fields, header_line): (usize, HeaderLine),
    line: usize,
    delimiter: u8,
) -> Result<(), String> {
    let extra_empty = record.len() > fields && record.iter().skip(fields).all(str::is_empty);
    if record.len() == fields || extra_empty {
        return Ok(());
    }
    Err(format!(
        "line {line}: {} fields, expected {fields} as in the {} (delimiter `{}`)",
        record.len(),
        match header_line {
            HeaderLine::First => "header",
            HeaderLine::None => "first row",
        },
        delimiter_name(delimiter)
    ))
}

fn number(field: &str, name: &str, line: usize, numbers: Numbers) -> Result<f64, String> {
    match (field.parse::<f64>(), numbers) {
        (Ok(v), Numbers::Parsed) => Ok(v),
        (Ok(v), Numbers::Finite) if v.is_finite() => Ok(v),
        (_, Numbers::Finite) => Err(format!(
            "line {line}, column `{name}`: expected a finite number, found `{field}`"
        )),
        (Err(_), Numbers::Parsed) => Err(format!(
            "line {line}, column `{name}`: `{field}` is not a number"
        )),
    }
}

/// The delimiter of the first line that is not a comment: the most frequent of `,`, `;`
/// and tab (a comma if none).
fn detect_delimiter(text: &str) -> u8 {
    let header = text
        .lines()
        .map(str::trim)
        .find(|l| !l.is_empty() && !l.starts_with('#'))
        .unwrap_or("");
    [b',', b';', b'\t']
        .into_iter()
        .max_by_key(|d| (header.bytes().filter(|b| b == d).count(), *d == b','))
        .unwrap_or(b',')
}

fn delimiter_name(delimiter: u8) -> String {
    match delimiter {
        b'\t' => "tab".into(),
        d => (d as char).to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_value_a_line_is_read_sample_by_sample() {
        let text = "# q1 q2 q3 per sample\n1\n2\n3\n\n4\n5\n6\n";
        let mut table = read_sample_major(text, 3, |n| n != "2").unwrap();
        assert_eq!(table.take("1"), Some(vec![1.0, 4.0]));
        assert_eq!(table.take("3"), Some(vec![3.0, 6.0]));
        assert_eq!(table.take("2"), None);
        assert_eq!(table.line_numbers, [2, 6]);
        let error = read_sample_major("1\n2\n3\n4\n", 3, |_| true).unwrap_err();
        assert!(
            error.starts_with("4 values: not a whole number of samples of 3"),
            "{error}"
        );
        let error = read_sample_major("1\n", 0, |_| true).unwrap_err();
        assert!(error.starts_with("0 values a sample"), "{error}");
        let error = read_sample_major("1\n2,3\n", 2, |_| true).unwrap_err();
        assert!(
            error.starts_with("line 2: expected one finite number a line"),
            "{error}"
        );
    }

    #[test]
    fn a_headerless_table_names_its_columns_by_position() {
        let text = "# logged\n1.5;2;3\n4;5;6\n7;8\n";
        let wanted = |n: &str| n == "3" || n == "1";
        let error = read_headerless_table(text, wanted, |_| Ok(()), Numbers::Finite).unwrap_err();
        assert_eq!(
            error,
            "line 4: 2 fields, expected 3 as in the first row (delimiter `;`)"
        );
        let text = "1.5;2;3\n4;5;6\n";
        let mut table = read_headerless_table(text, wanted, |_| Ok(()), Numbers::Finite).unwrap();
        assert_eq!(table.names, ["1", "2", "3"]);
        assert_eq!(table.take("1"), Some(vec![1.5, 4.0]));
        assert_eq!(table.take("3"), Some(vec![3.0, 6.0]));
        assert_eq!(table.line_numbers, [1, 2]);
    }

    fn wanted(name: &str) -> bool {
        matches!(name, "t" | "x")
    }

    #[test]
    fn what_loggers_write_is_read() {
        for text in [
            "\u{feff}t,x,label\n0,1,a\n1,2,b\n",
            "t;x;label\n0;1;a\n1;2;b\n",
            "t\tx\tlabel\n0\t1\ta\n1\t2\tb\n",
            "# a comment\n\"t\",\"x\",\"label\"\n0,1,\"a, quoted\"\n\n1,2,b,\n",
        ] {
            let mut table = read_numeric_table(text, wanted, |_| Ok(()), Numbers::Finite).unwrap();
            assert_eq!(table.take("t"), Some(vec![0.0, 1.0]), "{text:?}");
            assert_eq!(table.take("x"), Some(vec![1.0, 2.0]), "{text:?}");
            assert_eq!(table.take("label"), None, "{text:?}");
        }
    }

    #[test]
    fn mistakes_are_named_by_line_and_column() {
        for (text, numbers, expected) in [
            (
                "t,x,x\n0,1,2\n",
                Numbers::Finite,
                "column `x` appears twice in the header (columns 2 and 3)",
            ),
            (
                "t,x\n0,1\n1\n",
                Numbers::Finite,
                "line 3: 1 fields, expected 2 as in the header (delimiter `,`)",
            ),
            (
                "t;x\n0;nan\n",
                Numbers::Finite,
                "line 2, column `x`: expected a finite number, found `nan`",
            ),
            (
                "t,x\n0,one\n",
                Numbers::Parsed,
                "line 2, column `x`: `one` is not a number",
            ),
        ] {
            let error = read_numeric_table(text, wanted, |_| Ok(()), numbers).unwrap_err();
            assert_eq!(error, expected, "{text:?}");
        }
        let mut table = read_numeric_table(
            "t,x,note,note\n0,inf,a,b\n",
            wanted,
            |_| Ok(()),
            Numbers::Parsed,
        )
        .unwrap();
        assert_eq!(table.take("x"), Some(vec![f64::INFINITY]));
    }
}
