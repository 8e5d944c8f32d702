//! The learning bias of a `learn` block, as data: what the learners read instead of the syntax.
//!
//! [`crate::learn`] checks each block against the program and builds one [`Bias`]: the target,
//! its head mode and the body modes (each argument's checked [`CheckedType`] and [`ArgMode`]), the
//! comparable types, and the [`Settings`] with Aleph's meanings, typed, range-checked and
//! defaulted. [`SETTINGS`] is the table behind both the checking and the book.

use crate::symbols::{CheckedType, DefId};
use trp_grammar::ast::{Mode, Span, Term};

/// The mode of one argument in a mode declaration (Aleph's `+`, `-`, `#`).
///
/// Distinct from the grammar's [`Mode`] (the syntax, shared with parameter lists) and the IR's
/// `PredMode` (only given or bound): this is what the learner may put in that position.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ArgMode {
    /// `+T`: a variable of type `T` already bound by the head or an earlier literal.
    Input,
    /// `-T`: a variable the literal binds (new or, where Aleph allows, an existing one).
    Output,
    /// `#T`: a constant of type `T`, chosen by the learner.
    Constant,
}

impl ArgMode {
    pub fn from_syntax(m: Mode) -> Self {
        match m {
            Mode::In => ArgMode::Input,
            Mode::Out => ArgMode::Output,
            Mode::Const => ArgMode::Constant,
        }
    }

    /// `+`, `-` or `#`, as written.
    pub fn symbol(self) -> char {
        match self {
            ArgMode::Input => '+',
            ArgMode::Output => '-',
            ArgMode::Constant => '#',
        }
    }
}

/// One argument (or the result) of a mode declaration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ModeArg {
    pub mode: ArgMode,
    pub ty: CheckedType,
}

/// How many solutions of a body literal the learner may use (Aleph's recall: `*` or a number).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Recall {
    /// Every solution (Aleph's `*`).
    All,
    /// At most this many (at least 1).
    AtMost(u32),
}

/// A checked `head` or `body` declaration: what it names, with every argument typed.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeDecl {
    /// The predicate, concept or TRP declared.
    pub def: DefId,
    pub name: String,
    pub args: Vec<ModeArg>,
    /// `-> #Action`, `-> -Meters`: the result of a function.
    pub result: Option<ModeArg>,
    /// From the block's `recall` setting; the grammar has no per-declaration recall.
    pub recall: Recall,
    /// The declared name as written (empty for a tree built in memory), for messages.
    pub span: Span,
}

/// Aleph's evaluation function for clauses (`set evalfn = ...`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum EvalFn {
    /// Positives covered minus negatives covered (Aleph's default).
    Coverage,
    /// Coverage minus the clause's length.
    Compression,
    /// The Laplace-corrected accuracy `(p + 1) / (p + n + 2)`.
    Laplace,
}

impl EvalFn {
    pub const ALL: [EvalFn; 3] = [EvalFn::Coverage, EvalFn::Compression, EvalFn::Laplace];

    pub fn name(self) -> &'static str {
        match self {
            EvalFn::Coverage => "coverage",
            EvalFn::Compression => "compression",
            EvalFn::Laplace => "laplace",
        }
    }
}

/// How many negatives an acceptable clause may cover (`set noise = ...`).
///
/// A number strictly between 0 and 1 is a fraction of the examples the clause covers (`noise =
/// 0.05`: at most one in twenty is a negative), which does not depend on the length of the
/// traces; a whole number is Aleph's meaning, a count of negatives (`noise = 3`; `0`: none).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Noise {
    /// At most this fraction (0 <= f < 1) of the examples a clause covers may be negatives.
    Fraction(f64),
    /// At most this many negatives.
    Count(u64),
}

impl Noise {
    /// Most negatives a clause covering `p` positives and `n` negatives may have, against `n`.
    pub fn allows(self, p: usize, n: usize) -> bool {
        match self {
            // The tolerance keeps `noise = 0.25` accepting exactly 1 negative in 4.
            Noise::Fraction(f) => (n as f64) <= f * (p + n) as f64 + 1e-9,
            Noise::Count(c) => (n as u64) <= c,
        }
    }
}

