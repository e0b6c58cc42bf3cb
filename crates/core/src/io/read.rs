//! Reading an input file whole, safely: only a regular file (a FIFO or a device would block or
//! never end), and only up to a size limit, checked before the bytes are read.

use super::{FileError, FileErrorKind};
use std::io::Read;
use std::path::Path;

/// The bytes of the regular file at `path`, refused when it is larger than `limit` bytes.
pub fn read_bounded(path: &Path, limit: u64) -> Result<Vec<u8>, FileError> {
    let meta = std::fs::metadata(path).map_err(|e| FileError::read(path, e))?;
    if !meta.is_file() {
        return Err(FileError::new(path, FileErrorKind::NotRegularFile));
    }
    if meta.len() > limit {
        return Err(FileError::new(
            path,
            FileErrorKind::FileTooLarge {
                bytes: meta.len(),
                limit,
            },
        ));
    }
    // Opened without blocking and checked again through the open file: a path swapped for a
    // FIFO between the check above and the open must not block (O_NONBLOCK changes nothing
    // for a regular file).
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NONBLOCK);
    }
    let file = options.open(path).map_err(|e| FileError::read(path, e))?;
    if !file.metadata().is_ok_and(|m| m.is_file()) {
        return Err(FileError::new(path, FileErrorKind::NotRegularFile));
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    // `take`: a file that grows while it is read still stops at the limit.
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| FileError::read(path, e))?;
    if bytes.len() as u64 > limit {
        return Err(FileError::new(
            path,
            FileErrorKind::FileTooLarge {
                bytes: bytes.len() as u64,
                limit,
            },
        ));
    }
    Ok(bytes)
}

/// The text of the regular file at `path` (UTF-8), refused over `limit` bytes.
pub fn read_text_bounded(path: &Path, limit: u64) -> Result<String, FileError> {
    let bytes = read_bounded(path, limit)?;
    String::from_utf8(bytes).map_err(|e| {
        FileError::read(
            path,
            std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!("not UTF-8 text (byte {})", e.utf8_error().valid_up_to()),
            ),
        )
    })
}
