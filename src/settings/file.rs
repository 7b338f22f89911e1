//! Settings files: the raw settings as TOML, one key per setting of the table, read with the
//! same parsers as the flags and the knobs, and written atomically (temporary file + rename).

use std::path::Path;

use super::{RawSettings, SETTINGS, Value, spec};

/// Errors of settings files; each names the file.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    #[error("{path}: cannot read the settings file: {cause}")]
    Read { path: String, cause: std::io::Error },
    #[error("{path}: {message}")]
    Parse { path: String, message: String },
    #[error("{path}: cannot write the settings file: {cause}")]
    Write { path: String, cause: std::io::Error },
}

/// Reads a settings file: unknown keys and values of the wrong kind are errors that name
/// the file and the key.
pub fn load(path: &Path) -> Result<RawSettings, ConfigError> {
    let p = path.display().to_string();
    let text =
        crate::input::read_regular_text(path, crate::input::MAX_TEXT_BYTES).map_err(|cause| {
            ConfigError::Read {
                path: p.clone(),
                cause,
            }
        })?;
    parse(&text).map_err(|message| ConfigError::Parse { path: p, message })
}

/// Reads settings from TOML text.
pub fn parse(text: &str) -> Result<RawSettings, String> {
    let table: toml::Table =
        toml::from_str(text).map_err(|e| e.to_string().trim().replace('\n', " "))?;
    let mut raw = RawSettings::default();
    for (key, value) in &table {
        let spec = spec(key).ok_or_else(|| {
            let keys: Vec<&str> = SETTINGS.iter().map(|s| s.key).collect();
            format!("unknown key `{key}`; the keys are {}", keys.join(", "))
        })?;
        let text = toml_text(value).ok_or_else(|| {
            format!(
                "key `{key}`: expected {}, found {value}",
                spec.kind.expected()
            )
        })?;
        let v = spec.read(&text).map_err(|e| format!("key {e}"))?;
        (spec.set)(&mut raw, v);
    }
    Ok(raw)
}

/// A TOML value as the text the setting parsers read.
fn toml_text(value: &toml::Value) -> Option<String> {
    Some(match value {
        toml::Value::String(s) => s.clone(),
        toml::Value::Integer(i) => i.to_string(),
        toml::Value::Float(f) => format!("{f:?}"),
        toml::Value::Boolean(b) => b.to_string(),
        toml::Value::Array(items) => items
            .iter()
            .map(|v| match v {
                toml::Value::Integer(i) => Some(i.to_string()),
                toml::Value::Float(f) => Some(format!("{f:?}")),
                _ => None,
            })
            .collect::<Option<Vec<_>>>()?
            .join(","),
        _ => return None,
    })
}

/// The settings that are set, as TOML.
pub fn to_toml(raw: &RawSettings) -> String {
    let mut table = toml::Table::new();
    for spec in SETTINGS {
        if let Some(v) = (spec.get)(raw) {
            table.insert(spec.key.to_string(), toml_value(&v));
        }
    }
    toml::to_string_pretty(&table).expect("a table of plain values serialises")
}

/// The settings that are set, as the flags that give them (`--fq 60`, `--no-offset`), in
/// the table's order; each value reads back to the same value.
pub fn to_flags(raw: &RawSettings) -> Vec<String> {
    SETTINGS
        .iter()
        .filter_map(|spec| Some((spec, (spec.get)(raw)?)))
        .map(|(spec, v)| match v {
            Value::Switch(true) => format!("--{}", spec.flag),
            Value::Switch(false) => format!("--no-{}", spec.flag),
            v => format!("--{} {}", spec.flag, v.text()),
        })
        .collect()
}

fn toml_value(v: &Value) -> toml::Value {
    match v {
        Value::Number(x) => toml::Value::Float(*x),
        Value::Count(n) => toml::Value::Integer(*n as i64),
        Value::Switch(b) => toml::Value::Boolean(*b),
        Value::Choice(name) => toml::Value::String((*name).to_string()),
        Value::Numbers(v) => toml::Value::Array(v.iter().map(|x| toml::Value::Float(*x)).collect()),
        Value::Text(t) => toml::Value::String(t.clone()),
    }
}

/// Writes a settings file atomically.
pub fn save(path: &Path, raw: &RawSettings) -> Result<(), ConfigError> {
    let p = path.display().to_string();
    let header = "# idim settings (written by the interface; every key is optional)\n";
    crate::output::write_atomically(path, format!("{header}{}", to_toml(raw)).as_bytes())
        .map_err(|cause| ConfigError::Write { path: p, cause })
}

/// The settings of the file `file`, if any, overridden by `flags` (not yet validated).
pub fn with_flags(file: Option<&Path>, flags: &RawSettings) -> Result<RawSettings, ConfigError> {
    Ok(match file {
        Some(path) => load(path)?.overridden_by(flags),
        None => flags.clone(),
    })
}

/// The settings of a file overridden by those given on the command line, validated for a
/// data set sampled at `fs`. A value refused that came from the file (and not from a
/// flag) names the file and its key.
pub fn validated_with_flags(
    file: Option<&Path>,
    flags: &RawSettings,
    fs: f64,
    scalars: &crate::dataset::FileScalars,
) -> Result<(RawSettings, super::Settings), FileOrSettingError> {
    let from_file = match file {
        Some(path) => load(path)?,
        None => RawSettings::default(),
    };
    let raw = from_file.overridden_by(flags);
    match (raw.validate(fs, scalars), file) {
        (Ok(settings), _) => Ok((raw, settings)),
        (Err(e), Some(path)) => Err(blame_the_file(e, flags, &from_file, path)),
        (Err(e), None) => Err(e.into()),
    }
}

/// A settings file that cannot be read, or settings refused.
#[derive(Debug, thiserror::Error)]
pub enum FileOrSettingError {
    #[error(transparent)]
    File(#[from] ConfigError),
    #[error(transparent)]
    Setting(#[from] crate::error::Error),
}

/// A setting refused because of the value the settings file gave it (no flag set it)
/// names the file and the key.
pub fn blame_the_file(
    e: crate::error::Error,
    flags: &RawSettings,
    file: &RawSettings,
    path: &Path,
) -> FileOrSettingError {
    match e {
        crate::error::Error::Setting { name, what }
            if spec(name).is_some_and(|s| (s.get)(flags).is_none() && (s.get)(file).is_some()) =>
        {
            FileOrSettingError::File(ConfigError::Parse {
                path: path.display().to_string(),
                message: format!("key `{name}`: {what}"),
            })
        }
        other => FileOrSettingError::Setting(other),
    }
}
