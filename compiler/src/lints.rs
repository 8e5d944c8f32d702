//! Lints: warnings about programs that are valid but probably not what was meant.
//!
//! * W0001 a rule can never fire: an earlier rule's condition is implied by its own (every
//!   earlier literal appears in it, or is a threshold on the same term that its threshold
//!   implies, e.g. `D <= 0.5 m` before `D <= 0.3 m`), so the earlier rule always fires first;
//! * W0002 a TRP (or concept) may find no rule: no unconditional last rule and the conditions
//!   do not obviously cover every case (one enum-valued function compared with each value);
//! * W0003 an enum, predicate, concept or TRP is never used (TRPs and concepts of the files
//!   named by the user are entry points and never reported);
//! * W0004 an import is never used;
//! * W0005 a variable appears once in a rule (a typo, or write `_` / `_Name`).
//!
//! The passes report [`Finding`]s, a few words each, not [`Diagnostic`]s: a generated file can
//! have a finding on every one of 20,000 rules, of which the per-file cap shows 100, and the
//! text of a diagnostic (message, labels, notes, help, fix) is about a kilobyte. The caller
//! renders only the findings it shows ([`Finding::render`]).

use crate::codes;
use crate::diagnostics::{Diagnostic, FileId};
use crate::load::{Loaded, ModuleKind};
use crate::symbols::{CheckedType, DefId, DefKind, ImportKind, Symbols};
use crate::types::{Res, Resolutions};
use std::collections::{HashMap, HashSet};
use trp_grammar::ast::{CmpOp, ItemKind, Literal, PredBody, Span, Term, TrpRuleKind, Unit};
use trp_grammar::{Equivalence, Structurally};

/// A lint found, with what its diagnostic needs and nothing rendered yet.
#[derive(Debug, Clone, PartialEq)]
pub enum Finding<'a> {
    /// W0001: `rule` can never fire, because the earlier rule `by` always fires first.
    Shadowed {
        file: FileId,
        rule: Span,
        by: Span,
        /// `by` has no condition at all.
        by_unconditional: bool,
    },
    /// W0002: the TRP or concept `name` may find no rule that applies.
    NoRuleMayApply {
        file: FileId,
        name: &'a str,
        at: Span,
        concept: bool,
    },
    /// W0003: a definition that nothing uses.
    UnusedDefinition {
        file: FileId,
        at: Span,
        kind: DefKind,
        name: &'a str,
    },
    /// W0004: an import that nothing uses; `name` is `None` for a `*` import.
    UnusedImport {
        file: FileId,
        at: Span,
        name: Option<&'a str>,
    },
    /// W0005: the variable `name` appears once in its rule.
    Singleton {
        file: FileId,
        at: Span,
        name: &'a str,
    },
}

