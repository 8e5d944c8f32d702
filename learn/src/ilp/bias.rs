//! A checked program's `learn` block as a learner [`Problem`] (without examples).
//!
//! The compiler has already checked the block (names, arities, types, modes; see
//! `trp_compiler::learn`); this only translates it, resolving each name to what evaluates it
//! and each type name to an IR type, and reading the settings with Aleph's defaults. A thin
//! adapter by design: when the compiler exposes a checked bias, this reads that instead.

use super::background::finite_values;
use super::{
    ArgMode, BgRef, BodyMode, EvalFn, ModeArg, Noise, Problem, RegType, Settings, Target,
    TargetKind, Value,
};
use std::sync::Arc;
use trp_compiler::ir::Program;
use trp_grammar::ast::{self, ItemKind, LearnDecl, LearnEntryKind, Module, Term};
use trp_runtime::nav::Builtin;
use trp_runtime::Action;

/// A problem in a `learn` block, with `line` giving 1-based line numbers of byte offsets.
#[derive(Debug)]
pub struct BiasError {
    pub line: Option<usize>,
    pub message: String,
}

impl std::fmt::Display for BiasError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

/// The `learn` blocks of a module, by target name, in order.
pub fn learn_blocks(module: &Module) -> Vec<&LearnDecl> {
    module
        .items
        .iter()
        .filter_map(|i| match &i.kind {
            ItemKind::Learn(l) => Some(l),
            _ => None,
        })
        .collect()
}

fn type_of(program: &Program, name: &str) -> Option<RegType> {
    Some(match name {
        "State" => RegType::State,
        "Landmark" => RegType::Landmark,
        "Pose" => RegType::Pose,
        "Point" => RegType::Point,
        "Meters" => RegType::Meters,
        "Radians" => RegType::Radians,
        "Real" => RegType::Real,
        "Bool" => RegType::Bool,
        "Action" => RegType::Action,
        "LandmarkKind" => RegType::LandmarkKind,
        other => RegType::Enum(trp_compiler::ir::EnumId(
            program.enums.iter().position(|e| e.name == other)? as u32,
        )),
    })
}

fn mode_arg(
    program: &Program,
    a: &ast::ModeArg,
    line: &dyn Fn(ast::Span) -> usize,
) -> Result<ModeArg, BiasError> {
    let ty = type_of(program, &a.ty.name.name).ok_or_else(|| BiasError {
        line: Some(line(a.span)),
        message: format!("unknown type `{}`", a.ty.name.name),
    })?;
    Ok(ModeArg {
        mode: ArgMode::from_syntax(a.mode),
        ty,
    })
}

