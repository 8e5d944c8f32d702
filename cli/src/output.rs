//! Output the commands can trust: standard output that never panics, and files that are
//! replaced only when the command succeeds.
//!
//! * **Standard output** is written through a locked, buffered handle ([`Stdout`], [`print`]);
//!   a failed write is an error (never a panic) whose message is
//!   `cannot write standard output: ...`. On a broken pipe (the reader went away, as with
//!   `trp render ... -o - | head`) `main` exits quietly with [`BROKEN_PIPE_EXIT`] (141, what a
//!   shell reports for a Unix tool killed by SIGPIPE), so a pipeline with `pipefail` still sees
//!   that the output was cut short; every other write error exits 1.
//! * **Files** ([`Output`]) are written to a temporary file next to the target
//!   (`.NAME.XXXXXX.tmp`) and renamed over it by [`Output::commit`], so a run that fails
//!   leaves an existing file as it was. Streaming outputs (raw traces flushed record by record)
//!   flush into that temporary file: a crash leaves the records written so far there, and the
//!   target untouched. A symbolic link is followed (the link stays a link), a file with other
//!   hard links (or in a folder where no file can be created) is rewritten in place once the
//!   new text is complete (so every name sees it), and special files (`/dev/null`, FIFOs,
//!   terminals) are written directly. Every write error names the file.
//! * [`refuse_same_file`] refuses an output that is one of the inputs, by path, symbolic link
//!   or hard link.

use anyhow::Context;
use std::fmt;
use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter, Seek, Write};
use std::path::{Path, PathBuf};

/// The exit status after a broken pipe on standard output: 128 + SIGPIPE.
pub const BROKEN_PIPE_EXIT: u8 = 141;

/// A failed write to standard output.
#[derive(Debug)]
pub struct StdoutError(pub io::Error);

impl fmt::Display for StdoutError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "cannot write standard output: {}", self.0)
    }
}

impl std::error::Error for StdoutError {}

/// A failed write to a named file.
#[derive(Debug)]
pub struct WriteError {
    pub name: String,
    pub error: io::Error,
}

impl fmt::Display for WriteError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "cannot write {}: {}", self.name, self.error)
    }
}

impl std::error::Error for WriteError {}

/// `error` as an I/O error (same kind) whose message says it was writing standard output.
fn stdout_error(error: io::Error) -> io::Error {
    if is_named(&error) {
        return error;
    }
    io::Error::new(error.kind(), StdoutError(error))
}

/// `error` as an I/O error (same kind) whose message names the file `name`.
fn file_error(name: &str, error: io::Error) -> io::Error {
    if is_named(&error) {
        return error;
    }
    io::Error::new(
        error.kind(),
        WriteError {
            name: name.to_string(),
            error,
        },
    )
}

fn is_named(error: &io::Error) -> bool {
    error
        .get_ref()
        .is_some_and(|e| e.is::<StdoutError>() || e.is::<WriteError>())
}

/// Whether `err` comes from a broken pipe on standard output.
pub fn is_stdout_broken_pipe(err: &anyhow::Error) -> bool {
    err.chain().any(|e| {
        let stdout = e.downcast_ref::<StdoutError>().or_else(|| {
            e.downcast_ref::<io::Error>()
                .and_then(|io| io.get_ref())
                .and_then(|inner| inner.downcast_ref::<StdoutError>())
        });
        stdout.is_some_and(|s| s.0.kind() == io::ErrorKind::BrokenPipe)
    })
}

/// Standard output, locked and buffered; errors say `cannot write standard output`.
pub struct Stdout(BufWriter<io::StdoutLock<'static>>);

/// Lock standard output for a run of writes; call [`Stdout::flush`] at the end (a drop
/// flushes too, but ignores errors).
pub fn stdout() -> Stdout {
    Stdout(BufWriter::new(io::stdout().lock()))
}

impl Write for Stdout {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.0.write(buf).map_err(stdout_error)
    }

    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        self.0.write_all(buf).map_err(stdout_error)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.0.flush().map_err(stdout_error)
    }
}

/// Write `text` to standard output and flush it.
pub fn print(text: impl fmt::Display) -> io::Result<()> {
    let mut out = stdout();
    write!(out, "{text}")?;
    out.flush()
}

