//! The ordered ILP learner: a first-match rule list (a basic TRP or a concept) learned from
//! labelled states, driven by a learning bias (Aleph's modes and settings).
//!
//! A [`Problem`] says what to learn (the [`Target`] and its classes: actions or a concept's
//! values), from what (the [`BodyMode`]s, evaluated by the program's own background knowledge:
//! nav built-ins through `trp_runtime::nav`, concepts, TRPs and `pred`s through the compiler's
//! interpreter) and how ([`Settings`]). [`learn`] returns a [`Learned`] rule list; [`emit`]
//! turns it into AST for the one printer.
//!
//! The pipeline, one module a step:
//! * [`background`]: one call of a body literal on one state (built-ins directly, the rest by
//!   probe TRPs run by the interpreter).
//! * [`bottom`]: the literal instances the modes allow up to depth `i` (`-` outputs feeding `+`
//!   inputs), and each state's facts: every instance's solutions, computed once per state.
//! * [`search`]: clause evaluation on those facts, exact cut points for thresholds and `#`
//!   constants, best-first refinement of one rule.
//! * [`cover`]: ordered sequential covering, the rule list and its default.
//! * [`emit`]: the rule list as AST.
//! * [`bias`]: a `learn` block and the compiled program to a [`Problem`].
//!
//! Examples follow the paper's Algorithm 1: each state is a positive of its label's class and a
//! negative of every other class (the action replaced by each other action), so one label per
//! state is all the learner stores.

pub mod background;
pub mod bias;
pub mod bottom;
pub mod cover;
pub mod emit;
pub mod search;

use std::sync::Arc;
pub use trp_compiler::bias::ArgMode;
use trp_compiler::ir::{ConceptId, PredId, Program, TrpId};
pub use trp_compiler::ir::{RegType, Value};
use trp_runtime::nav::Builtin;
use trp_runtime::State;

/// `+State`, `-Meters`, `#Zone`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ModeArg {
    pub mode: ArgMode,
    pub ty: RegType,
}

/// What evaluates a body literal.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BgRef {
    /// A nav built-in, called through `trp_runtime::nav`.
    Builtin(Builtin),
    /// A concept of the program, evaluated by the interpreter.
    Concept(ConceptId),
    /// A TRP's output, evaluated by the interpreter.
    Trp(TrpId),
    /// A clause-defined predicate (a test: every argument an input), run by the interpreter.
    Pred(PredId),
}

/// A `body` entry of the bias: a literal the learner may add.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyMode {
    /// The name as written in source.
    pub name: String,
    pub bg: BgRef,
    /// One per parameter of the predicate.
    pub args: Vec<ModeArg>,
    /// The result of a function (`-> #Zone`, `-> -Meters`).
    pub result: Option<ModeArg>,
    /// Most solutions kept per call (Aleph's recall); `None` keeps every solution.
    pub recall: Option<usize>,
    /// Where the entry was written (`file:line`), for messages.
    pub origin: String,
}

impl BodyMode {
    /// The modes of the outputs a call binds, in order: `-`/`#` parameters, then the result.
    pub fn outputs(&self) -> impl Iterator<Item = ModeArg> + '_ {
        self.args
            .iter()
            .filter(|a| a.mode == ArgMode::Output)
            .copied()
            .chain(self.result)
    }
}

/// Whether the learned item is a TRP or a concept.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TargetKind {
    Trp,
    Concept,
}

/// The item to learn.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    pub name: String,
    pub kind: TargetKind,
    /// The name of the item's one `State` parameter, used as the head variable.
    pub param: String,
    /// The values a rule may answer (actions or the concept's values), in declaration order;
    /// [`Example::class`] indexes this list.
    pub classes: Vec<Value>,
}

/// The evaluation function ranking clauses (Aleph's `evalfn`): the compiler's, which checks
/// `set evalfn = ...`.
pub use trp_compiler::bias::EvalFn;