impl Finding<'_> {
    /// The file and the span the diagnostic points at (what diagnostics are sorted by).
    pub fn place(&self) -> (FileId, Span) {
        match *self {
            Finding::Shadowed { file, rule, .. } => (file, rule),
            Finding::NoRuleMayApply { file, at, .. }
            | Finding::UnusedDefinition { file, at, .. }
            | Finding::UnusedImport { file, at, .. }
            | Finding::Singleton { file, at, .. } => (file, at),
        }
    }

    /// The finding's diagnostic, every lint a warning.
    pub fn render(&self) -> Diagnostic {
        match *self {
            Finding::Shadowed {
                file,
                rule,
                by,
                by_unconditional,
            } => {
                let why = if by_unconditional {
                    "this rule has no condition, so it always fires"
                } else {
                    "whenever the later condition holds, this one holds too"
                };
                Diagnostic::warning(codes::SHADOWED_RULE, "this rule can never fire")
                    .at(file, rule, "never reached")
                    .label(file, by, why)
                    .note("rules are tried top-down and the first whose condition holds fires")
                    .help("move the more specific rule above the more general one, or remove it")
            }
            Finding::NoRuleMayApply {
                file,
                name,
                at,
                concept,
            } => {
                let d = if concept {
                    Diagnostic::warning(
                        codes::NO_RULE_MAY_APPLY,
                        format!("concept `{name}` may have no value"),
                    )
                } else {
                    Diagnostic::warning(
                        codes::NO_RULE_MAY_APPLY,
                        format!("TRP `{name}` may find no rule that applies"),
                    )
                };
                let d = d.at(file, at, "no rule applies when every condition fails");
                if concept {
                    d.note("then every condition that reads the concept fails")
                        .help("end the concept with an unconditional rule, e.g. `obstacle_free.`")
                } else {
                    d.note("then the tick answers `stop` and flags `no_rule`")
                        .help("end the TRP with an unconditional rule, e.g. `stop.`")
                }
            }
            Finding::UnusedDefinition {
                file,
                at,
                kind,
                name,
            } => Diagnostic::warning(
                codes::UNUSED_DEFINITION,
                format!("{} `{name}` is never used", kind.describe()),
            )
            .at(file, at, "defined here")
            .help("remove it, or use it"),
            Finding::UnusedImport { file, at, name } => {
                let what = match name {
                    Some(name) => format!("`{name}` is imported but never used"),
                    None => "nothing imported by this `*` is used".to_string(),
                };
                Diagnostic::warning(codes::UNUSED_IMPORT, what)
                    .at(file, at, "unused import")
                    .help("remove it from the `use`")
            }
            Finding::Singleton { file, at, name } => Diagnostic::warning(
                codes::SINGLETON,
                format!("variable `{name}` is used only once"),
            )
            .at(file, at, "singleton variable")
            .help(format!(
                "if no other literal needs it, write `_` or `_{name}`"
            ))
            .fix(file, at, underscored(name)),
        }
    }
}

/// Every lint of the checked definitions, in the order the passes find them.
pub fn run<'a>(
    loaded: &'a Loaded,
    symbols: &'a Symbols,
    res: &Resolutions,
    diags: &mut Vec<Finding<'a>>,
) {
    let mut ids: Vec<DefId> = res.checked.iter().copied().collect();
    ids.sort_unstable();
    for &id in &ids {
        let def = symbols.def(id);
        let module = &loaded.modules[def.module];
        let Some(item) = module.ast.items.get(def.item) else {
            continue;
        };
        let file = module.file;
        let params: HashSet<&str> = symbols
            .sig(id)
            .params
            .iter()
            .map(|p| p.name.as_str())
            .collect();
        match &item.kind {
            ItemKind::Trp(t) => {
                let rules: Vec<(&[Literal], Span)> = t
                    .rules
                    .iter()
                    .map(|r| match &r.kind {
                        TrpRuleKind::Goal { condition } => (condition.as_slice(), r.span),
                        TrpRuleKind::Action { condition, .. } => (condition.as_slice(), r.span),
                    })
                    .collect();
                shadowed(file, &rules, diags);
                if may_find_no_rule(def.module, symbols, res, &rules) {
                    diags.push(Finding::NoRuleMayApply {
                        file,
                        name: &t.name.name,
                        at: t.name.span,
                        concept: false,
                    });
                }
                for r in &t.rules {
                    let mut counts = Counts::default();
                    match &r.kind {
                        TrpRuleKind::Goal { condition } => counts.body(condition),
                        TrpRuleKind::Action { action, condition } => {
                            counts.body(condition);
                            action.args.iter().flatten().for_each(|a| counts.term(a));
                        }
                    }
                    counts.report(file, &params, diags);
                }
            }
            ItemKind::Concept(c) => {
                let rules: Vec<(&[Literal], Span)> = c
                    .rules
                    .iter()
                    .map(|r| (r.body.as_slice(), r.span))
                    .collect();
                shadowed(file, &rules, diags);
                if may_find_no_rule(def.module, symbols, res, &rules) {
                    diags.push(Finding::NoRuleMayApply {
                        file,
                        name: &c.name.name,
                        at: c.name.span,
                        concept: true,
                    });
                }
                for r in &c.rules {
                    let mut counts = Counts::default();
                    counts.body(&r.body);
                    counts.term(&r.value);
                    counts.report(file, &params, diags);
                }
            }
            ItemKind::Pred(p) => {
                if let PredBody::Clauses { clauses, .. } = &p.body {
                    for c in clauses {
                        let mut counts = Counts::default();
                        c.args.iter().for_each(|a| counts.term(a));
                        c.result.iter().for_each(|a| counts.term(a));
                        counts.body(&c.body);
                        counts.report(file, &HashSet::new(), diags);
                    }
                }
            }
            _ => {}
        }
    }
    unused_defs(loaded, symbols, res, diags);
    unused_imports(loaded, symbols, res, diags);
}