/// An output being written: standard output, or a file replaced when committed.
pub struct Output {
    /// The name in messages: the path as given, or `standard output`.
    name: String,
    sink: Sink,
    /// The temporary file's entry in [`TEMP_FILES`], while it exists under its temporary name.
    _temp_entry: Option<TempEntry>,
}

/// The temporary files of [`Output`]s not yet committed, for [`remove_temp_files_on_signals`].
static TEMP_FILES: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());

fn temp_files() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    TEMP_FILES
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// A path listed in [`TEMP_FILES`]; dropping it (after commit, give-up or drop of the
/// output, when the temporary name is gone or kept on purpose) takes it off the list.
struct TempEntry(PathBuf);

impl TempEntry {
    fn new(path: &Path) -> Self {
        temp_files().push(path.to_path_buf());
        TempEntry(path.to_path_buf())
    }
}

impl Drop for TempEntry {
    fn drop(&mut self) {
        let mut list = temp_files();
        if let Some(i) = list.iter().position(|p| *p == self.0) {
            list.swap_remove(i);
        }
    }
}

/// For commands whose outputs are worthless unfinished (`trp abstract`): on SIGINT, SIGTERM
/// or SIGHUP remove the temporary files of uncommitted outputs, say so, and exit as a shell
/// reports a process ended by that signal (128 + its number). The targets are untouched, as
/// on any failure. `trp teleop` keeps its partial recording instead and handles signals
/// itself, with the same three signals (see `cmd/teleop.rs`); it does not call this.
pub fn remove_temp_files_on_signals() -> anyhow::Result<()> {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP])
        .context("cannot install the signal handlers")?;
    // A thread, not a handler: removing files is not async-signal-safe.
    std::thread::spawn(move || {
        if let Some(sig) = signals.forever().next() {
            let list = temp_files();
            for path in list.iter() {
                let _ = fs::remove_file(path);
            }
            let name = match sig {
                SIGINT => "SIGINT",
                SIGTERM => "SIGTERM",
                _ => "SIGHUP",
            };
            eprintln!("interrupted by {name}: nothing written (unfinished output removed)");
            std::process::exit(128 + sig);
        }
    });
    Ok(())
}

enum Sink {
    Stdout(Stdout),
    /// A new or regular file: written to `temp`, then renamed over `target` (or copied into
    /// it when it has other hard links).
    Replace {
        temp: BufWriter<tempfile::NamedTempFile>,
        target: PathBuf,
        in_place: bool,
    },
    /// A device or FIFO, written as it is.
    Direct(BufWriter<File>),
}

impl Output {
    /// `-` is standard output; anything else is a file, see [`Output::file`].
    pub fn create(path: &Path) -> anyhow::Result<Self> {
        if path.as_os_str() == "-" {
            Ok(Self {
                name: "standard output".to_string(),
                sink: Sink::Stdout(stdout()),
                _temp_entry: None,
            })
        } else {
            Self::file(path)
        }
    }

    /// Start writing the file at `path`: nothing at `path` changes until [`Output::commit`].
    pub fn file(path: &Path) -> anyhow::Result<Self> {
        let name = path.display().to_string();
        let target = resolve_links(path);
        let sink = match fs::metadata(&target) {
            Ok(meta) if meta.is_dir() => anyhow::bail!("cannot create {name}: it is a folder"),
            Ok(meta) if !meta.is_file() => {
                let file = OpenOptions::new()
                    .write(true)
                    .truncate(true)
                    .open(&target)
                    .with_context(|| format!("cannot create {name}"))?;
                Sink::Direct(BufWriter::new(file))
            }
            existing => {
                let existing = existing.ok();
                let mut in_place = existing.as_ref().is_some_and(has_other_links);
                let temp = match temp_next_to(&target, existing.as_ref()) {
                    Ok(temp) => temp,
                    // A writable file in a folder we may not create files in: stage the
                    // output elsewhere and copy it in place at the end.
                    Err(e) if existing.is_some() && writable(&target) => {
                        in_place = true;
                        tempfile::Builder::new()
                            .prefix(".trp-output-")
                            .suffix(".tmp")
                            .tempfile()
                            .map_err(|_| e)
                            .with_context(|| format!("cannot create {name}"))?
                    }
                    Err(e) => return Err(e).with_context(|| format!("cannot create {name}")),
                };
                let entry = TempEntry::new(temp.path());
                return Ok(Self {
                    name,
                    sink: Sink::Replace {
                        temp: BufWriter::new(temp),
                        target,
                        in_place,
                    },
                    _temp_entry: Some(entry),
                });
            }
        };
        Ok(Self {
            name,
            sink,
            _temp_entry: None,
        })
    }