/// The settings of a `learn` block, each with its Aleph default unless the block sets it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    pub noise: Noise,
    /// Fewest positives an acceptable clause must cover (at least 1).
    pub minpos: u32,
    /// Lowest accuracy `p / (p + n)` of an acceptable clause (0..=1).
    pub minacc: f64,
    pub evalfn: EvalFn,
    /// Most literals in a clause, the head included.
    pub clauselength: u32,
    /// Most search nodes explored per clause.
    pub nodes: u32,
    /// Most layers of new variables (Aleph's `i`).
    pub i: u32,
    /// Recall of every body declaration.
    pub recall: Recall,
}

impl Default for Settings {
    /// Aleph's defaults.
    fn default() -> Self {
        Settings {
            noise: Noise::Count(0),
            minpos: 1,
            minacc: 0.0,
            evalfn: EvalFn::Coverage,
            clauselength: 4,
            nodes: 5000,
            i: 2,
            recall: Recall::All,
        }
    }
}

/// A checked `learn` block.
#[derive(Debug, Clone, PartialEq)]
pub struct Bias {
    /// The module of the block, and the block's index among its items.
    pub module: crate::load::ModuleId,
    pub item: usize,
    /// The TRP or concept to learn.
    pub target: DefId,
    pub target_name: String,
    /// The target's name in the block (`learn NAME`), for messages.
    pub target_span: Span,
    /// The `head` declaration (the last one, if the block has several).
    pub head: Option<ModeDecl>,
    /// The `body` declarations, in order.
    pub body: Vec<ModeDecl>,
    /// Types the learner may compare with constants (`X <= c`), in order, without repeats.
    pub compare: Vec<CheckedType>,
    pub settings: Settings,
    /// The names of the settings the block sets, in order (the rest are defaults).
    pub explicit: Vec<&'static str>,
}

/// What values a setting takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SettingKind {
    /// A number from 0 to 1, without unit.
    Fraction,
    /// A fraction below 1 or a whole count up to `max`, without unit ([`Noise`]).
    Noise { max: u64 },
    /// A whole number in `min..=max`, without unit.
    Count { min: u32, max: u32 },
    /// A whole number from 1 up, or `all` (Aleph's `*`).
    Recall { max: u32 },
    /// One of the evaluation functions.
    EvalFn,
}

/// One setting a `learn` block may have.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SettingInfo {
    pub name: &'static str,
    pub kind: SettingKind,
    /// The default, as written.
    pub default: &'static str,
    pub meaning: &'static str,
}

/// Every setting, in the order the book lists them.
pub const SETTINGS: &[SettingInfo] = &[
    SettingInfo {
        name: "noise",
        kind: SettingKind::Noise {
            max: 1_000_000_000,
        },
        default: "0",
        meaning: "most negatives an acceptable clause may cover: below 1, a fraction of the examples it covers (0.05); a whole number, a count (Aleph's meaning)",
    },
    SettingInfo {
        name: "minpos",
        kind: SettingKind::Count {
            min: 1,
            max: 1_000_000_000,
        },
        default: "1",
        meaning: "fewest positives an acceptable clause must cover",
    },
    SettingInfo {
        name: "minacc",
        kind: SettingKind::Fraction,
        default: "0",
        meaning: "lowest accuracy p / (p + n) of an acceptable clause",
    },
    SettingInfo {
        name: "evalfn",
        kind: SettingKind::EvalFn,
        default: "coverage",
        meaning: "how clauses are scored: coverage (p - n), compression (p - n - length) or laplace ((p + 1) / (p + n + 2))",
    },
    SettingInfo {
        name: "clauselength",
        kind: SettingKind::Count { min: 1, max: 32 },
        default: "4",
        meaning: "most literals in a clause, the head included",
    },
    SettingInfo {
        name: "nodes",
        kind: SettingKind::Count {
            min: 1,
            max: 100_000_000,
        },
        default: "5000",
        meaning: "most search nodes explored for one clause",
    },
    SettingInfo {
        name: "i",
        kind: SettingKind::Count { min: 1, max: 16 },
        default: "2",
        meaning: "most layers of new variables in a clause",
    },
    SettingInfo {
        name: "recall",
        kind: SettingKind::Recall { max: 1_000_000 },
        default: "all",
        meaning: "how many solutions of each body literal the learner may use",
    },
];

