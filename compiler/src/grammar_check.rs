//! `grammar` blocks: a FOSeq grammar must agree with the program and be a grammar.
//!
//! Every terminal `trp(action)` names a TRP in scope and an action that TRP can output: an
//! action of one of its rules, of a TRP it delegates to (transitively), or `nil` when it has
//! a goal rule; a TRP with no rules yet (one still to be learned) may output any action. The
//! terminal `in_goal(nil)` is reserved: it marks the steps where the task's goal held.
//! Every non-terminal used is defined, the start symbol `S` has at least one rule (one per
//! demonstration the grammar parses; every other non-terminal has exactly one), every rule is
//! reachable from `S`, and no non-terminal derives itself (a FOSeq grammar derives one finite
//! string per rule).
//!
//! Runs after name resolution; it records the TRPs it names as used, so that an import made
//! only for a grammar is not reported as unused.

use crate::codes;
use crate::diagnostics::{Diagnostic, FileId};
use crate::load::{Loaded, ModuleId, ModuleKind};
use crate::suggest;
use crate::symbols::{DefId, DefKind, Lookup, Symbols};
use crate::types::{Res, Resolutions};
use std::collections::{BTreeSet, HashMap, HashSet};
use trp_grammar::ast::{GrammarDecl, GrammarSymbol, ItemKind, TrpRuleKind};
use trp_runtime::Action;

/// The reserved terminal of a goal step: `in_goal(nil)`.
pub const GOAL_TERMINAL: (&str, &str) = ("in_goal", "nil");

/// The start symbol of every grammar.
pub const START: &str = "S";

/// Check every `grammar` block of the modules read (not `nav`).
pub fn check(
    loaded: &Loaded,
    symbols: &Symbols,
    res: &mut Resolutions,
    diags: &mut Vec<Diagnostic>,
) {
    let mut outputs = Outputs::default();
    for (mid, module) in loaded.modules.iter().enumerate() {
        if module.kind == ModuleKind::Nav {
            continue;
        }
        for item in &module.ast.items {
            if let ItemKind::Grammar(g) = &item.kind {
                if !module.item_is_broken(item.span) {
                    let cx = Cx {
                        loaded,
                        symbols,
                        mid,
                        file: module.file,
                    };
                    cx.terminals(g, res, &mut outputs, diags);
                    structure(module.file, g, diags);
                }
            }
        }
    }
}

struct Cx<'a> {
    loaded: &'a Loaded,
    symbols: &'a Symbols,
    mid: ModuleId,
    file: FileId,
}

/// The actions each TRP can output, computed once per TRP.
#[derive(Default)]
struct Outputs {
    /// `None`: the TRP has no rules (any action).
    memo: HashMap<DefId, Option<BTreeSet<Action>>>,
}

impl Outputs {
    /// The actions `trp` can output (`None` when it has no rules yet).
    fn of(
        &mut self,
        trp: DefId,
        loaded: &Loaded,
        symbols: &Symbols,
        res: &Resolutions,
    ) -> Option<BTreeSet<Action>> {
        if let Some(m) = self.memo.get(&trp) {
            return m.clone();
        }
        // Mark first: a cycle (reported by the hierarchy check) then ends here, not in a loop.
        self.memo.insert(trp, Some(BTreeSet::new()));
        let def = symbols.def(trp);
        let decl = loaded
            .modules
            .get(def.module)
            .and_then(|m| m.ast.items.get(def.item))
            .and_then(|i| match &i.kind {
                ItemKind::Trp(t) => Some(t),
                _ => None,
            });
        let Some(decl) = decl else {
            self.memo.insert(trp, None);
            return None;
        };
        if decl.rules.is_empty() {
            self.memo.insert(trp, None);
            return None;
        }
        let mut out = BTreeSet::new();
        for rule in &decl.rules {
            match &rule.kind {
                TrpRuleKind::Goal { .. } => {
                    out.insert(Action::Nil);
                }
                TrpRuleKind::Action { action, .. } => match res.of(def.module, &action.name) {
                    Some(Res::Action(a)) => {
                        out.insert(a);
                    }
                    Some(Res::Def(sub)) if symbols.def(sub).kind == DefKind::Trp => {
                        match self.of(sub, loaded, symbols, res) {
                            Some(s) => out.extend(s),
                            // A sub-TRP still to be learned may give anything.
                            None => out.extend(Action::ALL),
                        }
                    }
                    _ => {}
                },
            }
        }
        self.memo.insert(trp, Some(out.clone()));
        Some(out)
    }
}

