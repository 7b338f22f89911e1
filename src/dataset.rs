//! Recorded (or simulated) test-bench data: loading `.mat` and `.csv` files and validating
//! them once, so every later stage can trust the series it is given.
//!
//! A data set holds the measured position `qm`, the reference `qg`, the controller output
//! `vir` (volts; force = `gtau·vir`), the time `t` and, for the EMPS pulse experiment, the
//! extra input `pulses_N`. Controller scalars (`kp`, `kv`, `gtau`) found in the file become
//! the defaults of the identification settings.

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::error::{Error, Result};

/// Fewest samples a data set may have.
pub const MIN_SAMPLES: usize = 300;
/// Largest magnitude of a recorded value (s, m, V); Unix time in seconds is within it.
pub const MAX_ABS_VALUE: f64 = 1e12;
/// Largest data file read, bytes.
pub const MAX_FILE_BYTES: u64 = 1 << 30;
/// Most samples a data set may have (10⁷: 2.8 hours at 1 kHz), checked before the analysis.
pub const MAX_SAMPLES: usize = 10_000_000;
/// Largest tolerated deviation of a time step from the median step, relative.
pub const MAX_STEP_JITTER: f64 = 0.01;

/// The smallest controller output, V, that counts as a signal: a record whose `vir` never
/// reaches it carries no force (one stray 1e-300 would otherwise pass and give NaN).
pub const MIN_VIR: f64 = 1e-9;

/// Controller scalars stored in a data file.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct FileScalars {
    pub kp: Option<f64>,
    pub kv: Option<f64>,
    pub gtau: Option<f64>,
}

/// A validated data set.
#[derive(Debug, Clone, Serialize)]
pub struct Dataset {
    /// Where it came from (a path, or a name for embedded data).
    pub source: String,
    #[serde(skip)]
    pub t: Vec<f64>,
    #[serde(skip)]
    pub qm: Vec<f64>,
    #[serde(skip)]
    pub qg: Vec<f64>,
    #[serde(skip)]
    pub vir: Vec<f64>,
    #[serde(skip)]
    pub pulses: Option<Vec<f64>>,
    pub scalars: FileScalars,
    /// Mean sampling period (span of `t` over its intervals), s.
    pub ts: f64,
    /// Largest |Δt − ts|, s.
    pub ts_jitter: f64,
}

impl Dataset {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True when the data set has no samples (never, once validated).
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Sampling rate, Hz.
    pub fn sample_rate(&self) -> f64 {
        1.0 / self.ts
    }