/// The setting named `name`, if there is one.
pub fn setting(name: &str) -> Option<&'static SettingInfo> {
    SETTINGS.iter().find(|s| s.name == name)
}

/// A setting's value, once checked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SettingValue {
    Fraction(f64),
    Noise(Noise),
    Count(u32),
    Recall(Recall),
    EvalFn(EvalFn),
}

/// Why a value does not fit a setting: the message's tail, after "`name` ...".
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BadValue {
    /// What the setting takes, e.g. "a number from 0 to 1".
    pub expected: String,
    /// What was written instead, e.g. "-5", "`abc`", "a number in metres".
    pub found: String,
}

fn describe(kind: SettingKind) -> String {
    match kind {
        SettingKind::Fraction => "a number from 0 to 1, without unit".to_string(),
        SettingKind::Noise { max } => {
            format!("a fraction below 1 or a whole count from 0 to {max}, without unit")
        }
        SettingKind::Count { min, max } => {
            format!("a whole number from {min} to {max}, without unit")
        }
        SettingKind::Recall { max } => format!("a whole number from 1 to {max}, or `all`"),
        SettingKind::EvalFn => {
            let names: Vec<String> = EvalFn::ALL
                .iter()
                .map(|e| format!("`{}`", e.name()))
                .collect();
            format!("one of {}", names.join(", "))
        }
    }
}

/// What a term is, for "found ..." in a message; literals as the one printer writes them.
fn found(term: &Term) -> String {
    match term {
        Term::Var(v) => format!("the variable `{}`", v.name),
        Term::Call { name, .. } => format!("a call of `{}`", name.name),
        other => format!("`{}`", trp_grammar::print_term(other)),
    }
}

/// Check a setting's value against its kind.
pub fn parse_value(info: &SettingInfo, term: &Term) -> Result<SettingValue, BadValue> {
    let bad = || BadValue {
        expected: describe(info.kind),
        found: found(term),
    };
    let number = match term {
        Term::Number {
            value, unit: None, ..
        } => Some(*value),
        _ => None,
    };
    let whole = |min: u32, max: u32| -> Option<u32> {
        let v = number?;
        (v.is_finite() && v.fract() == 0.0 && v >= f64::from(min) && v <= f64::from(max))
            .then_some(v as u32)
    };
    match info.kind {
        SettingKind::Fraction => number
            .filter(|v| (0.0..=1.0).contains(v))
            .map(SettingValue::Fraction)
            .ok_or_else(bad),
        SettingKind::Noise { max } => match number {
            // 0 is no negatives either way; the count reads as what it is.
            Some(v) if v > 0.0 && v < 1.0 => Ok(SettingValue::Noise(Noise::Fraction(v))),
            Some(v) if v.fract() == 0.0 && v >= 0.0 && v <= max as f64 => {
                Ok(SettingValue::Noise(Noise::Count(v as u64)))
            }
            _ => Err(bad()),
        },
        SettingKind::Count { min, max } => whole(min, max).map(SettingValue::Count).ok_or_else(bad),
        SettingKind::Recall { max } => match term {
            Term::Symbol(s) if s.name == "all" => Ok(SettingValue::Recall(Recall::All)),
            _ => whole(1, max)
                .map(|n| SettingValue::Recall(Recall::AtMost(n)))
                .ok_or_else(bad),
        },
        SettingKind::EvalFn => match term {
            Term::Symbol(s) => EvalFn::ALL
                .into_iter()
                .find(|e| e.name() == s.name)
                .map(SettingValue::EvalFn)
                .ok_or_else(bad),
            _ => Err(bad()),
        },
    }
}

