//! Reading a model file: its text, or an error that says what is wrong with the file and what
//! would be right. A model file is UTF-8 text without NUL bytes, at most [`MAX_LEN`] bytes.

use std::fmt;
use std::io::{self, Read};
use std::path::{Path, PathBuf};

/// The largest model file read: 4 MiB. The mud bike, the largest model of `models/`, is about
/// 8 KiB; the compiler answers a file of this size in bounded time, and a larger file (or an
/// endless one such as `/dev/zero`) is refused before it is read whole.
pub const MAX_LEN: u64 = 4 << 20;

/// Why a file is not model text.
#[derive(Debug)]
pub enum InputError {
    /// There is no file at the path.
    NotFound(PathBuf),
    /// The path is a directory; `models` holds the model files in it (a few of them).
    Directory {
        /// The path given.
        path: PathBuf,
        /// `.mbd` files in the directory, sorted, at most [`DIRECTORY_EXAMPLES`].
        models: Vec<PathBuf>,
    },
    /// The file is longer than [`MAX_LEN`].
    TooLarge(PathBuf),
    /// The file holds a NUL byte, at this byte offset: it is binary, not text.
    Binary(PathBuf, usize),
    /// The file is not UTF-8: the first byte that is not, at this line and byte column (1-based).
    NotUtf8(PathBuf, usize, usize),
    /// Any other error of the file system.
    Io(PathBuf, io::Error),
}

/// How many model files of a directory an error names.
pub const DIRECTORY_EXAMPLES: usize = 5;

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            InputError::NotFound(p) => write!(
                f,
                "cannot read `{}`: no such file (give the path of a model file, such as `models/mudbike.mbd`)",
                p.display()
            ),
            InputError::Directory { path, models } => {
                write!(
                    f,
                    "`{}` is a directory, not a model file: give a `.mbd` file",
                    path.display()
                )?;
                if models.is_empty() {
                    write!(f, " (it holds none)")
                } else {
                    let names: Vec<String> = models
                        .iter()
                        .map(|m| format!("`{}`", m.display()))
                        .collect();
                    write!(f, ", such as {}", names.join(", "))
                }
            }
            InputError::TooLarge(p) => write!(
                f,
                "`{}` is longer than {} MiB: a model file is text of a few kilobytes",
                p.display(),
                MAX_LEN >> 20
            ),
            InputError::Binary(p, at) => write!(
                f,
                "`{}` is a binary file (a NUL byte at byte {at}), not model text",
                p.display()
            ),
            InputError::NotUtf8(p, line, column) => write!(
                f,
                "`{}` is not UTF-8 text: line {line}, byte {column} of the line starts an invalid sequence (save the file as UTF-8)",
                p.display()
            ),
            InputError::Io(p, e) => write!(f, "cannot read `{}`: {e}", p.display()),
        }
    }
}

/// The directory a model file's data files are named relative to: the file's own (`.` for a
/// bare file name).
pub fn directory(path: &Path) -> &Path {
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir,
        _ => Path::new("."),
    }
}

/// The text of the model file at `path`.
pub fn read(path: &Path) -> Result<String, InputError> {
    let io = |e: io::Error| match e.kind() {
        io::ErrorKind::NotFound => InputError::NotFound(path.to_path_buf()),
        _ => InputError::Io(path.to_path_buf(), e),
    };
    let meta = std::fs::metadata(path).map_err(io)?;
    if meta.is_dir() {
        return Err(InputError::Directory {
            path: path.to_path_buf(),
            models: models_in(path),
        });
    }
    if meta.len() > MAX_LEN {
        return Err(InputError::TooLarge(path.to_path_buf()));
    }
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|file| file.take(MAX_LEN + 1).read_to_end(&mut bytes))
        .map_err(io)?;
    if bytes.len() as u64 > MAX_LEN {
        return Err(InputError::TooLarge(path.to_path_buf()));
    }
    if let Some(at) = bytes.iter().position(|&b| b == 0) {
        return Err(InputError::Binary(path.to_path_buf(), at));
    }
    String::from_utf8(bytes).map_err(|e| {
        let bytes = e.as_bytes();
        let at = e.utf8_error().valid_up_to();
        let before = &bytes[..at];
        let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
        let line_start = before
            .iter()
            .rposition(|&b| b == b'\n')
            .map_or(0, |i| i + 1);
        InputError::NotUtf8(path.to_path_buf(), line, at - line_start + 1)
    })
}

/// The first few `.mbd` files of a directory, sorted; none where it cannot be listed.
fn models_in(dir: &Path) -> Vec<PathBuf> {
    let mut models: Vec<PathBuf> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .filter_map(|entry| entry.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "mbd") && p.is_file())
        .collect();
    models.sort();
    models.truncate(DIRECTORY_EXAMPLES);
    models
}
