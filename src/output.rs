//! Writing output files safely: through a temporary file in the same folder, renamed over
//! the target, and removed if anything fails, so that a failed write leaves nothing behind
//! and never a half-written file.

use std::io;
use std::path::Path;

/// Writes `bytes` to `path` atomically. The error is about `path`, never the temporary name.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "the path has no file name"))?
        .to_string_lossy();
    let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
    let result = std::fs::write(&tmp, bytes).and_then(|()| std::fs::rename(&tmp, path));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Refuses to write `out` when it is one of `inputs` (the same file under any name).
pub fn check_not_an_input(out: &Path, inputs: &[&Path]) -> io::Result<()> {
    let Ok(target) = out.canonicalize() else {
        return Ok(()); // it does not exist yet, so it is no input
    };
    for input in inputs {
        if input.canonicalize().is_ok_and(|p| p == target) {
            return Err(io::Error::new(
                io::ErrorKind::AlreadyExists,
                format!(
                    "{} is an input of this run ({}): refusing to overwrite it",
                    out.display(),
                    input.display()
                ),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_input_is_never_overwritten_and_a_failed_write_leaves_nothing() {
        let dir = std::env::temp_dir().join(format!("idim-output-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let input = dir.join("data.csv");
        std::fs::write(&input, "t,qm,qg,vir\n").unwrap();
        let same = dir.join(".").join("data.csv");
        assert!(check_not_an_input(&same, &[&input]).is_err());
        assert!(check_not_an_input(&dir.join("other.csv"), &[&input]).is_ok());
        // A write into a folder that does not exist fails and leaves no temporary file.
        let missing = dir.join("no-such-folder").join("x.csv");
        assert!(write_atomically(&missing, b"x").is_err());
        write_atomically(&dir.join("out.csv"), b"ok").unwrap();
        let names: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert!(names.iter().all(|n| !n.contains(".tmp")), "{names:?}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