/// Occurrences of named variables in one rule.
#[derive(Default)]
struct Counts<'a> {
    seen: HashMap<&'a str, (usize, Span)>,
    order: Vec<&'a str>,
}

impl<'a> Counts<'a> {
    fn body(&mut self, body: &'a [Literal]) {
        for lit in body {
            match lit {
                Literal::Call { args, .. } => args.iter().for_each(|a| self.term(a)),
                Literal::Compare { lhs, rhs, .. } => {
                    self.term(lhs);
                    self.term(rhs);
                }
                Literal::Not { body, .. } => self.body(body),
            }
        }
    }

    fn term(&mut self, t: &'a Term) {
        match t {
            Term::Var(v) if !v.name.starts_with('_') => {
                let e = self.seen.entry(v.name.as_str()).or_insert_with(|| {
                    self.order.push(v.name.as_str());
                    (0, v.span)
                });
                e.0 += 1;
            }
            Term::Call { args, .. } => args.iter().for_each(|a| self.term(a)),
            _ => {}
        }
    }

    fn report(&self, file: FileId, params: &HashSet<&str>, diags: &mut Vec<Finding<'a>>) {
        for &name in &self.order {
            if params.contains(name) {
                continue;
            }
            if let Some(&(1, at)) = self.seen.get(name) {
                diags.push(Finding::Singleton { file, at, name });
            }
        }
    }
}

/// `T op c` as (T's key, the interval of values it allows).
fn threshold(l: &Literal) -> Option<(&Term, Interval)> {
    let Literal::Compare { lhs, op, rhs, .. } = l else {
        return None;
    };
    let number = |t: &Term| match t {
        Term::Number { value, unit, .. } => Some(match unit {
            Some(Unit::Deg) => value.to_radians(),
            _ => *value,
        }),
        _ => None,
    };
    let (term, op, c) = match (number(lhs), number(rhs)) {
        (None, Some(c)) => (lhs, *op, c),
        (Some(c), None) => (rhs, flip(*op), c),
        _ => return None,
    };
    Interval::of(op, c).map(|i| (term, i))
}

/// How the lints compare literals and terms: as written but for spans, layout and comments,
/// variables by name (the rules of one TRP share its parameters), and degrees as the
/// radians they are (`90 deg` is `1.5707963267948966 rad`).
const SAME: Equivalence = Equivalence {
    angles_in_radians: true,
    ..Equivalence::STRUCTURAL
};

fn same_lit(a: &Literal, b: &Literal) -> bool {
    SAME.eq(a, b)
}

fn same_term(a: &Term, b: &Term) -> bool {
    SAME.eq(a, b)
}

fn flip(op: CmpOp) -> CmpOp {
    match op {
        CmpOp::Lt => CmpOp::Gt,
        CmpOp::Le => CmpOp::Ge,
        CmpOp::Gt => CmpOp::Lt,
        CmpOp::Ge => CmpOp::Le,
        other => other,
    }
}

/// A set of reals `lo..hi`, each end open or closed.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Interval {
    lo: f64,
    lo_closed: bool,
    hi: f64,
    hi_closed: bool,
}

impl Interval {
    fn of(op: CmpOp, c: f64) -> Option<Interval> {
        let inf = f64::INFINITY;
        Some(match op {
            CmpOp::Lt => Interval {
                lo: -inf,
                lo_closed: false,
                hi: c,
                hi_closed: false,
            },
            CmpOp::Le => Interval {
                lo: -inf,
                lo_closed: false,
                hi: c,
                hi_closed: true,
            },
            CmpOp::Gt => Interval {
                lo: c,
                lo_closed: false,
                hi: inf,
                hi_closed: false,
            },
            CmpOp::Ge => Interval {
                lo: c,
                lo_closed: true,
                hi: inf,
                hi_closed: false,
            },
            CmpOp::Eq => Interval {
                lo: c,
                lo_closed: true,
                hi: c,
                hi_closed: true,
            },
            CmpOp::Ne => return None,
        })
    }

