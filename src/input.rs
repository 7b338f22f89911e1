//! Reading the files a user names: regular files only, bounded in size. A device
//! (`/dev/zero` behind a symbolic link), a FIFO with no writer or a folder would otherwise be
//! read until memory runs out, block for ever, or fail with a vague message; each is refused
//! before it is opened, with what it is.

use std::io::{self, Read as _};
use std::path::Path;

/// The most bytes of a settings file, theme, script, Monte Carlo record, robot description or
/// URDF read.
pub const MAX_TEXT_BYTES: u64 = 64 << 20;

/// The bytes of the regular file `path`, refused unread when it is not a regular file or is
/// larger than `max` bytes (also when it grows past `max` while being read).
pub fn read_regular(path: &Path, max: u64) -> io::Result<Vec<u8>> {
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!(
                "is {}, not a regular file: give a file (copy a stream to one first)",
                kind(&meta)
            ),
        ));
    }
    if meta.len() > max {
        return Err(too_large(meta.len(), max));
    }
    read_at_most(std::fs::File::open(path)?, max, meta.len() as usize)
}

/// The text of the regular file `path` (UTF-8), with the bounds of [`read_regular`].
pub fn read_regular_text(path: &Path, max: u64) -> io::Result<String> {
    utf8(read_regular(path, max)?)
}

/// A text file a robot command names (a description, a URDF, a table of parameters), at
/// most [`MAX_TEXT_BYTES`], its error naming the file.
pub fn read_named_text(path: &Path) -> crate::error::Result<String> {
    read_regular_text(path, MAX_TEXT_BYTES).map_err(|cause| crate::error::Error::Io {
        path: path.to_path_buf(),
        cause,
    })
}

/// The text of `path`, which may also be a pipe (`--script /dev/stdin`): at most `max` bytes
/// are read, so that a device behind the name cannot exhaust memory.
pub fn read_stream_text(path: &Path, max: u64) -> io::Result<String> {
    utf8(read_at_most(std::fs::File::open(path)?, max, 0)?)
}

/// At most `max` bytes of `source` (refused when there are more), into a buffer that starts
/// with room for `expected`.
fn read_at_most(source: impl io::Read, max: u64, expected: usize) -> io::Result<Vec<u8>> {
    let mut bytes = Vec::with_capacity(expected);
    source.take(max + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > max {
        return Err(too_large(bytes.len() as u64, max));
    }
    Ok(bytes)
}

fn utf8(bytes: Vec<u8>) -> io::Result<String> {
    String::from_utf8(bytes).map_err(|e| {
        io::Error::new(
            io::ErrorKind::InvalidData,
            format!(
                "is not UTF-8 text (byte {} is not valid)",
                e.utf8_error().valid_up_to()
            ),
        )
    })
}

fn too_large(size: u64, max: u64) -> io::Error {
    io::Error::new(
        io::ErrorKind::InvalidInput,
        format!("{size} bytes: larger than any file of this kind idim reads ({max})"),
    )
}

/// What a path that is not a regular file is, in words.
fn kind(meta: &std::fs::Metadata) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt as _;
        let t = meta.file_type();
        if t.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if t.is_char_device() || t.is_block_device() {
            return "a device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if meta.is_dir() {
        "a folder"
    } else {
        "not a file"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn devices_folders_and_large_files_are_refused_unread() {
        #[cfg(unix)]
        {
            let e = read_regular(Path::new("/dev/zero"), 10).unwrap_err();
            assert!(e.to_string().contains("a device"), "{e}");
        }
        let dir = std::env::temp_dir();
        assert!(
            read_regular(&dir, 10)
                .unwrap_err()
                .to_string()
                .contains("a folder")
        );
        let file = dir.join(format!("idim-input-{}.txt", std::process::id()));
        std::fs::write(&file, "0123456789").unwrap();
        assert_eq!(read_regular(&file, 10).unwrap().len(), 10);
        assert!(
            read_regular(&file, 9)
                .unwrap_err()
                .to_string()
                .contains("10 bytes")
        );
        std::fs::remove_file(&file).unwrap();
    }
}