    /// Flush everything and put the file in place.
    pub fn commit(self) -> anyhow::Result<()> {
        let name = self.name;
        match self.sink {
            Sink::Stdout(mut out) => out.flush()?,
            Sink::Direct(mut file) => file.flush().map_err(|e| file_error(&name, e))?,
            Sink::Replace {
                temp,
                target,
                in_place,
            } => {
                let temp = temp
                    .into_inner()
                    .map_err(|e| file_error(&name, e.into_error()))?;
                temp.as_file()
                    .sync_all()
                    .map_err(|e| file_error(&name, e))?;
                if in_place {
                    if let Err(e) = copy_into(temp.as_file(), &target) {
                        let kept = temp.keep().map(|(_, p)| p);
                        let note = match kept {
                            Ok(p) => format!("; the complete output is in {}", p.display()),
                            Err(_) => String::new(),
                        };
                        return Err(file_error(&name, e)).context(format!(
                            "{name} was being rewritten in place (it has other hard links, or its folder is read-only); it may be incomplete{note}"
                        ));
                    }
                } else {
                    temp.persist(&target)
                        .map_err(|e| file_error(&name, e.error))?;
                }
            }
        }
        Ok(())
    }

    /// Give up on a file output but keep what was written, in the temporary file (whose path
    /// is returned); the target is untouched. `None` for standard output and special files.
    pub fn keep_partial(self) -> Option<PathBuf> {
        match self.sink {
            Sink::Replace { temp, .. } => {
                let temp = temp.into_inner().ok()?;
                temp.keep().ok().map(|(_, p)| p)
            }
            Sink::Stdout(_) | Sink::Direct(_) => None,
        }
    }
}

impl Write for Output {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        match &mut self.sink {
            Sink::Stdout(out) => out.write(buf),
            Sink::Replace { temp, .. } => temp.write(buf).map_err(|e| file_error(&self.name, e)),
            Sink::Direct(file) => file.write(buf).map_err(|e| file_error(&self.name, e)),
        }
    }

    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        match &mut self.sink {
            Sink::Stdout(out) => out.write_all(buf),
            Sink::Replace { temp, .. } => {
                temp.write_all(buf).map_err(|e| file_error(&self.name, e))
            }
            Sink::Direct(file) => file.write_all(buf).map_err(|e| file_error(&self.name, e)),
        }
    }

    fn flush(&mut self) -> io::Result<()> {
        match &mut self.sink {
            Sink::Stdout(out) => out.flush(),
            Sink::Replace { temp, .. } => temp.flush().map_err(|e| file_error(&self.name, e)),
            Sink::Direct(file) => file.flush().map_err(|e| file_error(&self.name, e)),
        }
    }
}

/// Write `contents` to the file at `path` through an [`Output`].
pub fn write_file(path: &Path, contents: impl AsRef<[u8]>) -> anyhow::Result<()> {
    let mut out = Output::file(path)?;
    out.write_all(contents.as_ref())?;
    out.commit()
}

/// Follow symbolic links (also dangling ones) to the path that is really written.
fn resolve_links(path: &Path) -> PathBuf {
    if let Ok(real) = fs::canonicalize(path) {
        return real;
    }
    let mut p = path.to_path_buf();
    for _ in 0..40 {
        match fs::read_link(&p) {
            Ok(link) if link.is_absolute() => p = link,
            Ok(link) => p = p.parent().unwrap_or(Path::new("")).join(link),
            Err(_) => break,
        }
    }
    p
}

/// A temporary file in the folder of `target`, with the permissions of the file it will
/// replace (or the usual ones for a new file: 0666 less the umask).
fn temp_next_to(
    target: &Path,
    existing: Option<&fs::Metadata>,
) -> io::Result<tempfile::NamedTempFile> {
    let dir = match target.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let prefix = format!(
        ".{}.",
        target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default()
    );
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(".tmp");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(fs::Permissions::from_mode(0o666));
    }
    let temp = builder.tempfile_in(dir)?;
    if let Some(meta) = existing {
        fs::set_permissions(temp.path(), meta.permissions())?;
    }
    Ok(temp)
}

