//! A record read as its logger wrote it: which file holds each signal, under which column
//! names, in which scale (`[record.q]`, `[record.tau]`, `[record.qg]`, `[record.t]` in the
//! robot description).
//!
//! Why: a measured log is rarely idim's own CSV. The Stäubli TX40's record is two files,
//! the motors' positions in one and their torques in the other, each with the columns
//! `Joint_1…Joint_6` and no time; another logger writes milliseconds, or currents that a
//! drive gain turns into torques. Described once, the record is read as it is, with no
//! conversion script: each signal's columns are taken from their file, scaled, and handed
//! to the same checks as idim's own columns (`q_<joint>`, `tau_<joint>`, …).
//!
//! ```toml
//! [record]
//! rate = 5000                               # the files have no time column
//! [record.q]
//! file = "pos_read_data.csv"                # in the data folder given on the command line;
//!                                           # no `file`: the data file given is read
//! columns = ["Joint_1", "Joint_2", "Joint_3", "Joint_4", "Joint_5", "Joint_6"]   # chain order
//! [record.tau]
//! file = "curr_data.csv"
//! columns = ["Joint_1", "Joint_2", "Joint_3", "Joint_4", "Joint_5", "Joint_6"]
//! scale = 1.0                               # or one per joint: a drive's current-to-torque gain
//! ```
//!
//! A file without a header gives its columns by position from 1 (`columns = [2, 3, 4]`,
//! `column = 1` for the time): every signal read from that file then does, since a file
//! either names its columns or does not.

use std::collections::BTreeMap;
use std::path::Path;

use serde::Deserialize;

use crate::error::{Error, Result};

/// One signal's columns as the description gives them.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSignal {
    file: Option<String>,
    columns: Vec<RawColumn>,
    scale: Option<RawScale>,
    /// The file holds one value a line, sample by sample, this many a sample; `columns`
    /// are then positions within a sample.
    values_per_sample: Option<i64>,
}

/// The time column as the description gives it.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawTime {
    file: Option<String>,
    column: RawColumn,
    scale: Option<f64>,
}

/// A column by its name in the file's header, or by its position from 1 in a file with
/// none.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub(crate) enum RawColumn {
    Position(i64),
    Name(String),
}

impl RawColumn {
    /// (the column's name, or its position's digits; whether it is a position), or what is
    /// wrong with it for `key`.
    fn checked(&self, key: &str) -> Result<(String, bool), String> {
        match self {
            RawColumn::Name(name) => Ok((name.clone(), false)),
            RawColumn::Position(p) if *p >= 1 => Ok((p.to_string(), true)),
            RawColumn::Position(p) => Err(format!(
                "{key}: expected a column name, or a position from 1 in a file without a header, found {p}"
            )),
        }
    }
}

/// One scale for every joint's column, or one each.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub(crate) enum RawScale {
    One(f64),
    Each(Vec<f64>),
}

/// The signals' sections of `[record]`.
#[derive(Debug, Default, Clone)]
pub(crate) struct RawLayout {
    pub t: Option<RawTime>,
    pub q: Option<RawSignal>,
    pub qg: Option<RawSignal>,
    pub tau: Option<RawSignal>,
}

/// Where one of idim's columns (`q_<joint>`, `t`, …) is in a record's files.
#[derive(Debug, Clone, PartialEq)]
pub struct ColumnSource {
    /// idim's name of the column.
    pub name: String,
    /// The file, relative to the data folder; None: the data file itself (the file given on
    /// the command line), so that one description reads any log of that layout.
    pub file: Option<String>,
    /// The column's name in that file, or its position from 1 (as digits) in a file with
    /// no header.
    pub column: String,
    pub by_position: bool,
    /// Some(K) when the file holds one value a line, K a sample (the column is then the
    /// position within a sample).
    pub per_sample: Option<usize>,
    /// What its values are multiplied by.
    pub scale: f64,
}

/// A record's layout: idim's columns and where each is read from.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordLayout {
    pub columns: Vec<ColumnSource>,
}

