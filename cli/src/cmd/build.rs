//! `trp build PROGRAM --trp NAME -o BINARY`: a standalone native controller.
//!
//! The program is compiled to Rust by the back end (as `trp compile --emit rust`), put into a
//! small cargo project with path dependencies on this workspace's `trp-runtime` and
//! `trp-standalone` (the controller's main loop: scans on stdin, landmarks, decision, one JSON
//! line out per scan), and built by `cargo build --release --offline`: nothing is downloaded,
//! the crates come from this workspace and cargo's local cache (the workspace's `Cargo.lock`
//! is copied in, so the versions are the ones already built here). The project and cargo's
//! target folder live in a cache folder (`--target-dir`, default `$TRP_BUILD_DIR`, else
//! `$XDG_CACHE_HOME/trp/build`, else `~/.cache/trp/build`), so a second build recompiles only
//! the controller. The binary is copied to BINARY.

use super::program::find_trp;
use anyhow::{bail, Context};
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode, Stdio};
use trp_compiler::backend::{self, names::str_lit, SourceFile};
use trp_compiler::ir::RegType;
use trp_compiler::MessageFormat;

#[derive(clap::Args)]
pub struct Args {
    /// The .trp program (its `use`d modules are read relative to it).
    #[arg(value_name = "PROGRAM.trp")]
    pub program: PathBuf,
    /// The TRP the controller ticks (its parameters must all be the state).
    #[arg(long = "trp", value_name = "NAME")]
    pub trp: String,
    /// Where to write the controller's executable.
    #[arg(short, long, value_name = "BINARY")]
    pub output: PathBuf,
    /// Cargo's target folder for the build, kept between builds (default: $TRP_BUILD_DIR,
    /// else $XDG_CACHE_HOME/trp/build, else ~/.cache/trp/build).
    #[arg(long, value_name = "DIR")]
    pub target_dir: Option<PathBuf>,
    /// Show cargo's progress (by default only its errors and warnings).
    #[arg(long)]
    pub verbose: bool,
}

/// The workspace whose crates the controller is built from: `$TRP_WORKSPACE`, else the one
/// this `trp` was built in.
fn workspace() -> anyhow::Result<PathBuf> {
    let dir = match std::env::var_os("TRP_WORKSPACE") {
        Some(d) => PathBuf::from(d),
        None => Path::new(env!("CARGO_MANIFEST_DIR"))
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_default(),
    };
    for krate in ["runtime", "examples/native-controller/standalone"] {
        if !dir.join(krate).join("Cargo.toml").is_file() {
            bail!(
                "trp build needs the sources of the trp workspace, and {} has no {krate}/Cargo.toml; \
                 set TRP_WORKSPACE to a checkout of trp",
                dir.display()
            );
        }
    }
    Ok(dir)
}

fn default_target_dir() -> anyhow::Result<PathBuf> {
    if let Some(d) = std::env::var_os("TRP_BUILD_DIR") {
        return Ok(PathBuf::from(d));
    }
    if let Some(d) = std::env::var_os("XDG_CACHE_HOME").filter(|d| !d.is_empty()) {
        return Ok(PathBuf::from(d).join("trp/build"));
    }
    match std::env::var_os("HOME").filter(|d| !d.is_empty()) {
        Some(home) => Ok(PathBuf::from(home).join(".cache/trp/build")),
        None => bail!("no cache folder for the build (HOME is not set): give --target-dir DIR"),
    }
}