/// How many covered negatives a rule may have (Aleph's `noise`): the compiler's, which checks
/// `set noise = ...` (a fraction below 1, or a whole count).
pub use trp_compiler::bias::Noise;

/// The settings of a `learn` block, with Aleph's defaults.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    pub noise: Noise,
    /// Least positives a rule covers.
    pub minpos: usize,
    /// Least accuracy `P / (P + N)` of a rule.
    pub minacc: f64,
    pub evalfn: EvalFn,
    /// Most literals of a clause, head included.
    pub clauselength: usize,
    /// Most clauses evaluated in one rule's search.
    pub nodes: usize,
    /// Most layers of new variables (`-` outputs feeding `+` inputs).
    pub i: usize,
}

impl Default for Settings {
    /// Aleph 5's defaults.
    fn default() -> Self {
        Settings {
            noise: Noise::Count(0),
            minpos: 1,
            minacc: 0.0,
            evalfn: EvalFn::Coverage,
            clauselength: 4,
            nodes: 5000,
            i: 2,
        }
    }
}

impl Settings {
    /// Whether a rule covering `p` positives and `n` negatives may be kept.
    pub fn acceptable(&self, p: usize, n: usize) -> bool {
        if p == 0 || p < self.minpos {
            return false;
        }
        let covered = (p + n) as f64;
        if (p as f64) / covered < self.minacc {
            return false;
        }
        self.noise.allows(p, n)
    }

    /// The score of a clause with `len` body literals.
    pub fn score(&self, p: usize, n: usize, len: usize) -> f64 {
        let (p, n) = (p as f64, n as f64);
        match self.evalfn {
            EvalFn::Coverage => p - n,
            EvalFn::Compression => p - n - len as f64,
            EvalFn::Laplace => (p + 1.0) / (p + n + 2.0),
        }
    }

    /// The best score any refinement (at least one more literal) of a clause covering `p`
    /// positives could reach: it keeps every positive and loses every negative.
    pub fn bound(&self, p: usize, len: usize) -> f64 {
        let p = p as f64;
        match self.evalfn {
            EvalFn::Coverage => p,
            EvalFn::Compression => p - (len + 1) as f64,
            EvalFn::Laplace => (p + 1.0) / (p + 2.0),
        }
    }
}

/// One labelled state. `origin` names where it came from (`file:line`) for messages.
#[derive(Debug, Clone, PartialEq)]
pub struct Example {
    pub state: State,
    pub class: u32,
}

/// Everything the learner needs.
#[derive(Debug, Clone)]
pub struct Problem {
    /// The checked program whose concepts, TRPs and predicates are the background knowledge.
    pub program: Arc<Program>,
    pub target: Target,
    pub modes: Vec<BodyMode>,
    /// Types whose variables may be compared with learned thresholds (`compare`).
    pub compare: Vec<RegType>,
    pub settings: Settings,
    pub examples: Vec<Example>,
}

/// Why a problem cannot be learned.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LearnError {
    #[error("no examples to learn `{0}` from")]
    NoExamples(String),
    #[error("no class of `{target}` has {minpos} or more positive examples (minpos)")]
    NoPositives { target: String, minpos: usize },
    #[error("{origin}: body `{name}` holds in no example: no literal of this mode can be used")]
    ModeNeverHolds { name: String, origin: String },
    #[error("{origin}: body `{name}`: {message}")]
    UnsupportedMode {
        name: String,
        origin: String,
        message: String,
    },
    #[error("the modes allow more than {0} literals; lower `i` or remove body entries")]
    TooManyLiterals(usize),
    #[error("{0}")]
    Bias(String),
}

