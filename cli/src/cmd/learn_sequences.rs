//! `trp learn --sequences FILE [-o OUT]`: FOSeq over a file of sequences, one a line of
//! space-separated terms (`orient(turn_left) wander(go_fwd) ... in_goal(nil)`). Writes the
//! generalised grammar (the text form of `trp_learn::foseq::text`); a summary of every
//! sequence's grammar, the scores and the adaptations goes to stderr.

use crate::output::{self, Output};
use anyhow::Context as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use trp_learn::foseq::text::{read_line, SequenceError};
use trp_learn::foseq::{learn, Adaptation, InduceOptions, LearnOptions, Symbols, Terminal};
use trp_learn::input::{self, Line, LineReader};

/// Errors shown one by one before only counting.
const SHOWN_ERRORS: usize = 10;

/// A line longer than this is refused (a sequence of about a million terms).
const MAX_LINE: usize = 32 << 20;

#[derive(clap::Args)]
pub struct SequenceArgs {
    /// Learn a grammar from FILE: one sequence a line of space-separated terms such as
    /// `orient(turn_left)`; blank lines and lines starting with `#` are skipped. Plain or gzip.
    #[arg(long, value_name = "FILE", value_parser = output::input_file, required = true)]
    pub sequences: Option<PathBuf>,
    /// Where to write the grammar; `-` (the default) for standard output.
    #[arg(short, long, default_value = "-")]
    pub output: PathBuf,
    /// Minimum support t: how many times a pair must repeat to become a rule (at least 2).
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u32).range(2..))]
    pub min_support: u32,
    /// How many of the best grammars are kept for the generalisation (b, at least 1).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u64).range(1..))]
    pub keep_best: u64,
    /// Keep Re-Pair's nested pair rules instead of inlining single-use rules into flat n-grams.
    #[arg(long)]
    pub no_flatten: bool,
}

pub fn run(args: SequenceArgs) -> anyhow::Result<ExitCode> {
    let Some(path) = args.sequences.as_deref() else {
        anyhow::bail!("--sequences FILE is required");
    };
    output::refuse_same_file(&args.output, "-o", &[("--sequences", path)])?;
    let mut symbols = Symbols::new();
    let (sequences, lines, errors) = read(path, &mut symbols)?;
    if !errors.is_empty() {
        for e in errors.iter().take(SHOWN_ERRORS) {
            eprintln!("error: {}:{}:{}: {}", path.display(), e.line, e.column, e.message);
        }
        if errors.len() > SHOWN_ERRORS {
            eprintln!("error: ... and {} more", errors.len() - SHOWN_ERRORS);
        }
        return Ok(ExitCode::from(1));
    }
    if sequences.is_empty() {
        eprintln!(
            "error: {}: no sequences (every line is blank or a # comment)",
            path.display()
        );
        return Ok(ExitCode::from(1));
    }
    let options = LearnOptions {
        induce: InduceOptions {
            min_support: args.min_support,
            flatten: !args.no_flatten,
        },
        keep_best: usize::try_from(args.keep_best).unwrap_or(usize::MAX),
    };
    let learned = learn(&sequences, &options);

    let mut out = Output::create(&args.output)?;
    write!(out, "{}", learned.grammar.display(&symbols))?;
    out.commit()?;

    let m = sequences.len();
    eprintln!(
        "{}: {m} sequence{}, {} items, {} distinct terms",
        path.display(),
        if m == 1 { "" } else { "s" },
        sequences.iter().map(Vec::len).sum::<usize>(),
        symbols.len()
    );
    for (i, g) in learned.grammars.iter().enumerate() {
        eprintln!(
            "  line {}: {} items, {} rule(s), size {}, eval {:.3} of {m}",
            lines[i],
            sequences[i].len(),
            g.rules().len(),
            g.size(),
            learned.scores[i]
        );
    }
    let best: Vec<String> = learned.best.iter().map(|&i| format!("line {}", lines[i])).collect();
    eprintln!("kept the best {}: {}", best.len(), best.join(", "));
    for a in &learned.adaptations {
        match a {
            Adaptation::Modify {
                rule,
                to,
                source,
                score,
                ..
            } => eprintln!(
                "  modified R{} to `{}` (from line {}): eval {score:.3}",
                rule + 1,
                names(&symbols, to),
                lines[*source]
            ),
            Adaptation::Add {
                body,
                source,
                score,
            } => eprintln!(
                "  added `{}` (from line {}): eval {score:.3}",
                names(&symbols, body),
                lines[*source]
            ),
        }
    }
    let most = learned.final_coverage.iter().filter(|&&c| c >= 0.5).count();
    eprintln!(
        "grammar: {} rule(s), eval {:.3} of {m}; covers at least half of {most} of {m} sequences",
        learned.grammar.rules().len(),
        learned.score
    );
    Ok(ExitCode::SUCCESS)
}

fn names(symbols: &Symbols, terms: &[Terminal]) -> String {
    let v: Vec<&str> = terms.iter().map(|&t| symbols.name(t)).collect();
    v.join(" ")
}

type Read = (Vec<Vec<Terminal>>, Vec<usize>, Vec<SequenceError>);

/// The sequences of `path`, the line of each, and every bad term.
fn read(path: &Path, symbols: &mut Symbols) -> anyhow::Result<Read> {
    let file = input::open(path, None)
        .map_err(|e| anyhow::anyhow!("{}: {}", path.display(), input::describe_read_error(&e)))?;
    let mut reader = LineReader::new(file, MAX_LINE);
    let mut buf = Vec::new();
    let (mut sequences, mut lines, mut errors) = (Vec::new(), Vec::new(), Vec::new());
    let mut line = 0usize;
    while let Some(kind) = reader
        .read_line(&mut buf)
        .map_err(|e| anyhow::anyhow!("{}: {}", path.display(), input::describe_read_error(&e)))?
    {
        line += 1;
        if let Line::TooLong(len) = kind {
            anyhow::bail!(
                "{}:{line}: line of {len} bytes, longer than the limit of {MAX_LINE}",
                path.display()
            );
        }
        let text = std::str::from_utf8(&buf)
            .with_context(|| format!("{}:{line}: not UTF-8 text", path.display()))?;
        match read_line(text, line, symbols) {
            Ok(Some(s)) => {
                sequences.push(s.terms);
                lines.push(line);
            }
            Ok(None) => {}
            Err(mut e) => errors.append(&mut e),
        }
    }
    Ok((sequences, lines, errors))
}