impl Cx<'_> {
    fn terminals(
        &self,
        g: &GrammarDecl,
        res: &mut Resolutions,
        outputs: &mut Outputs,
        diags: &mut Vec<Diagnostic>,
    ) {
        // One diagnostic per distinct wrong terminal: a start rule repeats its terms many times.
        let mut reported: HashSet<(&str, &str)> = HashSet::new();
        for rule in &g.rules {
            for sym in &rule.body {
                let GrammarSymbol::Terminal {
                    trp, action, span, ..
                } = sym
                else {
                    continue;
                };
                let key = (trp.name.as_str(), action.name.as_str());
                if key == GOAL_TERMINAL {
                    continue;
                }
                if trp.name == GOAL_TERMINAL.0 {
                    if reported.insert(key) {
                        diags.push(
                            Diagnostic::error(
                                codes::GRAMMAR_BAD_ACTION,
                                format!("`{}({})` is not a goal step", trp.name, action.name),
                            )
                            .at(self.file, action.span, "expected `nil`")
                            .note("`in_goal(nil)` is the reserved terminal of the steps where the task's goal held")
                            .help("write `in_goal(nil)`"),
                        );
                    }
                    continue;
                }
                let def = match self.symbols.lookup(self.mid, &trp.name) {
                    Lookup::Found(b) => {
                        if let Some(i) = b.import {
                            res.used_imports.insert(i);
                        }
                        res.other_uses.insert(b.def);
                        b.def
                    }
                    Lookup::Poisoned => continue,
                    _ => {
                        if reported.insert(key) {
                            diags.push(self.unknown_trp(trp));
                        }
                        continue;
                    }
                };
                let d = self.symbols.def(def);
                if d.kind != DefKind::Trp {
                    if reported.insert(key) {
                        diags.push(
                            Diagnostic::error(
                                codes::GRAMMAR_UNKNOWN_TRP,
                                format!("`{}` is not a TRP", trp.name),
                            )
                            .at(self.file, trp.span, format!("a {}", d.kind.describe()))
                            .note("a grammar's terminals are `trp(action)`: the TRP that explains a step and its action"),
                        );
                    }
                    continue;
                }
                let Some(can) = outputs.of(def, self.loaded, self.symbols, res) else {
                    if Action::from_name(&action.name).is_none() && reported.insert(key) {
                        diags.push(self.not_an_action(trp, action, *span, None));
                    }
                    continue;
                };
                let known = Action::from_name(&action.name);
                if known.is_none_or(|a| !can.contains(&a)) && reported.insert(key) {
                    diags.push(self.not_an_action(trp, action, *span, Some(&can)));
                }
            }
        }
    }

    fn unknown_trp(&self, trp: &trp_grammar::ast::Ident) -> Diagnostic {
        let names: Vec<String> = self
            .symbols
            .visible_names(self.mid)
            .into_iter()
            .filter(|(_, d)| self.symbols.def(*d).kind == DefKind::Trp)
            .map(|(n, _)| n)
            .collect();
        let mut d = Diagnostic::error(
            codes::GRAMMAR_UNKNOWN_TRP,
            format!("unknown TRP `{}` in a grammar", trp.name),
        )
        .at(self.file, trp.span, "no TRP of this name is in scope")
        .help("import the TRP (`use wander::wander;`) or define it");
        if let Some(s) = suggest::closest(&trp.name, names.iter().map(String::as_str)) {
            d = d.help(format!("a TRP with a similar name exists: `{s}`"));
        }
        if trp.name == "unexplained" {
            d = d.note("`unexplained(a)` marks a demonstration step no basic TRP explained: give the labelling more TRPs (`--use`) or drop those demonstrations");
        }
        d
    }

    fn not_an_action(
        &self,
        trp: &trp_grammar::ast::Ident,
        action: &trp_grammar::ast::Ident,
        span: trp_grammar::ast::Span,
        can: Option<&BTreeSet<Action>>,
    ) -> Diagnostic {
        let d = Diagnostic::error(
            codes::GRAMMAR_BAD_ACTION,
            format!("`{}` cannot output `{}`", trp.name, action.name),
        );
        match can {
            Some(can) => {
                let list: Vec<&str> = can.iter().map(|a| a.name()).collect();
                d.at(self.file, span, "no rule of the TRP gives this action")
                    .note(format!(
                        "`{}` outputs {}",
                        trp.name,
                        if list.is_empty() {
                            "nothing".to_string()
                        } else {
                            list.iter()
                                .map(|a| format!("`{a}`"))
                                .collect::<Vec<_>>()
                                .join(", ")
                        }
                    ))
            }
            None => d.at(self.file, action.span, "not a primitive action").note(
                "the actions are `go_fwd`, `go_backward`, `turn_left`, `turn_right`, `stop` and `nil`",
            ),
        }
    }
}