    /// Every value of `self` is in `other`.
    fn within(self, other: Interval) -> bool {
        let lo_ok =
            self.lo > other.lo || (self.lo == other.lo && (other.lo_closed || !self.lo_closed));
        let hi_ok =
            self.hi < other.hi || (self.hi == other.hi && (other.hi_closed || !self.hi_closed));
        lo_ok && hi_ok
    }
}

/// A literal prepared for implication tests, once per literal: for a threshold, its term
/// and interval.
struct Prepared<'a> {
    lit: &'a Literal,
    threshold: Option<(&'a Term, Interval)>,
}

impl<'a> Prepared<'a> {
    fn new(lit: &'a Literal) -> Self {
        Prepared {
            lit,
            threshold: threshold(lit),
        }
    }

    /// Does this (later) literal imply `earlier`?
    fn implies(&self, earlier: &Prepared<'_>) -> bool {
        match (self.threshold, earlier.threshold) {
            (Some((lt, li)), Some((et, ei))) if same_term(lt, et) && li.within(ei) => true,
            _ => same_lit(self.lit, earlier.lit),
        }
    }
}

/// Structural hashes with foldhash's fixed seed: the walk feeds many small pieces, which
/// SipHash made the better part of the shadowing lint's time.
fn structural_hash<T: trp_grammar::Structural>(t: &T) -> u64 {
    use std::hash::{BuildHasher, Hasher};
    let mut h = crate::types::FastHash::default().build_hasher();
    SAME.hash(t, &mut h);
    h.finish()
}

fn lit_hash(l: &Literal) -> u64 {
    structural_hash(l)
}

fn term_hash(t: &Term) -> u64 {
    structural_hash(t)
}

/// The literals of a later rule, indexed by structural hash when there are many, so that
/// "is this earlier literal implied?" costs a lookup, not a scan.
struct LaterIndex<'p, 'a> {
    lits: &'p [Prepared<'a>],
    /// `None` for short rules, where a scan is cheaper than hashing.
    maps: Option<LaterMaps<'p, 'a>>,
}

struct LaterMaps<'p, 'a> {
    exact: HashMap<u64, Vec<&'p Prepared<'a>>>,
    thresholds: HashMap<u64, Vec<&'p Prepared<'a>>>,
}

/// Rules with more literals than this are indexed.
const SCAN_LIMIT: usize = 16;

impl<'p, 'a> LaterIndex<'p, 'a> {
    fn new(lits: &'p [Prepared<'a>]) -> Self {
        let maps = (lits.len() > SCAN_LIMIT).then(|| {
            let mut exact: HashMap<u64, Vec<&Prepared>> = HashMap::new();
            let mut thresholds: HashMap<u64, Vec<&Prepared>> = HashMap::new();
            for p in lits {
                exact.entry(lit_hash(p.lit)).or_default().push(p);
                if let Some((t, _)) = p.threshold {
                    thresholds.entry(term_hash(t)).or_default().push(p);
                }
            }
            LaterMaps { exact, thresholds }
        });
        LaterIndex { lits, maps }
    }

    /// Does some literal of the later rule imply `earlier`?
    fn implies(&self, earlier: &Prepared<'_>) -> bool {
        let Some(maps) = &self.maps else {
            return self.lits.iter().any(|l| l.implies(earlier));
        };
        let exact = maps.exact.get(&lit_hash(earlier.lit)).into_iter().flatten();
        let thresholds = earlier
            .threshold
            .and_then(|(t, _)| maps.thresholds.get(&term_hash(t)))
            .into_iter()
            .flatten();
        exact.chain(thresholds).any(|l| l.implies(earlier))
    }
}