impl RawLayout {
    /// The layout for the moving `joints` (chain order), or None when the description
    /// names no files; the error names the section and what is wrong.
    pub(crate) fn checked(&self, joints: &[String]) -> Result<Option<RecordLayout>, String> {
        let (q, tau) = match (&self.q, &self.tau) {
            (None, None) if self.qg.is_none() && self.t.is_none() => return Ok(None),
            (Some(q), Some(tau)) => (q, tau),
            (None, _) => return Err("[record.q] is missing: a described record names the file and columns of the positions".into()),
            (_, None) => return Err("[record.tau] is missing: a described record names the file and columns of the efforts".into()),
        };
        let mut columns = Vec::new();
        if let Some(t) = &self.t {
            let scale = t.scale.unwrap_or(1.0);
            check_scale("[record.t] scale", scale)?;
            check_file("[record.t]", t.file.as_deref())?;
            let (column, by_position) = t.column.checked("[record.t] column")?;
            columns.push(ColumnSource {
                name: "t".into(),
                file: t.file.clone(),
                column,
                by_position,
                per_sample: None,
                scale,
            });
        }
        for (signal, raw) in [("q", Some(q)), ("qg", self.qg.as_ref()), ("tau", Some(tau))] {
            if let Some(raw) = raw {
                columns.extend(signal_columns(signal, raw, joints)?);
            }
        }
        check_one_kind_a_file(&columns)?;
        Ok(Some(RecordLayout { columns }))
    }
}

/// One signal's column for each joint.
fn signal_columns(
    signal: &str,
    raw: &RawSignal,
    joints: &[String],
) -> Result<Vec<ColumnSource>, String> {
    let section = format!("[record.{signal}]");
    check_file(&section, raw.file.as_deref())?;
    if raw.columns.len() != joints.len() {
        return Err(format!(
            "{section} columns: expected {} names (or positions), one per moving joint in the chain's order ({}), found {}",
            joints.len(),
            joints.join(", "),
            raw.columns.len()
        ));
    }
    let scales = match &raw.scale {
        None => vec![1.0; joints.len()],
        Some(RawScale::One(s)) => vec![*s; joints.len()],
        Some(RawScale::Each(each)) if each.len() == joints.len() => each.clone(),
        Some(RawScale::Each(each)) => {
            return Err(format!(
                "{section} scale: expected one number, or {} (one per joint), found {}",
                joints.len(),
                each.len()
            ));
        }
    };
    for s in &scales {
        check_scale(&format!("{section} scale"), *s)?;
    }
    let per_sample = values_per_sample(&section, raw)?;
    joints
        .iter()
        .zip(&raw.columns)
        .zip(scales)
        .map(|((joint, column), scale)| {
            let (column, by_position) = column.checked(&format!("{section} columns"))?;
            if let Some(k) = per_sample {
                let within = by_position && column.parse::<usize>().is_ok_and(|p| p <= k);
                if !within {
                    return Err(format!(
                        "{section} columns: with values_per_sample = {k}, expected positions from 1 to {k} within a sample, found {column}"
                    ));
                }
            }
            Ok(ColumnSource {
                name: format!("{signal}_{joint}"),
                file: raw.file.clone(),
                column,
                by_position,
                per_sample,
                scale,
            })
        })
        .collect()
}

/// A signal's `values_per_sample`, checked: at least 1 (and at most a million).
fn values_per_sample(section: &str, raw: &RawSignal) -> Result<Option<usize>, String> {
    match raw.values_per_sample {
        None => Ok(None),
        Some(k) if (1..=1_000_000).contains(&k) => Ok(Some(k as usize)),
        Some(k) => Err(format!(
            "{section} values_per_sample: expected the number of values a sample holds (1 or more), found {k}"
        )),
    }
}

/// Every column of one file by name, or every one by position (a file has a header or
/// not), and all with the same `values_per_sample`.
fn check_one_kind_a_file(columns: &[ColumnSource]) -> Result<(), String> {
    if let Some((other, c)) = same_file_differing(columns, |c| c.by_position) {
        let (named, placed) = if c.by_position {
            (other, c)
        } else {
            (c, other)
        };
        return Err(format!(
            "{}: {} is given by name (`{}`) and {} by position ({}): a file either has a header and its columns are named, or has none and they are given by position from 1",
            file_label(c),
            named.name,
            named.column,
            placed.name,
            placed.column
        ));
    }
    if let Some((other, c)) = same_file_differing(columns, |c| c.per_sample) {
        let per = |k: Option<usize>| k.map_or("none".to_string(), |k| k.to_string());
        return Err(format!(
            "{}: {} and {} read it with values_per_sample {} and {}: a file holds one layout",
            file_label(c),
            other.name,
            c.name,
            per(other.per_sample),
            per(c.per_sample)
        ));
    }
    Ok(())
}

/// The first column whose `key` differs from an earlier one's of the same file: (the
/// earlier, it).
fn same_file_differing<K: PartialEq>(
    columns: &[ColumnSource],
    key: impl Fn(&ColumnSource) -> K,
) -> Option<(&ColumnSource, &ColumnSource)> {
    columns.iter().enumerate().find_map(|(i, c)| {
        columns[..i]
            .iter()
            .find(|o| o.file == c.file && key(o) != key(c))
            .map(|o| (o, c))
    })
}

/// The file a column is read from, for a message.
fn file_label(c: &ColumnSource) -> String {
    c.file
        .as_deref()
        .map_or("the data file".to_string(), |f| format!("file {f:?}"))
}