    /// Loads a `.mat` (MAT v5) or `.csv` file, chosen by extension.
    pub fn load(path: &Path) -> Result<Self> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("mat") => Self::load_mat(path),
            Some("csv") | Some("txt") => {
                let bytes = read_bounded(path)?;
                let text = String::from_utf8(bytes).map_err(|e| {
                    bad(
                        &path.display().to_string(),
                        format!(
                            "not UTF-8 text (byte {} is not)",
                            e.utf8_error().valid_up_to()
                        ),
                    )
                })?;
                Self::from_csv_str(&path.display().to_string(), &text)
            }
            _ => Err(Error::Data {
                path: path.to_path_buf(),
                what: "unknown file type: expected a .mat (MAT v5) or .csv file".into(),
            }),
        }
    }

    /// Reads a MAT v5 file with vectors `t`, `qm`, `qg`, `vir` (and optionally `pulses_N`)
    /// and scalars `kp`, `kv`, `gtau`; any numeric class is read as numbers.
    pub fn load_mat(path: &Path) -> Result<Self> {
        let source = path.display().to_string();
        let bytes = read_bounded(path)?;
        let variables = crate::matv5::read(&bytes).map_err(|e| bad(&source, e))?;
        let found: Vec<&str> = variables.iter().map(|v| v.name.as_str()).collect();
        let vector = |name: &str| -> Result<Option<Vec<f64>>> {
            let Some(v) = variables.iter().find(|v| v.name == name) else {
                return Ok(None);
            };
            if v.dims.iter().filter(|d| **d > 1).count() > 1 {
                let dims: Vec<String> = v.dims.iter().map(|d| d.to_string()).collect();
                return Err(bad(
                    &source,
                    format!(
                        "variable `{name}` is a {} matrix; expected a vector",
                        dims.join("×")
                    ),
                ));
            }
            match &v.contents {
                crate::matv5::Contents::Numbers(x) => Ok(Some(x.clone())),
                crate::matv5::Contents::Text(t) => Err(bad(
                    &source,
                    format!(
                        "variable `{name}` is text (`{}`); expected numbers",
                        t.chars().take(20).collect::<String>()
                    ),
                )),
                crate::matv5::Contents::Other(kind) => Err(bad(
                    &source,
                    format!("variable `{name}` is {kind}; expected a real numeric array"),
                )),
            }
        };
        let required =
            |name: &str| -> Result<Vec<f64>> {
                vector(name)?.ok_or_else(|| {
                bad(
                    &source,
                    format!(
                        "variable `{name}` is missing (expected t, qm, qg, vir; the file has: {})",
                        if found.is_empty() { "no variable".to_string() } else { found.join(", ") }
                    ),
                )
            })
            };
        let scalar = |name: &str| -> Result<Option<f64>> {
            match vector(name)? {
                None => Ok(None),
                Some(v) if v.len() == 1 => Ok(Some(v[0])),
                Some(v) => Err(bad(
                    &source,
                    format!(
                        "variable `{name}` should be a scalar, found {} values",
                        v.len()
                    ),
                )),
            }
        };
        let raw = RawColumns {
            t: required("t")?,
            qm: required("qm")?,
            qg: required("qg")?,
            vir: required("vir")?,
            pulses: vector("pulses_N")?,
        };
        let scalars = FileScalars {
            kp: scalar("kp")?,
            kv: scalar("kv")?,
            gtau: scalar("gtau")?,
        };
        Self::validated(source, raw, scalars, Rows::Mat)
    }

    /// Parses CSV text with a header naming the columns `t,qm,qg,vir` (any order, other
    /// columns ignored unread, `pulses_N` optional; a data column named twice is refused). The delimiter is `,`, `;` or a tab, whichever
    /// the header uses; fields may be quoted; a UTF-8 byte-order mark is skipped. Lines
    /// starting with `#` are comments; `# kp = 160.18`, `# kv = …`, `# gtau = …` before the
    /// header set the controller scalars (among the data they are refused).
    pub fn from_csv_str(source: &str, text: &str) -> Result<Self> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let scalars = header_scalars(source, text)?;
        let mut table = crate::csv_table::read_numeric_table(
            text,
            |name| DATA_COLUMNS.contains(&name),
            |names| match names.iter().all(|n| n.is_empty()) {
                true => Err("no header line: expected `t,qm,qg,vir[,pulses_N]`".into()),
                false => Ok(()),
            },
            crate::csv_table::Numbers::Parsed,
        )
        .map_err(|what| bad(source, what))?;
        let (names, delimiter) = (table.names.join(","), table.delimiter_name());
        let mut required = |name: &str| -> Result<Vec<f64>> {
            table.take(name).ok_or_else(|| {
                bad(source, format!(
                    "column `{name}` is missing from the header (found: {names}; expected t,qm,qg,vir, separated by `{delimiter}`)"
                ))
            })
        };
        let raw = RawColumns {
            t: required("t")?,
            qm: required("qm")?,
            qg: required("qg")?,
            vir: required("vir")?,
            pulses: table.take("pulses_N"),
        };
        let rows = Rows::Csv(std::mem::take(&mut table.line_numbers));
        Self::validated(source.to_string(), raw, scalars, rows)
    }

    fn validated(
        source: String,
        raw: RawColumns,
        scalars: FileScalars,
        rows: Rows,
    ) -> Result<Self> {
        let n = raw.t.len();
        check_columns(&source, &raw, &rows)?;
        if n < MIN_SAMPLES {
            return Err(bad(
                &source,
                format!("{n} samples; at least {MIN_SAMPLES} are needed"),
            ));
        }
        if n > MAX_SAMPLES {
            return Err(bad(
                &source,
                format!("{n} samples; at most {MAX_SAMPLES} are read (split the record)"),
            ));
        }
        check_excitation(&source, &raw)?;
        for (name, value) in [
            ("kp", scalars.kp),
            ("kv", scalars.kv),
            ("gtau", scalars.gtau),
        ] {
            if let Some(v) = value
                && !(v.is_finite() && v > 0.0)
            {
                return Err(bad(
                    &source,
                    format!("scalar `{name}` = {v}; expected a positive number"),
                ));
            }
        }
        let steps: Vec<f64> = raw.t.windows(2).map(|w| w[1] - w[0]).collect();
        if let Some(k) = steps.iter().position(|d| !(*d > 0.0)) {
            return Err(bad(
                &source,
                format!(
                    "column `t`, {}: time {} does not increase after {} (time must be strictly increasing)",
                    rows.describe(k + 1),
                    raw.t[k + 1],
                    raw.t[k]
                ),
            ));
        }
        // The mean step: the time grid's span over its intervals. (The median is biased by
        // the clock jitter: in DATA_EMPS it is 0.99998 ms for a 1 ms grid.)
        let ts = (raw.t[n - 1] - raw.t[0]) / (n - 1) as f64;
        let (k_worst, jitter) = steps
            .iter()
            .map(|d| (d - ts).abs())
            .enumerate()
            .fold((0, 0.0), |acc, (k, d)| if d > acc.1 { (k, d) } else { acc });
        if jitter > MAX_STEP_JITTER * ts {
            return Err(bad(
                &source,
                format!(
                    "column `t`, {}: time step {:.6e} s departs from the mean step {ts:.6e} s by more than {:.0} % \
                     (a near-constant sampling period is required)",
                    rows.describe(k_worst + 1),
                    steps[k_worst],
                    MAX_STEP_JITTER * 100.0
                ),
            ));
        }
        Ok(Dataset {
            source,
            t: raw.t,
            qm: raw.qm,
            qg: raw.qg,
            vir: raw.vir,
            pulses: raw.pulses,
            scalars,
            ts,
            ts_jitter: jitter,
        })
    }
}