/// Report each rule whose condition implies an earlier rule's condition.
///
/// Comparing every pair is quadratic (20,000 rules took 15 s), so earlier rules are grouped by
/// their skeleton (the hashes of their exact literals and of the terms they compare with a
/// constant). A later rule can only be shadowed by a group whose skeleton its own literals
/// contain, and in a group whose rules each compare one term once, "does an earlier interval
/// contain mine?" is answered by the group's widest intervals ([`Reach`]). Only a group that
/// may shadow is scanned, in rule order, with the exact test, so the earliest shadowing rule is
/// the one reported.
fn shadowed(file: FileId, rules: &[(&[Literal], Span)], diags: &mut Vec<Finding<'_>>) {
    let prepared: Vec<Vec<Prepared>> = rules
        .iter()
        .map(|(lits, _)| lits.iter().map(Prepared::new).collect())
        .collect();
    let shapes: Vec<Shape> = prepared.iter().map(|p| Shape::of(p)).collect();
    let mut groups: Vec<Group> = Vec::new();
    let mut group_of: HashMap<&Skeleton, usize> = HashMap::new();
    for (j, (_, later_span)) in rules.iter().enumerate() {
        let later = LaterIndex::new(&prepared[j]);
        let mine = &shapes[j];
        let may_shadow = |g: &&Group| g.may_contain(&prepared[j]);
        let first_shadowing = |g: &Group| {
            g.members
                .iter()
                .copied()
                .find(|&i| prepared[i].iter().all(|e| later.implies(e)))
        };
        let shadow = match mine.sub_skeletons(groups.len()) {
            Some(keys) => keys
                .iter()
                .filter_map(|k| group_of.get(k).map(|&g| &groups[g]))
                .filter(may_shadow)
                .filter_map(first_shadowing)
                .min(),
            None => groups
                .iter()
                .filter(|g| g.skeleton.within(mine))
                .filter(may_shadow)
                .filter_map(first_shadowing)
                .min(),
        };
        if let Some(i) = shadow {
            diags.push(Finding::Shadowed {
                file,
                rule: *later_span,
                by: rules[i].1,
                by_unconditional: prepared[i].is_empty(),
            });
        }
        let g = *group_of.entry(&mine.skeleton).or_insert_with(|| {
            groups.push(Group::new(mine.skeleton.clone()));
            groups.len() - 1
        });
        groups[g].add(j, &prepared[j]);
    }
}

/// What a rule's condition is made of, constants aside: the structural hashes of its literals
/// that are not thresholds, and of the terms its thresholds compare (each sorted, no repeats).
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
struct Skeleton {
    exact: Vec<u64>,
    compared: Vec<u64>,
}

impl Skeleton {
    /// Could a rule of this skeleton be implied by `later`? (Necessary, not sufficient: the
    /// exact test decides.) An earlier exact literal may be a later threshold written the same
    /// way, hence `later.all`.
    fn within(&self, later: &Shape) -> bool {
        subset(&self.exact, &later.all) && subset(&self.compared, &later.skeleton.compared)
    }
}

/// A rule's skeleton and the hashes of all its literals, thresholds included.
struct Shape {
    skeleton: Skeleton,
    all: Vec<u64>,
}

/// Past this many candidate skeletons, scanning the groups is cheaper than enumerating.
const MAX_SUB_SKELETONS: usize = 1 << 10;

impl Shape {
    fn of(lits: &[Prepared]) -> Shape {
        let sorted = |mut v: Vec<u64>| {
            v.sort_unstable();
            v.dedup();
            v
        };
        Shape {
            skeleton: Skeleton {
                exact: sorted(
                    lits.iter()
                        .filter(|p| p.threshold.is_none())
                        .map(|p| lit_hash(p.lit))
                        .collect(),
                ),
                compared: sorted(
                    lits.iter()
                        .filter_map(|p| p.threshold.map(|(t, _)| term_hash(t)))
                        .collect(),
                ),
            },
            all: sorted(lits.iter().map(|p| lit_hash(p.lit)).collect()),
        }
    }