/// The problem of `block` in `module` (compiled into `program`), without examples. `file`
/// names the source in messages; `line` maps a span to its line.
pub fn problem(
    module: &Module,
    block: &LearnDecl,
    program: Arc<Program>,
    file: &str,
    line: &dyn Fn(ast::Span) -> usize,
) -> Result<Problem, BiasError> {
    let at = |span: ast::Span, message: String| BiasError {
        line: Some(line(span)),
        message,
    };
    let name = &block.target.name;
    let (kind, params) = module
        .items
        .iter()
        .find_map(|i| match &i.kind {
            ItemKind::Trp(t) if &t.name.name == name => Some((TargetKind::Trp, &t.params)),
            ItemKind::Concept(c) if &c.name.name == name => Some((TargetKind::Concept, &c.params)),
            _ => None,
        })
        .ok_or_else(|| {
            at(
                block.target.span,
                format!("`{name}` is not a TRP or concept of this file"),
            )
        })?;
    let param = match params.as_slice() {
        [p] if p.ty.name.name == "State" => p.name.name.clone(),
        _ => {
            return Err(at(
                block.target.span,
                format!("`{name}` must take exactly one parameter, a `State`, to be learned"),
            ))
        }
    };
    let mut head_result = None;
    let mut modes = Vec::new();
    let mut compare = Vec::new();
    let mut settings = Settings::default();
    for entry in &block.entries {
        match &entry.kind {
            LearnEntryKind::Head(m) => {
                if m.args.len() != 1
                    || m.args[0].mode != ast::Mode::In
                    || m.args[0].ty.name.name != "State"
                {
                    return Err(at(
                        entry.span,
                        "the head must be `target(+State) -> #T`".into(),
                    ));
                }
                match &m.result {
                    Some(r) if r.mode == ast::Mode::Const => {
                        head_result = Some(mode_arg(&program, r, line)?.ty)
                    }
                    _ => {
                        return Err(at(
                            entry.span,
                            "the head's result must be a `#` constant (the class the rule answers)"
                                .into(),
                        ))
                    }
                }
            }
            LearnEntryKind::Body(m) => {
                let pname = &m.name.name;
                let bg = if let Some(i) = program.concepts.iter().position(|c| &c.name == pname) {
                    BgRef::Concept(trp_compiler::ir::ConceptId(i as u32))
                } else if let Some(t) = program.trp_by_name(pname) {
                    BgRef::Trp(t)
                } else if let Some(i) = program.preds.iter().position(|p| &p.name == pname) {
                    BgRef::Pred(trp_compiler::ir::PredId(i as u32))
                } else if let Some(b) = Builtin::from_name(pname) {
                    BgRef::Builtin(b)
                } else {
                    return Err(at(m.name.span, format!("unknown predicate `{pname}`")));
                };
                if pname == name {
                    return Err(at(
                        m.name.span,
                        format!("`{name}` is being learned; it cannot be in its own body"),
                    ));
                }
                let args = m
                    .args
                    .iter()
                    .map(|a| mode_arg(&program, a, line))
                    .collect::<Result<Vec<_>, _>>()?;
                let result = m
                    .result
                    .as_ref()
                    .map(|a| mode_arg(&program, a, line))
                    .transpose()?;
                modes.push(BodyMode {
                    name: pname.clone(),
                    bg,
                    args,
                    result,
                    recall: None,
                    origin: format!("{file}:{}", line(entry.span)),
                });
            }
            LearnEntryKind::Compare(types) => {
                for t in types {
                    compare.push(type_of(&program, &t.name.name).ok_or_else(|| {
                        at(t.name.span, format!("unknown type `{}`", t.name.name))
                    })?);
                }
            }
            LearnEntryKind::Set(list) => {
                for s in list {
                    set(&mut settings, s).map_err(|m| at(s.span, m))?;
                }
            }
        }
    }
    let result = head_result.ok_or_else(|| {
        at(
            block.target.span,
            format!("the `learn {name}` block has no `head`"),
        )
    })?;
    let classes: Vec<Value> = match (kind, result) {
        // Demonstrations label primitive actions; `nil` is a goal's answer, not an action.
        (TargetKind::Trp, RegType::Action) => Action::ALL
            .iter()
            .filter(|a| **a != Action::Nil)
            .map(|a| Value::Action(*a))
            .collect(),
        (_, ty) => finite_values(&program, ty).ok_or_else(|| {
            at(
                block.target.span,
                "the head's result type has no finite set of values".into(),
            )
        })?,
    };
    Ok(Problem {
        program,
        target: Target {
            name: name.clone(),
            kind,
            param,
            classes,
        },
        modes,
        compare,
        settings,
        examples: Vec::new(),
    })
}

fn number(t: &Term) -> Option<f64> {
    match t {
        Term::Number {
            value, unit: None, ..
        } => Some(*value),
        _ => None,
    }
}

fn count(name: &str, t: &Term) -> Result<usize, String> {
    match number(t) {
        Some(v) if v >= 0.0 && v.fract() == 0.0 && v <= 1e12 => Ok(v as usize),
        _ => Err(format!("`{name}` takes a whole number")),
    }
}

/// One `set name = value` with Aleph's meaning.
fn set(s: &mut Settings, setting: &ast::Setting) -> Result<(), String> {
    let name = setting.name.name.as_str();
    let v = &setting.value;
    match name {
        "noise" => {
            let x = number(v).ok_or("`noise` takes a number: a fraction (0.05) or a count (3)")?;
            s.noise = if x >= 1.0 && x.fract() == 0.0 {
                Noise::Count(x as u64)
            } else if (0.0..1.0).contains(&x) {
                Noise::Fraction(x)
            } else {
                return Err("`noise` takes a fraction in [0, 1) or a whole count".into());
            };
        }
        "minpos" => s.minpos = count(name, v)?.max(1),
        "minacc" => {
            s.minacc = number(v)
                .filter(|x| (0.0..=1.0).contains(x))
                .ok_or("`minacc` takes a number in [0, 1]")?
        }
        "clauselength" => {
            s.clauselength = count(name, v)?;
            if s.clauselength < 1 {
                return Err("`clauselength` is at least 1 (the head)".into());
            }
        }
        "nodes" => s.nodes = count(name, v)?.max(1),
        "i" => s.i = count(name, v)?.max(1),
        "evalfn" => {
            s.evalfn = match v {
                Term::Symbol(id) => EvalFn::ALL
                    .into_iter()
                    .find(|e| e.name() == id.name)
                    .ok_or_else(|| {
                        format!(
                            "unknown evalfn `{}`: coverage, compression or laplace",
                            id.name
                        )
                    })?,
                _ => return Err("`evalfn` takes coverage, compression or laplace".into()),
            }
        }
        other => {
            return Err(format!(
                "unknown setting `{other}`: noise, minpos, minacc, evalfn, clauselength, nodes or i"
            ))
        }
    }
    Ok(())
}
