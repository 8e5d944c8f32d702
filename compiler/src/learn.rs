//! `learn` blocks: the learning bias must agree with the program.
//!
//! The target must be a TRP or a concept; `head` must describe the target and every `body`
//! entry a predicate, concept or TRP in scope, with the same number of arguments, the same
//! types and compatible modes (`+` or `#` where the signature has an input, `-` where it has an
//! output; a result is `-` or `#`); `compare` names numeric types.

use crate::codes;
use crate::diagnostics::{Diagnostic, FileId};
use crate::load::{Loaded, LoadedModule, ModuleId, ModuleKind};
use crate::suggest;
use crate::symbols::{DefKind, Lookup, Signature, Symbols, Type};
use crate::types::Resolutions;
use trp_grammar::ast::{ItemKind, LearnDecl, LearnEntryKind, Mode, ModeArg, ModeDecl};

pub fn check(
    loaded: &Loaded,
    symbols: &Symbols,
    res: &mut Resolutions,
    diags: &mut Vec<Diagnostic>,
) {
    for (mid, module) in loaded.modules.iter().enumerate() {
        if module.kind == ModuleKind::Nav {
            continue;
        }
        for item in &module.ast.items {
            if let ItemKind::Learn(l) = &item.kind {
                if !module.item_is_broken(item.span) {
                    check_block(mid, module, l, symbols, res, diags);
                }
            }
        }
    }
}

fn mode_symbol(m: Mode) -> char {
    match m {
        Mode::In => '+',
        Mode::Out => '-',
        Mode::Const => '#',
    }
}

fn check_block(
    mid: ModuleId,
    module: &LoadedModule,
    l: &LearnDecl,
    symbols: &Symbols,
    res: &mut Resolutions,
    diags: &mut Vec<Diagnostic>,
) {
    let file = module.file;
    let target = match symbols.lookup(mid, &l.target.name) {
        Lookup::Found(b) => {
            if let Some(i) = b.import {
                res.used_imports.insert(i);
            }
            res.other_uses.insert(b.def);
            let d = symbols.def(b.def);
            if matches!(d.kind, DefKind::Trp | DefKind::Concept) {
                Some(b.def)
            } else {
                diags.push(
                    Diagnostic::error(codes::BAD_LEARN_TARGET, format!("cannot learn `{}`", l.target.name))
                        .at(file, l.target.span, format!("a {}", d.kind.describe()))
                        .note("a `learn` block's target is a TRP (basic TRP learning) or a concept (concept learning)"),
                );
                None
            }
        }
        Lookup::Poisoned => None,
        _ => {
            let names: Vec<String> = symbols
                .visible_names(mid)
                .into_iter()
                .filter(|(_, d)| matches!(symbols.def(*d).kind, DefKind::Trp | DefKind::Concept))
                .map(|(n, _)| n)
                .collect();
            let mut d = Diagnostic::error(
                codes::BAD_LEARN_TARGET,
                format!("unknown learning target `{}`", l.target.name),
            )
            .at(file, l.target.span, "no TRP or concept of this name")
            .help("declare the TRP or concept (rules may be empty until learned)");
            if let Some(s) = suggest::closest(&l.target.name, names.iter().map(String::as_str)) {
                d = d.help(format!(
                    "a TRP or concept with a similar name exists: `{s}`"
                ));
            }
            diags.push(d);
            None
        }
    };
    for entry in &l.entries {
        match &entry.kind {
            LearnEntryKind::Head(m) => {
                let Some(t) = target else { continue };
                if m.name.name != l.target.name {
                    diags.push(
                        Diagnostic::error(
                            codes::LEARN_MODE_MISMATCH,
                            format!("`head` must describe the target `{}`", l.target.name),
                        )
                        .at(file, m.name.span, format!("`{}` here", m.name.name))
                        .help(format!("write `head {}(...)`", l.target.name)),
                    );
                    continue;
                }
                match_modes(mid, file, m, symbols.sig(t), symbols, diags);
            }
            LearnEntryKind::Body(m) => match symbols.lookup(mid, &m.name.name) {
                Lookup::Found(b) => {
                    if let Some(i) = b.import {
                        res.used_imports.insert(i);
                    }
                    res.other_uses.insert(b.def);
                    match_modes(mid, file, m, symbols.sig(b.def), symbols, diags);
                }
                Lookup::Poisoned => {}
                _ => {
                    let names: Vec<String> = symbols
                        .visible_names(mid)
                        .into_iter()
                        .filter(|(_, d)| symbols.def(*d).kind != DefKind::Enum)
                        .map(|(n, _)| n)
                        .collect();
                    let mut d = Diagnostic::error(
                        codes::UNKNOWN_PREDICATE,
                        format!("unknown predicate `{}`", m.name.name),
                    )
                    .at(file, m.name.span, "not defined or imported here");
                    if let Some(s) =
                        suggest::closest(&m.name.name, names.iter().map(String::as_str))
                    {
                        d = d.help(format!("a predicate with a similar name exists: `{s}`"));
                    }
                    diags.push(d);
                }
            },
            LearnEntryKind::Compare(types) => {
                for ty in types {
                    let t = symbols.resolve_type(mid, file, ty, diags);
                    if !t.is_numeric() {
                        diags.push(
                            Diagnostic::error(
                                codes::LEARN_MODE_MISMATCH,
                                format!("`compare` takes numeric types, not `{}`", t.display(symbols)),
                            )
                            .at(file, ty.name.span, "not Meters, Radians or Real")
                            .note("`compare T` lets the learner add `X <= c` and `X >= c` for variables of type T"),
                        );
                    }
                }
            }
            LearnEntryKind::Set(_) => {}
        }
    }
}