fn writable(path: &Path) -> bool {
    OpenOptions::new().append(true).open(path).is_ok()
}

#[cfg(unix)]
fn has_other_links(meta: &fs::Metadata) -> bool {
    use std::os::unix::fs::MetadataExt;
    meta.nlink() > 1
}

#[cfg(not(unix))]
fn has_other_links(_: &fs::Metadata) -> bool {
    false
}

/// Overwrite `target` in place with the contents of `source`.
fn copy_into(source: &File, target: &Path) -> io::Result<()> {
    let mut source = source;
    source.rewind()?;
    let mut out = OpenOptions::new().write(true).open(target)?;
    let len = io::copy(&mut source, &mut out)?;
    out.set_len(len)?;
    out.sync_all()
}

/// Whether `a` and `b` name the same file: the same canonical path, or (for hard links) the
/// same device and inode. Paths that do not exist are no file.
pub fn same_file(a: &Path, b: &Path) -> bool {
    let (Ok(ma), Ok(mb)) = (fs::metadata(a), fs::metadata(b)) else {
        return false;
    };
    if let (Ok(ca), Ok(cb)) = (fs::canonicalize(a), fs::canonicalize(b)) {
        if ca == cb {
            return true;
        }
    }
    same_inode(&ma, &mb)
}

#[cfg(unix)]
fn same_inode(a: &fs::Metadata, b: &fs::Metadata) -> bool {
    use std::os::unix::fs::MetadataExt;
    a.dev() == b.dev() && a.ino() == b.ino()
}

#[cfg(not(unix))]
fn same_inode(_: &fs::Metadata, _: &fs::Metadata) -> bool {
    false
}

/// Refuse to write `output` (the value of option `flag`) when it is one of `inputs` (each
/// with the option or argument that named it): writing would destroy the input. `-`
/// (standard output) is never a file.
pub fn refuse_same_file(output: &Path, flag: &str, inputs: &[(&str, &Path)]) -> anyhow::Result<()> {
    if output.as_os_str() == "-" {
        return Ok(());
    }
    for (what, input) in inputs {
        if same_file(output, input) {
            let how = if output == *input {
                String::new()
            } else {
                format!(" {}, the same file under another name", input.display())
            };
            anyhow::bail!(
                "{flag} {} is the input ({what}{how}): writing it would destroy the input; write the output elsewhere",
                output.display()
            );
        }
    }
    Ok(())
}

/// Refuse two outputs of one command that name the same file (`--svg X --trace X`): the one
/// written last would silently replace the other. Files that do not exist yet are compared by
/// their folder (resolved) and name; `-` is never a file.
pub fn refuse_same_output(outputs: [(&str, &Path); 2]) -> anyhow::Result<()> {
    let [(fa, a), (fb, b)] = outputs;
    if a.as_os_str() == "-" || b.as_os_str() == "-" {
        return Ok(());
    }
    let resolved = |p: &Path| {
        let parent = match p.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        fs::canonicalize(parent)
            .ok()
            .zip(p.file_name().map(|n| n.to_os_string()))
    };
    let same = a == b
        || same_file(a, b)
        || matches!((resolved(a), resolved(b)), (Some(x), Some(y)) if x == y);
    if same {
        anyhow::bail!(
            "{fa} {} and {fb} {} name the same file: one would replace the other; give each its own",
            a.display(),
            b.display()
        );
    }
    Ok(())
}

