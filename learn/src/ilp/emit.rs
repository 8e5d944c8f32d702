//! A learned rule list as AST: TRP rules or concept rules, printed by the one printer.
//!
//! Variables are named by type (`L` landmarks, `D` distances, `A` angles, ... numbered `D2`,
//! `D3` when a rule has several), never clashing with the head's parameter. A call whose
//! result is read is written `X = f(...)`; one whose result is a constant `f(...) = c`.

use super::{ArgTerm, BodyLit, Learned, LearnedRule, RegType, TargetKind, Value};
use trp_compiler::ir::Program;
use trp_grammar::ast::{
    ActionRef, AstId, CmpOp, Ident, Literal, Span, Term, TrpRule, TrpRuleKind, Unit, ValueRule,
};

fn ident(name: &str) -> Ident {
    Ident::new(name, Span::default())
}

/// The source name of a constant.
pub fn value_name(program: &Program, v: &Value) -> String {
    match v {
        Value::Action(a) => a.name().to_string(),
        Value::Kind(k) => k.name().to_string(),
        Value::Bool(b) => b.to_string(),
        Value::Enum(e, k) => program
            .enum_(*e)
            .and_then(|e| e.variants.get(*k as usize))
            .cloned()
            .unwrap_or_else(|| format!("value{k}")),
        Value::Num(x) => trp_grammar::printer::number(*x),
        other => format!("{other:?}"),
    }
}

fn unit(ty: RegType) -> Option<Unit> {
    match ty {
        RegType::Meters => Some(Unit::M),
        RegType::Radians => Some(Unit::Rad),
        _ => None,
    }
}

fn const_term(program: &Program, v: &Value, ty: Option<RegType>) -> Term {
    match v {
        Value::Num(x) => Term::Number {
            value: *x,
            unit: ty.and_then(unit),
            span: Span::default(),
            id: AstId::DUMMY,
        },
        other => Term::Symbol(ident(&value_name(program, other))),
    }
}

fn var_stem(ty: RegType, program: &Program) -> String {
    match ty {
        RegType::Landmark => "L".into(),
        RegType::Meters => "D".into(),
        RegType::Radians => "A".into(),
        RegType::Real => "X".into(),
        RegType::Bool => "B".into(),
        RegType::LandmarkKind => "K".into(),
        RegType::Pose => "P".into(),
        RegType::Point => "Q".into(),
        RegType::Action => "Act".into(),
        RegType::State => "S".into(),
        RegType::Enum(e) => program
            .enum_(e)
            .and_then(|e| e.name.chars().next())
            .map_or("V".into(), |c| c.to_ascii_uppercase().to_string()),
    }
}

/// Names for a rule's variables (index = clause variable number).
fn names(rule: &LearnedRule, head: &str, program: &Program) -> Vec<String> {
    let mut tys: Vec<(u32, RegType)> = Vec::new();
    let mut note = |t: &ArgTerm| {
        if let ArgTerm::Var(v, ty) = t {
            if !tys.iter().any(|(w, _)| w == v) {
                tys.push((*v, *ty));
            }
        }
    };
    for lit in &rule.body {
        if let BodyLit::Call { args, result, .. } = lit {
            args.iter().for_each(&mut note);
            if let Some(r) = result {
                note(r);
            }
        }
    }
    tys.sort_by_key(|(v, _)| *v);
    let mut used: Vec<String> = vec![head.to_string()];
    let mut out = vec![String::new(); tys.last().map_or(0, |(v, _)| *v as usize + 1)];
    for (v, ty) in tys {
        let stem = var_stem(ty, program);
        let mut name = stem.clone();
        let mut k = 2;
        while used.contains(&name) {
            name = format!("{stem}{k}");
            k += 1;
        }
        used.push(name.clone());
        out[v as usize] = name;
    }
    out
}