/// A mode declaration against the signature of what it names.
fn match_modes(
    mid: ModuleId,
    file: FileId,
    m: &ModeDecl,
    sig: &Signature,
    symbols: &Symbols,
    diags: &mut Vec<Diagnostic>,
) {
    if m.args.len() != sig.params.len() {
        diags.push(
            Diagnostic::error(
                codes::LEARN_MODE_MISMATCH,
                format!(
                    "`{}` takes {} argument(s) but the mode declaration has {}",
                    m.name.name,
                    sig.params.len(),
                    m.args.len()
                ),
            )
            .at(
                file,
                m.name.span,
                "the declaration does not match the signature",
            ),
        );
        return;
    }
    for (arg, p) in m.args.iter().zip(&sig.params) {
        let ok_mode = match p.mode {
            Mode::In => matches!(arg.mode, Mode::In | Mode::Const),
            Mode::Out => arg.mode == Mode::Out,
            Mode::Const => arg.mode == Mode::Const,
        };
        let want = match p.mode {
            Mode::In => "`+` (or `#` for a constant)",
            Mode::Out => "`-`",
            Mode::Const => "`#`",
        };
        check_arg(
            mid,
            file,
            arg,
            p.ty,
            ok_mode,
            &format!("parameter `{}` of `{}`", p.name, m.name.name),
            want,
            symbols,
            diags,
        );
    }
    match (&m.result, sig.result) {
        (Some(arg), Some(t)) => {
            let ok = matches!(arg.mode, Mode::Out | Mode::Const);
            check_arg(
                mid,
                file,
                arg,
                t,
                ok,
                &format!("the result of `{}`", m.name.name),
                "`-` or `#`",
                symbols,
                diags,
            );
        }
        (Some(arg), None) => diags.push(
            Diagnostic::error(
                codes::LEARN_MODE_MISMATCH,
                format!("`{}` has no result", m.name.name),
            )
            .at(file, arg.span, "remove `-> ...`"),
        ),
        (None, Some(t)) => diags.push(
            Diagnostic::error(
                codes::LEARN_MODE_MISMATCH,
                format!(
                    "`{}` has a result of type `{}`",
                    m.name.name,
                    t.display(symbols)
                ),
            )
            .at(file, m.name.span, "the declaration leaves it out")
            .help(format!(
                "add `-> #{}` (the learner puts a constant) or `-> -{}`",
                t.display(symbols),
                t.display(symbols)
            )),
        ),
        (None, None) => {}
    }
}

#[allow(clippy::too_many_arguments)]
fn check_arg(
    mid: ModuleId,
    file: FileId,
    arg: &ModeArg,
    expected: Type,
    ok_mode: bool,
    what: &str,
    want: &str,
    symbols: &Symbols,
    diags: &mut Vec<Diagnostic>,
) {
    let ty = symbols.resolve_type(mid, file, &arg.ty, diags);
    if !ty.agrees(expected) {
        diags.push(
            Diagnostic::error(
                codes::LEARN_MODE_MISMATCH,
                format!(
                    "{what} is `{}`, not `{}`",
                    expected.display(symbols),
                    ty.display(symbols)
                ),
            )
            .at(file, arg.span, "the type does not match the signature"),
        );
    } else if !ok_mode {
        diags.push(
            Diagnostic::error(
                codes::LEARN_MODE_MISMATCH,
                format!("{what} cannot have mode `{}`", mode_symbol(arg.mode)),
            )
            .at(file, arg.span, format!("write {want}"))
            .note("`+` an input the learner must have bound, `-` an output the literal binds, `#` a constant"),
        );
    }
}
