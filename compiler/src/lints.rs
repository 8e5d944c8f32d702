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

use crate::codes;
use crate::diagnostics::{Diagnostic, FileId};
use crate::load::{Loaded, ModuleKind};
use crate::symbols::{DefId, DefKind, ImportKind, Symbols, Type};
use crate::types::{Res, Resolutions};
use std::collections::{HashMap, HashSet};
use trp_grammar::ast::{CmpOp, ItemKind, Literal, PredBody, Span, Term, TrpRuleKind, Unit};
use trp_grammar::{Equivalence, Structurally};

pub fn run(loaded: &Loaded, symbols: &Symbols, res: &Resolutions, diags: &mut Vec<Diagnostic>) {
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
                    diags.push(
                        Diagnostic::warning(
                            codes::NO_RULE_MAY_APPLY,
                            format!("TRP `{}` may find no rule that applies", t.name.name),
                        )
                        .at(
                            file,
                            t.name.span,
                            "no rule applies when every condition fails",
                        )
                        .note("then the tick answers `stop` and flags `no_rule`")
                        .help("end the TRP with an unconditional rule, e.g. `stop.`"),
                    );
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
                    diags.push(
                        Diagnostic::warning(
                            codes::NO_RULE_MAY_APPLY,
                            format!("concept `{}` may have no value", c.name.name),
                        )
                        .at(
                            file,
                            c.name.span,
                            "no rule applies when every condition fails",
                        )
                        .note("then every condition that reads the concept fails")
                        .help("end the concept with an unconditional rule, e.g. `obstacle_free.`"),
                    );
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
struct Counts {
    seen: HashMap<String, (usize, Span)>,
    order: Vec<String>,
}

impl Counts {
    fn body(&mut self, body: &[Literal]) {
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

    fn term(&mut self, t: &Term) {
        match t {
            Term::Var(v) if !v.name.starts_with('_') => {
                let e = self.seen.entry(v.name.clone()).or_insert_with(|| {
                    self.order.push(v.name.clone());
                    (0, v.span)
                });
                e.0 += 1;
            }
            Term::Call { args, .. } => args.iter().for_each(|a| self.term(a)),
            _ => {}
        }
    }

    fn report(&self, file: FileId, params: &HashSet<&str>, diags: &mut Vec<Diagnostic>) {
        for name in &self.order {
            if params.contains(name.as_str()) {
                continue;
            }
            if let Some(&(1, span)) = self.seen.get(name) {
                diags.push(
                    Diagnostic::warning(
                        codes::SINGLETON,
                        format!("variable `{name}` is used only once"),
                    )
                    .at(file, span, "singleton variable")
                    .help(format!(
                        "if no other literal needs it, write `_` or `_{name}`"
                    ))
                    .fix(file, span, format!("_{name}")),
                );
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

fn lit_hash(l: &Literal) -> u64 {
    SAME.hash_u64(l)
}

fn term_hash(t: &Term) -> u64 {
    SAME.hash_u64(t)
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

/// Report each rule whose condition implies an earlier rule's condition. Quadratic in the
/// rules of one TRP or concept (learned ones have a few dozen), linear in their literals.
fn shadowed(file: FileId, rules: &[(&[Literal], Span)], diags: &mut Vec<Diagnostic>) {
    let prepared: Vec<Vec<Prepared>> = rules
        .iter()
        .map(|(lits, _)| lits.iter().map(Prepared::new).collect())
        .collect();
    for (j, (_, later_span)) in rules.iter().enumerate() {
        let later = LaterIndex::new(&prepared[j]);
        for (i, (_, earlier_span)) in rules.iter().enumerate().take(j) {
            let earlier = &prepared[i];
            let all = earlier.iter().all(|e| later.implies(e));
            if all {
                let why = if earlier.is_empty() {
                    "this rule has no condition, so it always fires".to_string()
                } else {
                    "whenever the later condition holds, this one holds too".to_string()
                };
                diags.push(
                    Diagnostic::warning(codes::SHADOWED_RULE, "this rule can never fire")
                        .at(file, *later_span, "never reached")
                        .label(file, *earlier_span, why)
                        .note("rules are tried top-down and the first whose condition holds fires")
                        .help(
                            "move the more specific rule above the more general one, or remove it",
                        ),
                );
                break;
            }
        }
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
        let Some(def) = res.def(module, name.span) else {
            continue;
        };
        let total = match symbols.sig(def).result {
            Some(Type::Enum(e)) => symbols.variants[e.index()].len(),
            Some(Type::Bool) => 2,
            _ => continue,
        };
        let entry = covered
            .entry(Structurally(call, SAME))
            .or_insert((total, HashSet::new()));
        entry.1.insert(value.name.clone());
    }
    !covered.values().any(|(total, seen)| seen.len() >= *total)
}

fn unused_defs(loaded: &Loaded, symbols: &Symbols, res: &Resolutions, diags: &mut Vec<Diagnostic>) {
    let mut used: HashSet<DefId> = res.other_uses.clone();
    for r in &res.refs {
        if r.from != r.to {
            used.insert(r.to);
        }
    }
    for id in symbols.ids() {
        let sig = symbols.sig(id);
        for t in sig.params.iter().map(|p| p.ty).chain(sig.result) {
            if let Type::Enum(e) = t {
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
        diags.push(
            Diagnostic::warning(
                codes::UNUSED_DEFINITION,
                format!("{} `{}` is never used", def.kind.describe(), def.name),
            )
            .at(module.file, def.span, "defined here")
            .help("remove it, or use it"),
        );
    }
}

fn unused_imports(
    loaded: &Loaded,
    symbols: &Symbols,
    res: &Resolutions,
    diags: &mut Vec<Diagnostic>,
) {
    let type_uses = symbols.used_type_imports.borrow();
    for (i, imp) in symbols.imports.iter().enumerate() {
        let module = &loaded.modules[imp.module];
        if module.kind == ModuleKind::Nav || res.used_imports.contains(&i) || type_uses.contains(&i)
        {
            continue;
        }
        let what = match imp.kind {
            ImportKind::BuiltinType => continue,
            ImportKind::Def(_) => format!("`{}` is imported but never used", imp.name),
            ImportKind::Glob(_) => "nothing imported by this `*` is used".to_string(),
        };
        diags.push(
            Diagnostic::warning(codes::UNUSED_IMPORT, what)
                .at(module.file, imp.span, "unused import")
                .help("remove it from the `use`"),
        );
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
