//! Every subcommand's `--help` against the conventions of the book's "Command-line
//! conventions" chapter: every option described, the main output named `-o, --output`, no
//! second spelling of an output, headings documented in degrees.

use crate::support::trp;

/// The subcommands `trp --help` lists (all but `help`).
fn subcommands() -> Vec<String> {
    let out = trp(&["--help"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    let commands = text
        .split("Commands:")
        .nth(1)
        .expect("a Commands: section")
        .split("Options:")
        .next()
        .unwrap_or_default()
        .to_string();
    commands
        .lines()
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .filter(|name| name != "help")
        .collect()
}

/// The option lines of a help text: (the flags and value, the description).
fn options(help: &str) -> Vec<(String, String)> {
    let section = help.split("Options:").nth(1).unwrap_or_default();
    let mut found: Vec<(String, String)> = Vec::new();
    for line in section.lines() {
        let trimmed = line.trim_start();
        let is_option = trimmed.starts_with("--")
            || (trimmed.len() > 2 && trimmed.starts_with('-') && trimmed.as_bytes()[2] == b',');
        if is_option {
            // Flags and description are separated by two or more spaces.
            let (flags, description) = match trimmed.find("  ") {
                Some(at) => (&trimmed[..at], trimmed[at..].trim()),
                None => (trimmed, ""),
            };
            found.push((flags.to_string(), description.to_string()));
        } else if let Some(last) = found.last_mut() {
            // A description wrapped onto the next line.
            // clap's list of values is not a description.
            if last.1.is_empty() && !trimmed.starts_with("Possible values") {
                last.1 = trimmed.to_string();
            }
        }
    }
    found
}

#[test]
fn every_subcommand_follows_the_command_line_conventions() {
    let commands = subcommands();
    assert!(commands.len() >= 10, "{commands:?}");
    for command in &commands {
        let out = trp(&[command, "--help"]);
        assert!(out.status.success(), "trp {command} --help");
        let help = String::from_utf8_lossy(&out.stdout).into_owned();
        let opts = options(&help);
        assert!(!opts.is_empty(), "trp {command} --help lists no options");
        for (flags, description) in &opts {
            assert!(
                !description.is_empty(),
                "trp {command}: `{flags}` has no description"
            );
            assert!(
                !flags.contains("--out ") && !flags.ends_with("--out"),
                "trp {command}: `{flags}`: outputs are `-o, --output`"
            );
            if flags.starts_with("-o,") {
                assert!(
                    flags.starts_with("-o, --output"),
                    "trp {command}: `{flags}`: -o is always --output"
                );
            }
            if flags.contains("--output") {
                assert!(
                    flags.starts_with("-o, --output"),
                    "trp {command}: `{flags}`: --output has the short form -o"
                );
            }
            if flags.contains("--start") {
                assert!(
                    description.contains("degrees"),
                    "trp {command}: `{flags}`: headings are in degrees: {description}"
                );
            }
        }
    }
}