/// Start rule, duplicates, undefined and unreachable non-terminals, recursion.
fn structure(file: FileId, g: &GrammarDecl, diags: &mut Vec<Diagnostic>) {
    let mut index: HashMap<&str, usize> = HashMap::new();
    for (i, rule) in g.rules.iter().enumerate() {
        if let Some(&first) = index
            .get(rule.head.name.as_str())
            .filter(|_| rule.head.name != START)
        {
            diags.push(
                Diagnostic::error(
                    codes::GRAMMAR_DUPLICATE_RULE,
                    format!("`{}` is defined twice", rule.head.name),
                )
                .at(file, rule.head.span, "defined again here")
                .label(file, g.rules[first].head.span, "first defined here")
                .note("each non-terminal of a FOSeq grammar but `S` has one rule: it stands for one string of terms")
                .help("rename one of the rules"),
            );
        } else {
            index.insert(&rule.head.name, i);
        }
    }
    let mut undefined: HashSet<&str> = HashSet::new();
    for rule in &g.rules {
        for sym in &rule.body {
            if let GrammarSymbol::NonTerminal(n) = sym {
                if !index.contains_key(n.name.as_str()) && undefined.insert(&n.name) {
                    let mut d = Diagnostic::error(
                        codes::GRAMMAR_UNDEFINED,
                        format!("non-terminal `{}` has no rule", n.name),
                    )
                    .at(file, n.span, "not defined in this grammar");
                    if let Some(s) =
                        suggest::closest(&n.name, g.rules.iter().map(|r| r.head.name.as_str()))
                    {
                        d = d.help(format!("a rule with a similar name exists: `{s}`"));
                    }
                    diags.push(d.help(format!("add a rule `{} -> ...` to the grammar", n.name)));
                }
            }
        }
    }
    if !index.contains_key(START) {
        if !g.rules.is_empty() {
            diags.push(
                Diagnostic::error(
                    codes::GRAMMAR_NO_START,
                    format!("grammar `{}` has no start rule `S`", g.name.name),
                )
                .at(file, g.name.span, "no rule `S -> ...` in this grammar")
                .note("the start symbol of a grammar is `S`: every other rule must be reachable from it"),
            );
        }
        return;
    }
    // Reachability and recursion: a depth-first walk from S with colours (explicit stack).
    let mut colour = vec![Colour::White; g.rules.len()];
    let children = |i: usize| -> Kids {
        g.rules[i]
            .body
            .iter()
            .filter_map(|s| match s {
                GrammarSymbol::NonTerminal(n) => index.get(n.name.as_str()).map(|&j| (j, n.span)),
                GrammarSymbol::Terminal { .. } => None,
            })
            .collect()
    };
    let mut cyclic: HashSet<usize> = HashSet::new();
    let mut stack: Vec<(usize, Vec<(usize, trp_grammar::ast::Span)>)> = Vec::new();
    // Every rule of `S` (one per demonstration) is a root.
    let starts = g
        .rules
        .iter()
        .enumerate()
        .filter(|(_, r)| r.head.name == START);
    for (root, _) in starts {
        colour[root] = Colour::Grey;
        stack.push((root, children(root)));
        walk(
            g,
            &mut stack,
            &mut colour,
            &mut cyclic,
            &children,
            file,
            diags,
        );
    }
    for (i, rule) in g.rules.iter().enumerate() {
        let first = index.get(rule.head.name.as_str()) == Some(&i);
        if first && colour[i] == Colour::White {
            diags.push(
                Diagnostic::error(
                    codes::GRAMMAR_UNREACHABLE,
                    format!("rule `{}` is unreachable from `S`", rule.head.name),
                )
                .at(
                    file,
                    rule.head.span,
                    "no derivation from `S` uses this rule",
                )
                .help(format!(
                    "use `{}` in a rule reachable from `S`, or delete its rule",
                    rule.head.name
                )),
            );
        }
    }
}

#[derive(Clone, Copy, PartialEq)]
enum Colour {
    White,
    Grey,
    Black,
}

type Kids = Vec<(usize, trp_grammar::ast::Span)>;

/// Depth-first from the root on `stack`, colouring rules, reporting each rule first found
/// inside its own derivation.
fn walk(
    g: &GrammarDecl,
    stack: &mut Vec<(usize, Kids)>,
    colour: &mut [Colour],
    cyclic: &mut HashSet<usize>,
    children: &dyn Fn(usize) -> Kids,
    file: FileId,
    diags: &mut Vec<Diagnostic>,
) {
    while let Some((node, kids)) = stack.last_mut() {
        let node = *node;
        match kids.pop() {
            Some((next, span)) => match colour[next] {
                Colour::White => {
                    colour[next] = Colour::Grey;
                    let k = children(next);
                    stack.push((next, k));
                }
                Colour::Grey => {
                    if cyclic.insert(next) {
                        diags.push(
                            Diagnostic::error(
                                codes::GRAMMAR_RECURSIVE,
                                format!("`{}` derives itself", g.rules[next].head.name),
                            )
                            .at(file, span, format!("`{}` used inside its own derivation", g.rules[next].head.name))
                            .label(file, g.rules[node].head.span, format!("in the rule of `{}`", g.rules[node].head.name))
                            .note("a FOSeq grammar stands for finite strings of terms: no rule may reach itself"),
                        );
                    }
                }
                Colour::Black => {}
            },
            None => {
                colour[node] = Colour::Black;
                stack.pop();
            }
        }
    }
}