    /// Every skeleton an earlier rule implied by this one could have, when there are fewer
    /// of them than `groups` (else `None`: scan the groups).
    fn sub_skeletons(&self, groups: usize) -> Option<Vec<Skeleton>> {
        let bits = self.all.len() + self.skeleton.compared.len();
        let count = 1usize.checked_shl(u32::try_from(bits).ok()?)?;
        if count > groups || count > MAX_SUB_SKELETONS {
            return None;
        }
        let pick = |set: &[u64], mask: usize| -> Vec<u64> {
            set.iter()
                .enumerate()
                .filter(|(k, _)| mask & (1 << k) != 0)
                .map(|(_, h)| *h)
                .collect()
        };
        let compared = &self.skeleton.compared;
        let mut keys = Vec::with_capacity(count);
        for e in 0..1usize << self.all.len() {
            for c in 0..1usize << compared.len() {
                keys.push(Skeleton {
                    exact: pick(&self.all, e),
                    compared: pick(compared, c),
                });
            }
        }
        Some(keys)
    }
}

/// Every element of sorted `a` is in sorted `b`.
fn subset(a: &[u64], b: &[u64]) -> bool {
    let mut rest = b.iter();
    a.iter().all(|x| rest.by_ref().any(|y| y == x))
}

/// The earlier rules of one skeleton, in order.
struct Group {
    skeleton: Skeleton,
    members: Vec<usize>,
    /// While every member compares the one term of the skeleton exactly once: the widest
    /// intervals seen so far. `None` otherwise, and then any member may shadow.
    reach: Option<Reach>,
}

impl Group {
    fn new(skeleton: Skeleton) -> Group {
        let reach = (skeleton.compared.len() == 1).then(Reach::default);
        Group {
            skeleton,
            members: Vec::new(),
            reach,
        }
    }

    fn add(&mut self, rule: usize, lits: &[Prepared]) {
        self.members.push(rule);
        let mut thresholds = lits.iter().filter_map(|p| p.threshold);
        match (&mut self.reach, thresholds.next(), thresholds.next()) {
            (Some(reach), Some((_, interval)), None) => reach.add(interval),
            _ => self.reach = None,
        }
    }

    /// Could some member's threshold contain one of `later`'s on the same term? Always
    /// true for groups without [`Reach`].
    fn may_contain(&self, later: &[Prepared]) -> bool {
        let Some(reach) = &self.reach else {
            return true;
        };
        later
            .iter()
            .filter_map(|p| p.threshold)
            .filter(|(t, _)| self.skeleton.compared.first() == Some(&term_hash(t)))
            .any(|(_, interval)| reach.contains(interval))
    }
}

/// The widest interval of each shape seen: `Interval::of` gives upper half-lines (`<`, `<=`),
/// lower half-lines (`>`, `>=`) and points (`=`), and of two of one shape the wider contains
/// everything the narrower does, so the widest decides.
#[derive(Default)]
struct Reach {
    upper: Option<Interval>,
    lower: Option<Interval>,
    points: HashSet<u64>,
}

/// A point's key: `-0` and `0` are one point.
fn point_key(x: f64) -> u64 {
    if x == 0.0 {
        0
    } else {
        x.to_bits()
    }
}

impl Reach {
    fn add(&mut self, i: Interval) {
        let widest = |best: &mut Option<Interval>| match best {
            Some(b) if !b.within(i) => {}
            _ => *best = Some(i),
        };
        if i.lo == f64::NEG_INFINITY {
            widest(&mut self.upper);
        } else if i.hi == f64::INFINITY {
            widest(&mut self.lower);
        } else {
            self.points.insert(point_key(i.lo));
        }
    }

    fn contains(&self, q: Interval) -> bool {
        self.upper.is_some_and(|u| q.within(u))
            || self.lower.is_some_and(|l| q.within(l))
            || (q.lo == q.hi && self.points.contains(&point_key(q.lo)))
    }
}

