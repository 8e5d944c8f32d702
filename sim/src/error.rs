//! The simulator's errors: every one names the file and, where there is one, the line and the
//! field that was wrong, so a user can fix a world or map file without reading our code.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error("{}: cannot read: {cause}", path.display())]
    Io {
        path: PathBuf,
        cause: std::io::Error,
    },
    /// A syntax or type error; `message` carries the parser's line and column.
    #[error("{}: {field}: {message}", path.display())]
    Parse {
        path: PathBuf,
        field: String,
        message: String,
    },
    /// A value that parsed but makes no sense (a negative radius, an empty path, ...).
    #[error("{}: {field}: {message}", path.display())]
    Invalid {
        path: PathBuf,
        field: String,
        message: String,
    },
    /// A file that cannot be read as a world or map: not a regular file, too large, not text.
    #[error("{}: {message}", path.display())]
    File { path: PathBuf, message: String },
    #[error("{}: cannot decode image: {message}", path.display())]
    Image { path: PathBuf, message: String },
    /// The world has no place for the robot or no reachable goal.
    #[error("{0}")]
    NoRoom(String),
}

pub type Result<T> = std::result::Result<T, SimError>;

pub(crate) fn invalid(
    path: &std::path::Path,
    field: impl Into<String>,
    message: impl Into<String>,
) -> SimError {
    SimError::Invalid {
        path: path.to_path_buf(),
        field: field.into(),
        message: message.into(),
    }
}