fn check_scale(key: &str, scale: f64) -> Result<(), String> {
    if scale.is_finite() && scale != 0.0 && scale.abs() <= 1e12 {
        Ok(())
    } else {
        Err(format!(
            "{key}: expected a finite, non-zero number of magnitude at most 1e12, found {scale}"
        ))
    }
}

/// A record's file is named relative to the data folder (or not at all: the data file).
fn check_file(section: &str, file: Option<&str>) -> Result<(), String> {
    let Some(file) = file else {
        return Ok(());
    };
    if file.is_empty() || Path::new(file).is_absolute() {
        return Err(format!(
            "{section} file = {file:?}: expected a file name relative to the data folder given on the command line"
        ));
    }
    Ok(())
}

impl RecordLayout {
    /// Reads the layout's columns from their files under `data` (a folder, or one of the
    /// files, whose folder is taken; the signals that name no file are read from `data`
    /// itself): (idim's names, their scaled values).
    pub fn read(&self, data: &Path) -> Result<(Vec<String>, Vec<Vec<f64>>)> {
        let folder = if data.is_dir() {
            data.to_path_buf()
        } else {
            data.parent().unwrap_or(Path::new("")).to_path_buf()
        };
        let mut by_file: BTreeMap<Option<&str>, Vec<&ColumnSource>> = BTreeMap::new();
        for c in &self.columns {
            by_file.entry(c.file.as_deref()).or_default().push(c);
        }
        let mut names = Vec::new();
        let mut values = Vec::new();
        for (file, sources) in by_file {
            let path = match file {
                Some(file) => folder.join(file),
                None if data.is_dir() => {
                    return Err(Error::Data {
                        path: data.to_path_buf(),
                        what: format!(
                            "a folder, and the description's [record.{}] names no file: give the record's file as DATA, or `file = …` in the description",
                            sources[0].name.split('_').next().unwrap_or("q")
                        ),
                    });
                }
                None => data.to_path_buf(),
            };
            let mut table = read_columns(&path, &sources)?;
            for source in sources {
                let column = table.take(&source.column).unwrap_or_default();
                names.push(source.name.clone());
                values.push(column.iter().map(|v| v * source.scale).collect());
            }
        }
        Ok((names, values))
    }

    /// The files the layout reads, each once, in the order first named (None: the data
    /// file itself).
    pub fn files(&self) -> Vec<Option<&str>> {
        let mut files: Vec<Option<&str>> = Vec::new();
        for c in &self.columns {
            if !files.contains(&c.file.as_deref()) {
                files.push(c.file.as_deref());
            }
        }
        files
    }
}

/// The named columns of one CSV file.
fn read_columns(path: &Path, sources: &[&ColumnSource]) -> Result<crate::csv_table::NumericTable> {
    let bad = |what: String| Error::Data {
        path: path.to_path_buf(),
        what,
    };
    // One file's column given for two signals is a slip of the description.
    for (i, s) in sources.iter().enumerate() {
        if sources[..i].iter().any(|o| o.column == s.column) {
            return Err(bad(format!(
                "column `{}` is named for both {} and {}: each signal has its own column",
                s.column,
                sources[..i]
                    .iter()
                    .find(|o| o.column == s.column)
                    .map_or("", |o| o.name.as_str()),
                s.name
            )));
        }
    }
    let bytes = crate::dataset::read_bounded(path)?;
    let text = String::from_utf8(bytes).map_err(|e| {
        bad(format!(
            "not UTF-8 text at byte {} (expected CSV)",
            e.utf8_error().valid_up_to()
        ))
    })?;
    let wanted: Vec<&str> = sources.iter().map(|s| s.column.as_str()).collect();
    let by_position = sources.first().is_some_and(|s| s.by_position);
    let check = |names: &[String]| match sources.iter().find(|s| !names.contains(&s.column)) {
        Some(s) if by_position => Err(format!(
            "no column {} (the description's [record] gives it for {}): the first row has {} fields",
            s.column,
            s.name,
            names.len()
        )),
        Some(s) => Err(format!(
            "no column `{}` (the description's [record] names it); the header has {}",
            s.column,
            names.join(", ")
        )),
        None => Ok(()),
    };
    let is_wanted = |name: &str| wanted.contains(&name);
    let finite = crate::csv_table::Numbers::Finite;
    if let Some(k) = sources.first().and_then(|s| s.per_sample) {
        crate::csv_table::read_sample_major(&text, k, is_wanted)
    } else if by_position {
        crate::csv_table::read_headerless_table(&text, is_wanted, check, finite)
    } else {
        crate::csv_table::read_numeric_table(&text, is_wanted, check, finite)
    }
    .map_err(bad)
}