/// Every column as long as `t`, finite and within range.
fn check_columns(source: &str, raw: &RawColumns, rows: &Rows) -> Result<()> {
    let n = raw.t.len();
    let named: [(&str, Option<&Vec<f64>>); 5] = [
        ("t", Some(&raw.t)),
        ("qm", Some(&raw.qm)),
        ("qg", Some(&raw.qg)),
        ("vir", Some(&raw.vir)),
        ("pulses_N", raw.pulses.as_ref()),
    ];
    for (name, col) in named.iter().filter_map(|(n, c)| c.map(|c| (*n, c))) {
        if col.len() != n {
            return Err(bad(
                source,
                format!("column `{name}` has {} samples but `t` has {n}", col.len()),
            ));
        }
        if let Some(k) = col
            .iter()
            .position(|v| v.is_finite() && v.abs() > MAX_ABS_VALUE)
        {
            return Err(bad(
                source,
                format!(
                    "column `{name}`, {}: value {:e} is out of range (|x| ≤ {MAX_ABS_VALUE:e} expected: are the units s, m and V?)",
                    rows.describe(k),
                    col[k]
                ),
            ));
        }
        if let Some(k) = col.iter().position(|v| !v.is_finite()) {
            return Err(bad(
                source,
                format!(
                    "column `{name}`, {}: value {} is not finite",
                    rows.describe(k),
                    col[k]
                ),
            ));
        }
    }
    Ok(())
}