/// A TOML basic string.
fn toml_str(text: &str) -> String {
    let mut out = String::from("\"");
    for c in text.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() => out.push_str(&format!("\\u{:04X}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// Write `path` only when its contents change, so cargo sees no change on a rebuild.
fn write_if_changed(path: &Path, text: &str) -> anyhow::Result<()> {
    if std::fs::read(path).ok().as_deref() == Some(text.as_bytes()) {
        return Ok(());
    }
    std::fs::write(path, text).with_context(|| format!("cannot write {}", path.display()))
}

/// A folder name for this program and TRP: the two names and a hash of the program's path.
fn project_name(program: &Path, trp: &str) -> String {
    let path = std::fs::canonicalize(program).unwrap_or_else(|_| program.to_path_buf());
    let hash = backend::sha256_hex(path.display().to_string().as_bytes());
    let stem = program
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let clean = |s: &str| -> String {
        s.chars()
            .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
            .take(40)
            .collect()
    };
    format!("{}-{}-{}", clean(&stem), clean(trp), &hash[..12])
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    crate::output::refuse_same_file(&args.output, "--output", &[("PROGRAM", &args.program)])?;
    let compilation = trp_compiler::compile_files(std::slice::from_ref(&args.program));
    let color = std::io::stderr().is_terminal();
    eprint!("{}", compilation.render(color, MessageFormat::Human));
    let program = match compilation.program {
        Some(p) if !compilation.has_errors() => p,
        _ => return Ok(ExitCode::from(1)),
    };
    let top = find_trp(&program, &args.program, &args.trp)?;
    let tickable = program
        .trp(top)
        .is_some_and(|t| t.params.iter().all(|q| q.ty == RegType::State));
    if !tickable {
        bail!(
            "{}: TRP `{}` has parameters other than the state; a controller ticks a TRP whose \
             every parameter is the state",
            args.program.display(),
            args.trp
        );
    }
    let files = &compilation.files;
    let sources: Vec<SourceFile> = (0..files.len())
        .filter(|&id| !files.name(id).starts_with('<'))
        .map(|id| SourceFile::new(files.name(id), files.source(id)))
        .collect();
    let code = backend::rust(&program, &sources)
        .map_err(|e| anyhow::anyhow!("{}: {e}", args.program.display()))?;

    let ws = workspace()?;
    let target = match &args.target_dir {
        Some(d) => d.clone(),
        None => default_target_dir()?,
    };
    let project = target
        .join("trp-build")
        .join(project_name(&args.program, &args.trp));
    std::fs::create_dir_all(project.join("src"))
        .with_context(|| format!("cannot create {}", project.display()))?;
    let manifest = format!(
        "# Made by `trp build`; rewritten by every build.\n\
         [package]\nname = \"trp-controller\"\nversion = \"0.1.0\"\nedition = \"2021\"\npublish = false\n\n\
         [[bin]]\nname = \"controller\"\npath = \"src/main.rs\"\n\n\
         [dependencies]\ntrp-runtime = {{ path = {} }}\ntrp-standalone = {{ path = {} }}\n\n\
         # Its own workspace, not part of any folder above.\n[workspace]\n",
        toml_str(&ws.join("runtime").display().to_string()),
        toml_str(
            &ws.join("examples/native-controller/standalone")
                .display()
                .to_string()
        ),
    );
    let about = format!(
        "A native controller ticking TRP `{}` of {}, compiled to Rust by trp build.",
        args.trp,
        args.program.display()
    );
    let main = format!(
        "//! {}\n\n\
         #[allow(dead_code)] // the generated module offers more than this binary uses\n\
         mod controller;\n\n\
         fn main() -> std::process::ExitCode {{\n    \
         let Some(mut native) = controller::Native::new({name}) else {{\n        \
         eprintln!(\"error: the compiled program cannot tick TRP {{}}\", {name});\n        \
         return std::process::ExitCode::from(1);\n    }};\n    \
         let program = trp_standalone::Program {{\n        \
         trp_names: &controller::TRP_NAMES,\n        \
         rules: &controller::RULES,\n    }};\n    \
         trp_standalone::main(&mut native, &program, {about})\n}}\n",
        trp_compiler::backend::names::comment_text(&about),
        name = str_lit(&args.trp),
        about = str_lit(&about),
    );
    write_if_changed(&project.join("Cargo.toml"), &manifest)?;
    write_if_changed(&project.join("src/main.rs"), &main)?;
    write_if_changed(&project.join("src/controller.rs"), &code)?;
    let lock = project.join("Cargo.lock");
    if !lock.exists() {
        if let Ok(text) = std::fs::read_to_string(ws.join("Cargo.lock")) {
            write_if_changed(&lock, &text)?;
        }
    }

    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut cmd = Command::new(&cargo);
    cmd.args(["build", "--release", "--offline", "--manifest-path"])
        .arg(project.join("Cargo.toml"))
        .arg("--target-dir")
        .arg(&target)
        .stdin(Stdio::null())
        .stdout(Stdio::null());
    if !args.verbose {
        cmd.arg("--quiet");
    }
    // The controller's own build, not whatever build this `trp` may be running inside.
    cmd.env_remove("CARGO_TARGET_DIR")
        .env_remove("CARGO_BUILD_TARGET_DIR");
    let status = cmd.status().map_err(|e| {
        anyhow::anyhow!(
            "trp build needs cargo (Rust's build tool) to compile the controller, and `{}` could \
             not be run: {e}; install Rust (rustup.rs) or set CARGO to cargo's path",
            Path::new(&cargo).display()
        )
    })?;
    if !status.success() {
        bail!(
            "cargo could not build the controller ({status}; its messages are above); the \
             project is {}",
            project.display()
        );
    }
    let built = target.join("release").join(if cfg!(windows) {
        "controller.exe"
    } else {
        "controller"
    });
    install(&built, &args.output)?;
    let mut err = std::io::stderr();
    let _ = writeln!(
        err,
        "built {} (TRP `{}` of {})",
        args.output.display(),
        args.trp,
        args.program.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// Copy the built executable to `out` through a temporary file beside it, renamed into place.
fn install(built: &Path, out: &Path) -> anyhow::Result<()> {
    let dir = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let tmp = tempfile::Builder::new()
        .prefix(".trp-build-")
        .tempfile_in(&dir)
        .with_context(|| format!("cannot write in {}", dir.display()))?;
    std::fs::copy(built, tmp.path())
        .with_context(|| format!("cannot copy {} to {}", built.display(), dir.display()))?;
    tmp.persist(out)
        .map_err(|e| anyhow::anyhow!("cannot write {}: {}", out.display(), e.error))?;
    Ok(())
}
