//! Writing output files safely. A regular file (or a new one) is written through a temporary
//! file in the same folder, renamed over the target, and removed if anything fails, so that a
//! failed write leaves nothing behind and never a half-written file. What is not a regular
//! file is never replaced: a symbolic link is followed and the file it names is written (the
//! link stays), and a device, a FIFO or a terminal (`--out /dev/stdout`, `/dev/full`) is
//! written through, its errors reported.

use std::io::{self, Write as _};
use std::path::{Path, PathBuf};

/// Writes `bytes` to `path`: atomically when it is (or will be) a regular file, through it
/// when it is a device or a FIFO. The error is about `path`, never the temporary name.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> io::Result<()> {
    match destination(path)? {
        Destination::Regular(target) => replace_atomically(&target, bytes),
        Destination::Stream => write_through(path, bytes),
    }
}

/// Where an output goes: a regular file at this path (a link's target, or the path itself),
/// or a stream that is written in place.
enum Destination {
    Regular(PathBuf),
    Stream,
}

/// What `path` is, following a symbolic link: a dangling link is refused rather than
/// replaced by a file.
fn destination(path: &Path) -> io::Result<Destination> {
    let Ok(own) = std::fs::symlink_metadata(path) else {
        return Ok(Destination::Regular(path.to_path_buf()));
    };
    if !own.file_type().is_symlink() {
        return Ok(regular_or_stream(&own, path));
    }
    let target = std::fs::metadata(path).map_err(|e| {
        io::Error::new(
            e.kind(),
            format!("is a symbolic link to nothing that can be written ({e}): refusing to replace the link"),
        )
    })?;
    if target.is_file() {
        return Ok(Destination::Regular(std::fs::canonicalize(path)?));
    }
    Ok(regular_or_stream(&target, path))
}

fn regular_or_stream(meta: &std::fs::Metadata, path: &Path) -> Destination {
    if meta.is_file() || meta.is_dir() {
        // A folder is left to the rename, which refuses it with the system's word.
        Destination::Regular(path.to_path_buf())
    } else {
        Destination::Stream
    }
}

/// The temporary-then-rename write of a regular file.
fn replace_atomically(path: &Path, bytes: &[u8]) -> io::Result<()> {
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

/// Writes into an existing device or FIFO without creating, truncating or replacing it.
fn write_through(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let mut stream = std::fs::OpenOptions::new().write(true).open(path)?;
    stream.write_all(bytes)?;
    stream.flush()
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

    /// What is not a regular file is written through and never replaced: a link stays a link
    /// (its target gets the bytes), a FIFO stays a FIFO (its reader gets them), a device's
    /// error is the write's, and a dangling link is refused and left.
    #[cfg(unix)]
    #[test]
    fn links_fifos_and_devices_are_written_through_never_replaced() {
        let dir = tempfile_dir("links");
        let target = dir.join("target.csv");
        std::fs::write(&target, "old").unwrap();
        let link = dir.join("link.csv");
        std::os::unix::fs::symlink(&target, &link).unwrap();
        write_atomically(&link, b"new").unwrap();
        assert!(is_symlink(&link));
        assert_eq!(std::fs::read(&target).unwrap(), b"new");

        let null = dir.join("null.csv");
        std::os::unix::fs::symlink("/dev/null", &null).unwrap();
        write_atomically(&null, b"x").unwrap();
        assert!(is_symlink(&null));
        write_atomically(Path::new("/dev/null"), b"x").unwrap();
        let e = write_atomically(Path::new("/dev/full"), b"x").unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::StorageFull, "{e}");
        assert!(is_char_device(Path::new("/dev/full")));

        let dangling = dir.join("dangling.csv");
        std::os::unix::fs::symlink(dir.join("nowhere"), &dangling).unwrap();
        assert!(write_atomically(&dangling, b"x").is_err());
        assert!(is_symlink(&dangling));
        assert!(!dir.join("nowhere").exists());

        let fifo = dir.join("fifo.csv");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if made.is_ok_and(|s| s.success()) {
            let reader = {
                let fifo = fifo.clone();
                std::thread::spawn(move || std::fs::read(fifo).unwrap())
            };
            write_atomically(&fifo, b"through").unwrap();
            assert_eq!(reader.join().unwrap(), b"through");
            use std::os::unix::fs::FileTypeExt as _;
            assert!(
                std::fs::symlink_metadata(&fifo)
                    .unwrap()
                    .file_type()
                    .is_fifo()
            );
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    fn is_symlink(path: &Path) -> bool {
        std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink())
    }

    #[cfg(unix)]
    fn is_char_device(path: &Path) -> bool {
        use std::os::unix::fs::FileTypeExt as _;
        std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_char_device())
    }

    fn tempfile_dir(what: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("idim-output-{what}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }
}
