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
/// Largest tolerated deviation of a time step from the median step, relative.
pub const MAX_STEP_JITTER: f64 = 0.01;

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
                let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
                    path: path.to_path_buf(),
                    source,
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
    /// and scalars `kp`, `kv`, `gtau`.
    pub fn load_mat(path: &Path) -> Result<Self> {
        let file = std::fs::File::open(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let mat =
            matfile::MatFile::parse(std::io::BufReader::new(file)).map_err(|e| Error::Data {
                path: path.to_path_buf(),
                what: format!("not a readable MAT v5 file ({e:?})"),
            })?;
        let source = path.display().to_string();
        let vector = |name: &str| -> Result<Option<Vec<f64>>> {
            mat.find_by_name(name)
                .map(|a| {
                    mat_doubles(a).ok_or_else(|| {
                        bad(
                            &source,
                            format!("variable `{name}` is not a real numeric array"),
                        )
                    })
                })
                .transpose()
        };
        let required = |name: &str| -> Result<Vec<f64>> {
            vector(name)?.ok_or_else(|| {
                bad(
                    &source,
                    format!("variable `{name}` is missing (expected t, qm, qg, vir)"),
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

    /// Parses CSV text with a header naming the columns `t,qm,qg,vir` (any order, extra
    /// columns ignored, `pulses_N` optional). Lines starting with `#` are comments;
    /// `# kp = 160.18`, `# kv = …`, `# gtau = …` set the controller scalars.
    pub fn from_csv_str(source: &str, text: &str) -> Result<Self> {
        let mut scalars = FileScalars::default();
        let mut header: Option<(usize, Vec<String>)> = None;
        let mut columns: Vec<Vec<f64>> = Vec::new();
        let mut line_numbers = Vec::new();
        for (i, line) in text.lines().enumerate() {
            let lineno = i + 1;
            let line = line.trim();
            if line.is_empty() {
                continue;
            }
            if let Some(comment) = line.strip_prefix('#') {
                read_scalar_comment(source, lineno, comment, &mut scalars)?;
                continue;
            }
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            match &header {
                None => {
                    header = Some((lineno, fields.iter().map(|s| s.to_string()).collect()));
                    columns = vec![Vec::new(); fields.len()];
                }
                Some((_, names)) => {
                    if fields.len() != names.len() {
                        return Err(bad(
                            source,
                            format!(
                                "line {lineno}: {} fields, expected {} as in the header",
                                fields.len(),
                                names.len()
                            ),
                        ));
                    }
                    for (j, f) in fields.iter().enumerate() {
                        let v: f64 = f.parse().map_err(|_| {
                            bad(
                                source,
                                format!(
                                    "line {lineno}, column `{}`: `{f}` is not a number",
                                    names[j]
                                ),
                            )
                        })?;
                        columns[j].push(v);
                    }
                    line_numbers.push(lineno);
                }
            }
        }
        let Some((_, names)) = header else {
            return Err(bad(
                source,
                "no header line: expected `t,qm,qg,vir[,pulses_N]`",
            ));
        };
        let mut take = |name: &str| -> Option<Vec<f64>> {
            names
                .iter()
                .position(|n| n == name)
                .map(|j| std::mem::take(&mut columns[j]))
        };
        let mut required = |name: &str| -> Result<Vec<f64>> {
            take(name).ok_or_else(|| {
                bad(source, format!("column `{name}` is missing from the header (found: {}; expected t,qm,qg,vir)", names.join(",")))
            })
        };
        let raw = RawColumns {
            t: required("t")?,
            qm: required("qm")?,
            qg: required("qg")?,
            vir: required("vir")?,
            pulses: take("pulses_N"),
        };
        Self::validated(source.to_string(), raw, scalars, Rows::Csv(line_numbers))
    }

    fn validated(
        source: String,
        raw: RawColumns,
        scalars: FileScalars,
        rows: Rows,
    ) -> Result<Self> {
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
                    &source,
                    format!("column `{name}` has {} samples but `t` has {n}", col.len()),
                ));
            }
            if let Some(k) = col.iter().position(|v| !v.is_finite()) {
                return Err(bad(
                    &source,
                    format!(
                        "column `{name}`, {}: value {} is not finite",
                        rows.describe(k),
                        col[k]
                    ),
                ));
            }
        }
        if n < MIN_SAMPLES {
            return Err(bad(
                &source,
                format!("{n} samples; at least {MIN_SAMPLES} are needed"),
            ));
        }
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

fn mat_doubles(array: &matfile::Array) -> Option<Vec<f64>> {
    use matfile::NumericData as D;
    let v: Vec<f64> = match array.data() {
        D::Double { real, imag: None } => real.clone(),
        D::Single { real, imag: None } => real.iter().map(|&x| f64::from(x)).collect(),
        D::Int8 { real, imag: None } => real.iter().map(|&x| f64::from(x)).collect(),
        D::UInt8 { real, imag: None } => real.iter().map(|&x| f64::from(x)).collect(),
        D::Int16 { real, imag: None } => real.iter().map(|&x| f64::from(x)).collect(),
        D::UInt16 { real, imag: None } => real.iter().map(|&x| f64::from(x)).collect(),
        D::Int32 { real, imag: None } => real.iter().map(|&x| f64::from(x)).collect(),
        D::UInt32 { real, imag: None } => real.iter().map(|&x| f64::from(x)).collect(),
        _ => return None,
    };
    Some(v)
}
