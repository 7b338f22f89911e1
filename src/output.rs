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

/// True when `a` and `b` name one file: the same device and inode on Unix, so that a hard
/// link, a symbolic link or another spelling of an input is seen as that input; elsewhere the
/// same canonical path. A path that does not exist names no file.
pub fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt as _;
        match (std::fs::metadata(a), std::fs::metadata(b)) {
            (Ok(x), Ok(y)) => x.dev() == y.dev() && x.ino() == y.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        matches!((a.canonicalize(), b.canonicalize()), (Ok(x), Ok(y)) if x == y)
    }
}

/// Refuses to write `out` when it is one of `inputs` (the same file under any name).
pub fn check_not_an_input(out: &Path, inputs: &[&Path]) -> io::Result<()> {
    match inputs.iter().find(|input| same_file(out, input)) {
        Some(input) => Err(io::Error::new(
            io::ErrorKind::AlreadyExists,
            format!(
                "{} is an input of this run ({}): refusing to overwrite it",
                out.display(),
                input.display()
            ),
        )),
        None => Ok(()),
    }
}

/// Writes an output file atomically unless it is one of the run's `inputs`.
pub fn write_output(out: &Path, bytes: &[u8], inputs: &[&Path]) -> io::Result<()> {
    check_not_an_input(out, inputs)?;
    write_atomically(out, bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_input_is_never_overwritten_and_a_failed_write_leaves_nothing() {
        let dir = std::env::temp_dir().join(format!("idim-output-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let input = dir.join("data.csv");
        std::fs::write(&input, "t,qm,qg,vir\n").unwrap();
        let same = dir.join(".").join("data.csv");
        assert!(check_not_an_input(&same, &[&input]).is_err());
        assert!(check_not_an_input(&dir.join("other.csv"), &[&input]).is_ok());
        // A hard link and a symbolic link are the input under another name.
        let hard = dir.join("hard.csv");
        std::fs::hard_link(&input, &hard).unwrap();
        assert!(check_not_an_input(&hard, &[&input]).is_err());
        #[cfg(unix)]
        {
            let soft = dir.join("soft.csv");
            std::os::unix::fs::symlink(&input, &soft).unwrap();
            assert!(check_not_an_input(&soft, &[&input]).is_err());
        }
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
