//! A checked `learn` block as a learner [`Problem`] (without examples).
//!
//! The compiler has already checked the block and handed it over as a
//! [`trp_compiler::bias::Bias`] (names resolved, arities, types, modes, settings typed and
//! defaulted; see `trp_compiler::learn`). This only translates it for the ILP: each declared
//! definition to what evaluates it, each checked type to its IR register type, and the
//! compiler's settings to the learner's. What is left to check here is what only this learner
//! needs: a target of one `State`, a `#` class as the head's result, a finite set of classes.

use super::background::finite_values;
use super::{BgRef, BodyMode, ModeArg, Problem, RegType, Settings, Target, TargetKind, Value};
use std::sync::Arc;
use trp_compiler::bias::{self, ArgMode, Bias, Recall};
use trp_compiler::ir::{ConceptId, EnumId, PredId, Program};
use trp_compiler::load::ModuleKind;
use trp_compiler::symbols::{CheckedType, DefKind};
use trp_compiler::Compilation;
use trp_grammar::ast::Span;
use trp_runtime::nav::Builtin;
use trp_runtime::Action;

/// A problem in a `learn` block, with the 1-based line of its source where there is one.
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

/// The checked `learn` blocks of the root files (the ones named to the compiler), in order.
pub fn root_biases(compilation: &Compilation) -> Vec<&Bias> {
    let sem = &compilation.semantics;
    sem.biases
        .iter()
        .filter(|b| {
            sem.loaded
                .modules
                .get(b.module)
                .is_some_and(|m| m.kind == ModuleKind::Root)
        })
        .collect()
}

/// Translates one bias, with the compilation for names, spans and line numbers.
struct Adapter<'a> {
    compilation: &'a Compilation,
    program: &'a Program,
    bias: &'a Bias,
}

impl Adapter<'_> {
    fn file(&self) -> Option<trp_compiler::diagnostics::FileId> {
        let sem = &self.compilation.semantics;
        sem.loaded.modules.get(self.bias.module).map(|m| m.file)
    }

    /// The 1-based line of `span` in the block's file; `None` for a tree built in memory.
    fn line(&self, span: Span) -> Option<usize> {
        let file = self.file()?;
        (span != Span::default())
            .then(|| self.compilation.files.line_col(file, span.start as usize).0)
    }

    fn error(&self, span: Span, message: String) -> BiasError {
        BiasError {
            line: self.line(span),
            message,
        }
    }

    /// `file:line` of a declaration, for the learner's messages.
    fn origin(&self, span: Span) -> String {
        let name = self
            .file()
            .map_or("<memory>", |f| self.compilation.files.name(f));
        match self.line(span) {
            Some(l) => format!("{name}:{l}"),
            None => name.to_string(),
        }
    }

    fn reg_type(&self, ty: CheckedType, span: Span) -> Result<RegType, BiasError> {
        let symbols = &self.compilation.semantics.symbols;
        Ok(match ty {
            CheckedType::State => RegType::State,
            CheckedType::Landmark => RegType::Landmark,
            CheckedType::Pose => RegType::Pose,
            CheckedType::Point => RegType::Point,
            CheckedType::Meters => RegType::Meters,
            CheckedType::Radians => RegType::Radians,
            CheckedType::Real => RegType::Real,
            CheckedType::Bool => RegType::Bool,
            CheckedType::Action => RegType::Action,
            // nav's one enum is the built-in landmark kind, as the lowering maps it.
            CheckedType::Enum(d) if Some(symbols.def(d).module) == symbols.nav => {
                RegType::LandmarkKind
            }
            CheckedType::Enum(d) => {
                let name = &symbols.def(d).name;
                let index = self.program.enums.iter().position(|e| &e.name == name);
                match index.and_then(|i| u32::try_from(i).ok()) {
                    Some(i) => RegType::Enum(EnumId(i)),
                    None => return Err(self.error(span, format!("enum `{name}` was not compiled"))),
                }
            }
            CheckedType::Error => {
                return Err(self.error(span, "a type in this declaration has errors".into()))
            }
        })
    }

    fn mode_arg(&self, a: bias::ModeArg, span: Span) -> Result<ModeArg, BiasError> {
        Ok(ModeArg {
            mode: a.mode,
            ty: self.reg_type(a.ty, span)?,
        })
    }

    /// What evaluates the definition a `body` entry declares.
    fn background(&self, m: &bias::ModeDecl) -> Result<BgRef, BiasError> {
        let symbols = &self.compilation.semantics.symbols;
        let def = symbols.def(m.def);
        let p = self.program;
        let name = &def.name;
        let missing = || {
            self.error(
                m.span,
                format!("`{name}` was not compiled; it cannot be evaluated"),
            )
        };
        if Some(def.module) == symbols.nav {
            return Builtin::from_name(name).map(BgRef::Builtin).ok_or_else(|| {
                self.error(
                    m.span,
                    format!("`{name}` is not a built-in the learner can call"),
                )
            });
        }
        let index = |i: usize| u32::try_from(i).ok();
        match def.kind {
            DefKind::Concept => p
                .concepts
                .iter()
                .position(|c| &c.name == name)
                .and_then(index)
                .map(|i| BgRef::Concept(ConceptId(i)))
                .ok_or_else(missing),
            DefKind::Trp => p.trp_by_name(name).map(BgRef::Trp).ok_or_else(missing),
            DefKind::Pred | DefKind::ExternPred => p
                .preds
                .iter()
                .position(|c| &c.name == name)
                .and_then(index)
                .map(|i| BgRef::Pred(PredId(i)))
                .ok_or_else(missing),
            DefKind::Enum => {
                Err(self.error(m.span, format!("`{name}` is an enum, not a predicate")))
            }
        }
    }
}

