//! Settings files: the raw settings as TOML, written atomically (temporary file + rename).

use std::path::Path;

use crate::settings::RawSettings;

/// Errors of settings files.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    #[error("{path}: cannot read the settings file: {source}")]
    Read {
        path: String,
        source: std::io::Error,
    },
    #[error("{path}: {message}")]
    Parse { path: String, message: String },
    #[error("{path}: cannot write the settings file: {source}")]
    Write {
        path: String,
        source: std::io::Error,
    },
}

/// Reads a settings file (unknown keys are errors).
pub fn load(path: &Path) -> Result<RawSettings, ConfigError> {
    let p = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
        path: p.clone(),
        source,
    })?;
    toml::from_str(&text).map_err(|e| ConfigError::Parse {
        path: p,
        message: e.to_string().trim().replace('\n', " "),
    })
}

/// Writes a settings file atomically.
pub fn save(path: &Path, raw: &RawSettings) -> Result<(), ConfigError> {
    let p = path.display().to_string();
    let text = toml::to_string_pretty(raw).map_err(|e| ConfigError::Parse {
        path: p.clone(),
        message: e.to_string(),
    })?;
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "idim.toml".into());
    let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
    let header = "# idim settings (written by the interface; every key is optional)\n";
    std::fs::write(&tmp, format!("{header}{text}")).map_err(|source| ConfigError::Write {
        path: p.clone(),
        source,
    })?;
    std::fs::rename(&tmp, path).map_err(|source| ConfigError::Write { path: p, source })
}