/// Could every rule's condition fail at once?
fn may_find_no_rule(
    module: usize,
    symbols: &Symbols,
    res: &Resolutions,
    rules: &[(&[Literal], Span)],
) -> bool {
    if rules.is_empty() || rules.iter().any(|(c, _)| c.is_empty()) {
        return !rules.iter().any(|(c, _)| c.is_empty());
    }
    // One function of an enum (or Bool) type compared with each of its values covers all.
    let mut covered: HashMap<Structurally<Term>, (usize, HashSet<String>)> = HashMap::new();
    for (cond, _) in rules {
        let [Literal::Compare {
            lhs,
            op: CmpOp::Eq,
            rhs,
            ..
        }] = cond
        else {
            continue;
        };
        let (call, value) = match (lhs, rhs) {
            (Term::Call { .. }, Term::Symbol(v)) => (lhs, v),
            (Term::Symbol(v), Term::Call { .. }) => (rhs, v),
            _ => continue,
        };
        let Term::Call { name, .. } = call else {
            continue;
        };
        let Some(def) = res.def(module, name) else {
            continue;
        };
        let total = match symbols.sig(def).result {
            Some(CheckedType::Enum(e)) => symbols.variants[e.index()].len(),
            Some(CheckedType::Bool) => 2,
            _ => continue,
        };
        let entry = covered
            .entry(Structurally(call, SAME))
            .or_insert((total, HashSet::new()));
        entry.1.insert(value.name.clone());
    }
    !covered.values().any(|(total, seen)| seen.len() >= *total)
}

fn unused_defs<'a>(
    loaded: &Loaded,
    symbols: &'a Symbols,
    res: &Resolutions,
    diags: &mut Vec<Finding<'a>>,
) {
    let mut used: HashSet<DefId, crate::types::FastHash> = res.other_uses.clone();
    for r in &res.refs {
        if r.from != r.to {
            used.insert(r.to);
        }
    }
    for id in symbols.ids() {
        let sig = symbols.sig(id);
        for t in sig.params.iter().map(|p| p.ty).chain(sig.result) {
            if let CheckedType::Enum(e) = t {
                if e != id {
                    used.insert(e);
                }
            }
        }
    }
    for r in res.names.values() {
        if let Res::Variant(e, _) = r {
            used.insert(*e);
        }
    }
    for id in symbols.ids() {
        let def = symbols.def(id);
        let module = &loaded.modules[def.module];
        if module.kind == ModuleKind::Nav || used.contains(&id) || def.broken {
            continue;
        }
        let entry_point =
            module.kind == ModuleKind::Root && matches!(def.kind, DefKind::Trp | DefKind::Concept);
        if entry_point {
            continue;
        }
        diags.push(Finding::UnusedDefinition {
            file: module.file,
            at: def.span,
            kind: def.kind,
            name: &def.name,
        });
    }
}

fn unused_imports<'a>(
    loaded: &Loaded,
    symbols: &'a Symbols,
    res: &Resolutions,
    diags: &mut Vec<Finding<'a>>,
) {
    let type_uses = symbols.used_type_imports.borrow();
    for (i, imp) in symbols.imports.iter().enumerate() {
        let module = &loaded.modules[imp.module];
        if module.kind == ModuleKind::Nav || res.used_imports.contains(&i) || type_uses.contains(&i)
        {
            continue;
        }
        let name = match imp.kind {
            ImportKind::BuiltinType => continue,
            ImportKind::Def(_) => Some(imp.name.as_str()),
            ImportKind::Glob(_) => None,
        };
        diags.push(Finding::UnusedImport {
            file: module.file,
            at: imp.span,
            name,
        });
    }
}

/// `_Name`, the fix for a singleton `Name`, as the printer writes the variable.
fn underscored(name: &str) -> String {
    match trp_grammar::build::var(&format!("_{name}")) {
        Ok(v) => trp_grammar::print_term(&v),
        // Not reachable for a variable the parser read; keep the plain spelling.
        Err(_) => format!("_{name}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn intervals_nest() {
        let le = |c| Interval::of(CmpOp::Le, c).unwrap();
        let lt = |c| Interval::of(CmpOp::Lt, c).unwrap();
        let ge = |c| Interval::of(CmpOp::Ge, c).unwrap();
        assert!(le(0.3).within(le(0.5)));
        assert!(!le(0.5).within(le(0.3)));
        assert!(lt(0.5).within(le(0.5)));
        assert!(!le(0.5).within(lt(0.5)));
        assert!(!ge(0.5).within(le(0.5)));
        assert!(Interval::of(CmpOp::Eq, 0.2).unwrap().within(le(0.5)));
    }
}