/// The problem of the checked `bias`, without examples; `program` is the compilation's program.
pub fn problem(
    compilation: &Compilation,
    bias: &Bias,
    program: Arc<Program>,
) -> Result<Problem, BiasError> {
    let a = Adapter {
        compilation,
        program: &program,
        bias,
    };
    let symbols = &compilation.semantics.symbols;
    let name = &bias.target_name;
    let kind = match symbols.def(bias.target).kind {
        DefKind::Trp => TargetKind::Trp,
        DefKind::Concept => TargetKind::Concept,
        other => {
            return Err(a.error(
                bias.target_span,
                format!("cannot learn `{name}`, a {}", other.describe()),
            ))
        }
    };
    let param = match symbols.sig(bias.target).params.as_slice() {
        [p] if p.ty == CheckedType::State => p.name.clone(),
        _ => {
            return Err(a.error(
                bias.target_span,
                format!("`{name}` must take exactly one parameter, a `State`, to be learned"),
            ))
        }
    };
    let head = bias.head.as_ref().ok_or_else(|| {
        a.error(
            bias.target_span,
            format!("the `learn {name}` block has no `head`"),
        )
    })?;
    let state_in = |x: &bias::ModeArg| x.mode == ArgMode::Input && x.ty == CheckedType::State;
    if !matches!(head.args.as_slice(), [x] if state_in(x)) {
        return Err(a.error(head.span, "the head must be `target(+State) -> #T`".into()));
    }
    let result = match head.result {
        Some(r) if r.mode == ArgMode::Constant => a.reg_type(r.ty, head.span)?,
        _ => {
            return Err(a.error(
                head.span,
                "the head's result must be a `#` constant (the class the rule answers)".into(),
            ))
        }
    };
    let mut modes = Vec::new();
    for m in &bias.body {
        if m.def == bias.target {
            return Err(a.error(
                m.span,
                format!("`{name}` is being learned; it cannot be in its own body"),
            ));
        }
        let args = m
            .args
            .iter()
            .map(|x| a.mode_arg(*x, m.span))
            .collect::<Result<Vec<_>, _>>()?;
        let result = m.result.map(|x| a.mode_arg(x, m.span)).transpose()?;
        modes.push(BodyMode {
            name: m.name.clone(),
            bg: a.background(m)?,
            args,
            result,
            recall: match m.recall {
                Recall::All => None,
                Recall::AtMost(n) => Some(n as usize),
            },
            origin: a.origin(m.span),
        });
    }
    let compare = bias
        .compare
        .iter()
        .map(|t| a.reg_type(*t, bias.target_span))
        .collect::<Result<Vec<_>, _>>()?;
    let classes: Vec<Value> = match (kind, result) {
        // Demonstrations label primitive actions; `nil` is a goal's answer, not an action.
        (TargetKind::Trp, RegType::Action) => Action::ALL
            .iter()
            .filter(|a| **a != Action::Nil)
            .map(|a| Value::Action(*a))
            .collect(),
        (_, ty) => finite_values(&program, ty).ok_or_else(|| {
            a.error(
                head.span,
                "the head's result type has no finite set of values".into(),
            )
        })?,
    };
    let s = bias.settings;
    let settings = Settings {
        noise: s.noise,
        minpos: s.minpos as usize,
        minacc: s.minacc,
        evalfn: s.evalfn,
        clauselength: s.clauselength as usize,
        nodes: s.nodes as usize,
        i: s.i as usize,
    };
    Ok(Problem {
        target: Target {
            name: name.clone(),
            kind,
            param,
            classes,
        },
        program,
        modes,
        compare,
        settings,
        examples: Vec::new(),
    })
}