fn body(learned: &Learned, rule: &LearnedRule, program: &Program) -> Vec<Literal> {
    let head = &learned.target.param;
    let names = names(rule, head, program);
    let var = |v: u32| Term::Var(ident(names.get(v as usize).map_or("X", |s| s.as_str())));
    let term = |t: &ArgTerm, ty: Option<RegType>| match t {
        ArgTerm::Head => Term::Var(ident(head)),
        ArgTerm::Var(v, _) => var(*v),
        ArgTerm::Unused => Term::Wildcard {
            span: Span::default(),
            id: AstId::DUMMY,
        },
        ArgTerm::Const(c) => const_term(program, c, ty),
    };
    rule.body
        .iter()
        .map(|lit| match lit {
            BodyLit::Cmp {
                var: v,
                ty,
                le,
                value,
            } => Literal::Compare {
                lhs: var(*v),
                op: if *le { CmpOp::Le } else { CmpOp::Ge },
                rhs: const_term(program, &Value::Num(*value), Some(*ty)),
                span: Span::default(),
                id: AstId::DUMMY,
            },
            BodyLit::Call { mode, args, result } => {
                let m = learned.modes.get(*mode);
                let name = ident(m.map_or("unknown", |m| m.name.as_str()));
                let arg_terms: Vec<Term> = args
                    .iter()
                    .enumerate()
                    .map(|(k, a)| term(a, m.and_then(|m| m.args.get(k)).map(|a| a.ty)))
                    .collect();
                match result {
                    None => Literal::Call {
                        name,
                        args: arg_terms,
                        span: Span::default(),
                        id: AstId::DUMMY,
                    },
                    Some(r) => {
                        let call = Term::Call {
                            name,
                            args: arg_terms,
                            span: Span::default(),
                            id: AstId::DUMMY,
                        };
                        let rty = m.and_then(|m| m.result).map(|a| a.ty);
                        match r {
                            // Binds the variable: `D = dist(L)`.
                            ArgTerm::Var(..) => Literal::Compare {
                                lhs: term(r, rty),
                                op: CmpOp::Eq,
                                rhs: call,
                                span: Span::default(),
                                id: AstId::DUMMY,
                            },
                            _ => Literal::Compare {
                                lhs: call,
                                op: CmpOp::Eq,
                                rhs: term(r, rty),
                                span: Span::default(),
                                id: AstId::DUMMY,
                            },
                        }
                    }
                }
            }
        })
        .collect()
}

/// A learned rule's condition as literals (for learners that name the rule's action
/// themselves, as the hierarchy learner in `foseq::hierarchy` does).
pub fn rule_body(learned: &Learned, rule: &LearnedRule, program: &Program) -> Vec<Literal> {
    body(learned, rule, program)
}

/// The per-rule doc line: first-match coverage.
fn rule_doc(rule: &LearnedRule) -> String {
    format!(
        "Covers {} examples no earlier rule took: {} positive, {} negative.",
        rule.pos + rule.neg,
        rule.pos,
        rule.neg
    )
}

/// The rules of a learned TRP (its class values must be actions).
pub fn trp_rules(learned: &Learned, program: &Program) -> Vec<TrpRule> {
    learned
        .rules
        .iter()
        .map(|r| {
            let class = learned.target.classes.get(r.class as usize);
            let name = class.map_or("stop".to_string(), |c| value_name(program, c));
            TrpRule {
                docs: vec![rule_doc(r)],
                comments: vec![],
                kind: TrpRuleKind::Action {
                    action: ActionRef {
                        name: ident(&name),
                        args: None,
                        span: Span::default(),
                    },
                    condition: body(learned, r, program),
                },
                span: Span::default(),
                id: AstId::DUMMY,
            }
        })
        .collect()
}

/// The rules of a learned concept.
pub fn concept_rules(learned: &Learned, program: &Program) -> Vec<ValueRule> {
    learned
        .rules
        .iter()
        .map(|r| {
            let class = learned.target.classes.get(r.class as usize);
            ValueRule {
                docs: vec![rule_doc(r)],
                comments: vec![],
                value: match class {
                    Some(c) => const_term(program, c, None),
                    None => Term::Symbol(ident("unknown")),
                },
                body: body(learned, r, program),
                span: Span::default(),
                id: AstId::DUMMY,
            }
        })
        .collect()
}

/// Replace the rules of the learned item in `module` (the TRP or concept named by the
/// target), keeping everything else. A TRP's `goal` rule is the user's (the paper's goal
/// predicate is given, not learned: demonstrations end where it holds, so they hold almost no
/// examples of it) and stays first. Returns whether the item was found.
pub fn replace_rules(
    module: &mut trp_grammar::ast::Module,
    learned: &Learned,
    program: &Program,
    docs: Vec<String>,
) -> bool {
    use trp_grammar::ast::ItemKind;
    for item in &mut module.items {
        match &mut item.kind {
            ItemKind::Trp(t)
                if t.name.name == learned.target.name && learned.target.kind == TargetKind::Trp =>
            {
                let goal = t
                    .rules
                    .iter()
                    .filter(|r| matches!(r.kind, trp_grammar::ast::TrpRuleKind::Goal { .. }))
                    .cloned();
                t.rules = goal.chain(trp_rules(learned, program)).collect();
                item.docs = docs;
                return true;
            }
            ItemKind::Concept(c)
                if c.name.name == learned.target.name
                    && learned.target.kind == TargetKind::Concept =>
            {
                c.rules = concept_rules(learned, program);
                item.docs = docs;
                return true;
            }
            _ => {}
        }
    }
    false
}