/// A record from which nothing can be identified is refused with what is wrong with it.
fn check_excitation(source: &str, raw: &RawColumns) -> Result<()> {
    let range = |v: &[f64]| {
        let (lo, hi) = v
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(*x), b.max(*x))
            });
        hi - lo
    };
    if range(&raw.qm) == 0.0 {
        return Err(bad(
            source,
            "column `qm` never changes: the axis does not move, so nothing can be identified",
        ));
    }
    if raw.vir.iter().all(|v| !(v.abs() >= MIN_VIR)) {
        return Err(bad(
            source,
            format!(
                "column `vir` is zero everywhere (never {MIN_VIR:e} V or more): without the \
                 controller output there is no force to identify the parameters from"
            ),
        ));
    }
    Ok(())
}

struct RawColumns {
    t: Vec<f64>,
    qm: Vec<f64>,
    qg: Vec<f64>,
    vir: Vec<f64>,
    pulses: Option<Vec<f64>>,
}

/// How to name a sample in an error: a CSV line number or a MAT row index.
enum Rows {
    Mat,
    Csv(Vec<usize>),
}

impl Rows {
    fn describe(&self, k: usize) -> String {
        match self {
            Rows::Mat => format!("row {} (1-based)", k + 1),
            Rows::Csv(lines) => format!("line {}", lines[k]),
        }
    }
}

/// The columns idim reads; any other column of a CSV file is ignored unread.
const DATA_COLUMNS: [&str; 5] = ["t", "qm", "qg", "vir", "pulses_N"];

/// The controller scalars of the comments before the header (`# kp = 160.18`). A scalar
/// comment among the data is an error: it would silently change a gain of the whole record.
fn header_scalars(source: &str, text: &str) -> Result<FileScalars> {
    let mut scalars = FileScalars::default();
    let mut in_header = true;
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        match line.strip_prefix('#') {
            Some(comment) if in_header => {
                read_scalar_comment(source, i + 1, comment, &mut scalars)?
            }
            Some(comment) => {
                let mut probe = FileScalars::default();
                read_scalar_comment(source, i + 1, comment, &mut probe)?;
                if probe != FileScalars::default() {
                    return Err(bad(
                        source,
                        format!(
                            "line {}: `{line}` comes after the header: the controller scalars \
                             are read from comments before the header line; move it there",
                            i + 1
                        ),
                    ));
                }
            }
            None if !line.is_empty() => in_header = false,
            None => {}
        }
    }
    Ok(scalars)
}

/// The bytes of a data file, refused before reading when it is larger than any data set.
pub(crate) fn read_bounded(path: &Path) -> Result<Vec<u8>> {
    let io = |cause| Error::Io {
        path: path.to_path_buf(),
        cause,
    };
    // A missing file keeps its plain I/O error; what is there but cannot be data (a device,
    // a FIFO, a folder, too many bytes) is a data error naming the file.
    crate::input::read_regular(path, MAX_FILE_BYTES).map_err(|e| match e.kind() {
        std::io::ErrorKind::InvalidInput => bad(&path.display().to_string(), e.to_string()),
        _ => io(e),
    })
}

fn bad(source: &str, what: impl Into<String>) -> Error {
    Error::Data {
        path: PathBuf::from(source),
        what: what.into(),
    }
}

fn read_scalar_comment(
    source: &str,
    lineno: usize,
    comment: &str,
    scalars: &mut FileScalars,
) -> Result<()> {
    let Some((key, value)) = comment.split_once('=') else {
        return Ok(());
    };
    let slot = match key.trim() {
        "kp" => &mut scalars.kp,
        "kv" => &mut scalars.kv,
        "gtau" => &mut scalars.gtau,
        _ => return Ok(()),
    };
    let value = value.trim();
    let v: f64 = value.parse().map_err(|_| {
        bad(
            source,
            format!(
                "line {lineno}: `{}` = `{value}` is not a number",
                key.trim()
            ),
        )
    })?;
    *slot = Some(v);
    Ok(())
}