/// A clap value parser for input files: `-` (standard input) is not supported.
pub fn input_file(text: &str) -> Result<PathBuf, String> {
    if text == "-" {
        Err("reading standard input is not supported; give the path of a file".to_string())
    } else {
        Ok(PathBuf::from(text))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_output_leaves_the_old_file_and_a_committed_one_replaces_it() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.txt");
        fs::write(&path, "old").unwrap();
        let mut out = Output::file(&path).unwrap();
        out.write_all(b"new").unwrap();
        drop(out);
        assert_eq!(fs::read_to_string(&path).unwrap(), "old");
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1, "temp removed");
        write_file(&path, "new").unwrap();
        assert_eq!(fs::read_to_string(&path).unwrap(), "new");
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[cfg(unix)]
    #[test]
    fn hard_links_see_the_new_text_and_permissions_are_kept() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a");
        let b = dir.path().join("b");
        fs::write(&a, "a longer old text").unwrap();
        fs::set_permissions(&a, fs::Permissions::from_mode(0o640)).unwrap();
        fs::hard_link(&a, &b).unwrap();
        assert!(same_file(&a, &b));
        write_file(&b, "new").unwrap();
        assert_eq!(fs::read_to_string(&a).unwrap(), "new");
        assert_eq!(fs::read_to_string(&b).unwrap(), "new");
        let c = dir.path().join("c");
        fs::write(&c, "x").unwrap();
        fs::set_permissions(&c, fs::Permissions::from_mode(0o640)).unwrap();
        write_file(&c, "y").unwrap();
        let mode = fs::metadata(&c).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o640);
    }

    #[cfg(unix)]
    #[test]
    fn symbolic_links_stay_links() {
        let dir = tempfile::tempdir().unwrap();
        let real = dir.path().join("real");
        let link = dir.path().join("link");
        fs::write(&real, "old").unwrap();
        std::os::unix::fs::symlink("real", &link).unwrap();
        write_file(&link, "new").unwrap();
        assert!(fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(fs::read_to_string(&real).unwrap(), "new");
        // A dangling link creates its target.
        let dangling = dir.path().join("dangling");
        std::os::unix::fs::symlink("made", &dangling).unwrap();
        write_file(&dangling, "made").unwrap();
        assert_eq!(fs::read_to_string(dir.path().join("made")).unwrap(), "made");
    }

    /// As root every folder is writable, so this only tests something for other users.
    #[cfg(unix)]
    #[test]
    fn a_writable_file_in_a_read_only_folder_is_rewritten_in_place() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let sub = dir.path().join("ro");
        fs::create_dir(&sub).unwrap();
        let file = sub.join("out.txt");
        fs::write(&file, "old").unwrap();
        fs::set_permissions(&sub, fs::Permissions::from_mode(0o555)).unwrap();
        let result = write_file(&file, "new");
        fs::set_permissions(&sub, fs::Permissions::from_mode(0o755)).unwrap();
        result.unwrap();
        assert_eq!(fs::read_to_string(&file).unwrap(), "new");
        assert_eq!(fs::read_dir(&sub).unwrap().count(), 1);
    }

    #[test]
    fn same_file_refusals_name_both_options() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a");
        fs::write(&a, "x").unwrap();
        let err = refuse_same_file(&a, "--trace", &[("--world", &a)]).unwrap_err();
        assert!(err.to_string().contains("is the input"), "{err}");
        assert!(err.to_string().contains("--world"), "{err}");
        assert!(refuse_same_file(Path::new("-"), "-o", &[("INPUT", &a)]).is_ok());
        assert!(refuse_same_file(&dir.path().join("new"), "-o", &[("INPUT", &a)]).is_ok());
    }

    #[test]
    fn two_outputs_may_not_name_one_file() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("run.out");
        let same = dir.path().join(".").join("run.out");
        let err = refuse_same_output([("--svg", &a), ("--trace", &same)]).unwrap_err();
        assert!(err.to_string().contains("name the same file"), "{err}");
        fs::write(&a, "x").unwrap();
        let link = dir.path().join("link");
        fs::hard_link(&a, &link).unwrap();
        assert!(refuse_same_output([("--svg", &a), ("--trace", &link)]).is_err());
        let other = dir.path().join("other.svg");
        assert!(refuse_same_output([("--svg", &other), ("--trace", &a)]).is_ok());
        assert!(refuse_same_output([("--svg", Path::new("-")), ("--trace", &a)]).is_ok());
    }

    #[test]
    fn write_errors_name_the_target() {
        let err = file_error("x.jsonl", io::Error::other("disk full"));
        assert!(
            err.to_string().starts_with("cannot write x.jsonl: "),
            "{err}"
        );
        let err = stdout_error(io::Error::from(io::ErrorKind::BrokenPipe));
        assert!(is_stdout_broken_pipe(&anyhow::Error::from(err)));
        let err = stdout_error(io::Error::other("disk full"));
        assert!(!is_stdout_broken_pipe(&anyhow::Error::from(err)));
    }
}