/// A literal of a learned rule, ready to print: clause variables are numbered from 0 in order
/// of first binding, and `Var(v)` never appears before the literal that binds `v`.
#[derive(Debug, Clone, PartialEq)]
pub enum BodyLit {
    /// A call of body mode `mode`: one term per parameter, and the result's.
    Call {
        mode: usize,
        args: Vec<ArgTerm>,
        result: Option<ArgTerm>,
    },
    /// `X <= c` or `X >= c` (`c` in SI units).
    Cmp {
        var: u32,
        ty: RegType,
        le: bool,
        value: f64,
    },
}

/// One argument of a learned call.
#[derive(Debug, Clone, PartialEq)]
pub enum ArgTerm {
    /// The head's state parameter.
    Head,
    /// A clause variable (bound here if in an output position).
    Var(u32, RegType),
    /// An output nothing else reads (`_`).
    Unused,
    Const(Value),
}

/// One learned rule with its first-match coverage: the examples it fires on that no earlier
/// rule took, `pos` of them labelled with its class.
#[derive(Debug, Clone, PartialEq)]
pub struct LearnedRule {
    pub class: u32,
    pub body: Vec<BodyLit>,
    pub pos: usize,
    pub neg: usize,
}

/// A learned first-match rule list; the last rule has an empty body (the default).
#[derive(Debug, Clone, PartialEq)]
pub struct Learned {
    pub target: Target,
    pub modes: Vec<BodyMode>,
    pub rules: Vec<LearnedRule>,
    /// The rules as the search found them (parallel to `rules`), for [`classify`].
    pub clauses: Vec<search::Clause>,
    /// Examples, and how many the list labels correctly (first match).
    pub examples: usize,
    pub correct: usize,
    /// Calls of background knowledge the interpreter abandoned (counted as no solution).
    pub faults: u64,
}

impl Learned {
    /// Training first-match accuracy.
    pub fn accuracy(&self) -> f64 {
        if self.examples == 0 {
            0.0
        } else {
            self.correct as f64 / self.examples as f64
        }
    }
}

/// What the learner reports while it works (for a progress bar).
pub trait Progress: Sync {
    /// `done` of `total` states have their facts computed.
    fn facts(&self, _done: usize, _total: usize) {}
    /// A rule was added to the list (0-based index).
    fn rule(&self, _index: usize) {}
}

/// A [`Progress`] that reports nothing.
pub struct Quiet;
impl Progress for Quiet {}

/// Learn the rule list of `problem`. Deterministic: the same problem gives the same list.
pub fn learn(problem: &Problem) -> Result<Learned, LearnError> {
    learn_with(problem, &Quiet)
}

/// [`learn`], reporting progress.
pub fn learn_with(problem: &Problem, progress: &dyn Progress) -> Result<Learned, LearnError> {
    if problem.examples.is_empty() {
        return Err(LearnError::NoExamples(problem.target.name.clone()));
    }
    let bg = background::Background::new(&problem.program, &problem.modes)?;
    let insts = bottom::Instances::build(&problem.modes, &problem.settings, &problem.program)?;
    let (facts, faults) = bottom::compute_facts(&bg, &insts, &problem.examples, progress);
    insts.check_modes_hold(&problem.modes, &facts)?;
    let mut learned = cover::cover(problem, &insts, &facts, progress)?;
    learned.faults = faults;
    Ok(learned)
}

/// The first-match class of each state under `learned` (the default when nothing fires),
/// evaluating the rules with the same background knowledge: for measuring test accuracy.
pub fn classify(
    problem: &Problem,
    learned: &Learned,
    states: &[State],
) -> Result<Vec<u32>, LearnError> {
    let bg = background::Background::new(&problem.program, &problem.modes)?;
    let examples: Vec<Example> = states
        .iter()
        .map(|s| Example {
            state: s.clone(),
            class: 0,
        })
        .collect();
    let insts = bottom::Instances::build(&problem.modes, &problem.settings, &problem.program)?;
    let (facts, _) = bottom::compute_facts(&bg, &insts, &examples, &Quiet);
    Ok(search::classify(&insts, &facts, learned))
}