impl Settings {
    /// Store a checked value (of the kind [`parse_value`] returns for `name`).
    pub fn set(&mut self, name: &str, value: SettingValue) {
        match (name, value) {
            ("noise", SettingValue::Noise(v)) => self.noise = v,
            ("minacc", SettingValue::Fraction(v)) => self.minacc = v,
            ("minpos", SettingValue::Count(n)) => self.minpos = n,
            ("clauselength", SettingValue::Count(n)) => self.clauselength = n,
            ("nodes", SettingValue::Count(n)) => self.nodes = n,
            ("i", SettingValue::Count(n)) => self.i = n,
            ("recall", SettingValue::Recall(r)) => self.recall = r,
            ("evalfn", SettingValue::EvalFn(e)) => self.evalfn = e,
            _ => {}
        }
    }
}

/// The settings table as markdown, for the book's language reference.
pub fn settings_table() -> String {
    let mut out =
        String::from("| setting | takes | default | meaning |\n| --- | --- | --- | --- |\n");
    for s in SETTINGS {
        out.push_str(&format!(
            "| `{}` | {} | `{}` | {} |\n",
            s.name,
            describe(s.kind),
            s.default,
            s.meaning
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use trp_grammar::ast::{Ident, Span, Unit};

    fn num(v: f64) -> Term {
        Term::Number {
            value: v,
            unit: None,
            span: Span::new(0, 0),
            id: trp_grammar::ast::AstId::DUMMY,
        }
    }

    fn sym(s: &str) -> Term {
        Term::Symbol(Ident::new(s, Span::new(0, 0)))
    }

    fn info(name: &str) -> &'static SettingInfo {
        setting(name).expect("a setting")
    }

    #[test]
    fn the_defaults_agree_with_the_table() {
        let d = Settings::default();
        for s in SETTINGS {
            let term = match s.default.parse::<f64>() {
                Ok(v) => num(v),
                Err(_) => sym(s.default),
            };
            let mut from_table = d;
            from_table.set(s.name, parse_value(s, &term).expect("default parses"));
            assert_eq!(from_table, d, "{}", s.name);
        }
    }

    #[test]
    fn values_are_typed_and_ranged() {
        assert_eq!(
            parse_value(info("noise"), &num(0.05)),
            Ok(SettingValue::Noise(Noise::Fraction(0.05)))
        );
        assert_eq!(
            parse_value(info("noise"), &num(3.0)),
            Ok(SettingValue::Noise(Noise::Count(3)))
        );
        assert_eq!(
            parse_value(info("noise"), &num(0.0)),
            Ok(SettingValue::Noise(Noise::Count(0)))
        );
        let e = parse_value(info("noise"), &num(-5.0)).unwrap_err();
        assert_eq!(e.found, "`-5`");
        assert!(e.expected.contains("a fraction below 1 or a whole count"));
        // Neither a fraction nor a count.
        assert!(parse_value(info("noise"), &num(2.5)).is_err());
        assert!(parse_value(info("noise"), &num(f64::NAN)).is_err());
        assert!(parse_value(info("noise"), &sym("lots")).is_err());
        let e = parse_value(info("minpos"), &sym("abc")).unwrap_err();
        assert_eq!(e.found, "`abc`");
        let e = parse_value(info("clauselength"), &num(1e308)).unwrap_err();
        assert_eq!(e.found, "`1e308`");
        assert!(parse_value(info("clauselength"), &num(4.5)).is_err());
        assert!(parse_value(info("clauselength"), &num(f64::NAN)).is_err());
        let metres = Term::Number {
            value: 5.0,
            unit: Some(Unit::M),
            span: Span::new(0, 0),
            id: trp_grammar::ast::AstId::DUMMY,
        };
        assert_eq!(
            parse_value(info("minpos"), &metres).unwrap_err().found,
            "`5 m`"
        );
        assert_eq!(
            parse_value(info("evalfn"), &sym("laplace")),
            Ok(SettingValue::EvalFn(EvalFn::Laplace))
        );
        assert!(parse_value(info("evalfn"), &sym("accuracy")).is_err());
        assert_eq!(
            parse_value(info("recall"), &sym("all")),
            Ok(SettingValue::Recall(Recall::All))
        );
        assert_eq!(
            parse_value(info("recall"), &num(3.0)),
            Ok(SettingValue::Recall(Recall::AtMost(3)))
        );
        assert!(parse_value(info("recall"), &num(0.0)).is_err());
    }
}
