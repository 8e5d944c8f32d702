//! `learn` blocks: the learning bias must agree with the program.
//!
//! The target must be a TRP or a concept; `head` must describe the target and every `body`
//! entry a predicate, concept or TRP in scope, with the same number of arguments, the same
//! types and compatible modes (`+` or `#` where the signature has an input, `-` where it has an
//! output; a result is `-` or `#`); `compare` names numeric types; every `set` names a known
//! setting with a value of its kind, set once. Each block that names a target becomes a
//! [`Bias`], the data the learners read.

use crate::bias::{self, ArgMode, Bias, Recall, Settings};
use crate::codes;
use crate::diagnostics::{Diagnostic, FileId};
use crate::load::{Loaded, LoadedModule, ModuleId, ModuleKind};
use crate::suggest;
use crate::symbols::{CheckedType, DefKind, DefSignature, Lookup, Symbols};
use crate::types::Resolutions;
use trp_grammar::ast::{ItemKind, LearnDecl, LearnEntryKind, Mode, ModeArg, ModeDecl, Setting};

/// Check every `learn` block; the biases of the blocks whose target resolved, in module and
/// item order (a block with errors in its entries still yields one, without those entries).
pub fn check(
    loaded: &Loaded,
    symbols: &Symbols,
    res: &mut Resolutions,
    diags: &mut Vec<Diagnostic>,
) -> Vec<Bias> {
    let mut out = Vec::new();
    for (mid, module) in loaded.modules.iter().enumerate() {
        if module.kind == ModuleKind::Nav {
            continue;
        }
        for (index, item) in module.ast.items.iter().enumerate() {
            if let ItemKind::Learn(l) = &item.kind {
                if !module.item_is_broken(item.span) {
                    out.extend(check_block(mid, index, module, l, symbols, res, diags));
                }
            }
        }
    }
    out
}

fn check_block(
    mid: ModuleId,
    item: usize,
    module: &LoadedModule,
    l: &LearnDecl,
    symbols: &Symbols,
    res: &mut Resolutions,
    diags: &mut Vec<Diagnostic>,
) -> Option<Bias> {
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
    let mut head = None;
    let mut body = Vec::new();
    let mut compare = Vec::new();
    let mut settings = Settings::default();
    let mut explicit: Vec<(&'static str, trp_grammar::ast::Span)> = Vec::new();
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
                head = match_modes(mid, file, m, t, symbols.sig(t), symbols, diags).or(head);
            }
            LearnEntryKind::Body(m) => match symbols.lookup(mid, &m.name.name) {
                Lookup::Found(b) => {
                    if let Some(i) = b.import {
                        res.used_imports.insert(i);
                    }
                    res.other_uses.insert(b.def);
                    body.extend(match_modes(
                        mid,
                        file,
                        m,
                        b.def,
                        symbols.sig(b.def),
                        symbols,
                        diags,
                    ));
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
                    } else if t != CheckedType::Error && !compare.contains(&t) {
                        compare.push(t);
                    }
                }
            }
            LearnEntryKind::Set(list) => {
                for s in list {
                    set(file, s, &mut settings, &mut explicit, diags);
                }
            }
        }
    }
    for m in &mut body {
        m.recall = settings.recall;
    }
    let target = target?;
    Some(Bias {
        module: mid,
        item,
        target,
        target_name: symbols.def(target).name.clone(),
        target_span: l.target.span,
        head,
        body,
        compare,
        settings,
        explicit: explicit.into_iter().map(|(n, _)| n).collect(),
    })
}

/// One `name = value` of a `set` entry: a known setting, a value of its kind, set once.
fn set(
    file: FileId,
    s: &Setting,
    settings: &mut Settings,
    explicit: &mut Vec<(&'static str, trp_grammar::ast::Span)>,
    diags: &mut Vec<Diagnostic>,
) {
    let Some(info) = bias::setting(&s.name.name) else {
        let known: Vec<String> = bias::SETTINGS
            .iter()
            .map(|i| format!("`{}`", i.name))
            .collect();
        let mut d = Diagnostic::error(
            codes::UNKNOWN_SETTING,
            format!("unknown setting `{}`", s.name.name),
        )
        .at(file, s.name.span, "not a learning setting");
        if let Some(close) = suggest::closest(&s.name.name, bias::SETTINGS.iter().map(|i| i.name)) {
            d = d
                .help(format!("did you mean `{close}`?"))
                .fix(file, s.name.span, close);
        }
        diags.push(d.note(format!("the settings are {}", known.join(", "))));
        return;
    };
    if let Some((_, first)) = explicit.iter().find(|(n, _)| *n == info.name) {
        diags.push(
            Diagnostic::error(codes::BAD_SETTING, format!("`{}` is set twice", info.name))
                .at(file, s.name.span, "set again here")
                .label(file, *first, "first set here")
                .help("keep one of them"),
        );
        return;
    }
    match bias::parse_value(info, &s.value) {
        Ok(v) => {
            settings.set(info.name, v);
            explicit.push((info.name, s.name.span));
        }
        Err(bad) => diags.push(
            Diagnostic::error(
                codes::BAD_SETTING,
                format!("`{}` takes {}, not {}", info.name, bad.expected, bad.found),
            )
            .at(file, s.value.span(), format!("not a valid `{}`", info.name))
            .note(format!(
                "`{}`: {} (default `{}`)",
                info.name, info.meaning, info.default
            )),
        ),
    }
}

/// A mode declaration against the signature of what it names; the checked declaration when
/// it matches.
fn match_modes(
    mid: ModuleId,
    file: FileId,
    m: &ModeDecl,
    def: crate::symbols::DefId,
    sig: &DefSignature,
    symbols: &Symbols,
    diags: &mut Vec<Diagnostic>,
) -> Option<bias::ModeDecl> {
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
        return None;
    }
    let mut ok = true;
    let mut args = Vec::new();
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
        ok &= check_arg(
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
        args.push(bias::ModeArg {
            mode: ArgMode::from_syntax(arg.mode),
            ty: p.ty,
        });
    }
    let mut result = None;
    match (&m.result, sig.result) {
        (Some(arg), Some(t)) => {
            let ok_mode = matches!(arg.mode, Mode::Out | Mode::Const);
            ok &= check_arg(
                mid,
                file,
                arg,
                t,
                ok_mode,
                &format!("the result of `{}`", m.name.name),
                "`-` or `#`",
                symbols,
                diags,
            );
            result = Some(bias::ModeArg {
                mode: ArgMode::from_syntax(arg.mode),
                ty: t,
            });
        }
        (Some(arg), None) => {
            ok = false;
            diags.push(
                Diagnostic::error(
                    codes::LEARN_MODE_MISMATCH,
                    format!("`{}` has no result", m.name.name),
                )
                .at(file, arg.span, "remove `-> ...`"),
            )
        }
        (None, Some(t)) => {
            ok = false;
            diags.push(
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
            )
        }
        (None, None) => {}
    }
    ok.then(|| bias::ModeDecl {
        def,
        name: m.name.name.clone(),
        args,
        result,
        recall: Recall::All,
        span: m.name.span,
    })
}

#[allow(clippy::too_many_arguments)]
fn check_arg(
    mid: ModuleId,
    file: FileId,
    arg: &ModeArg,
    expected: CheckedType,
    ok_mode: bool,
    what: &str,
    want: &str,
    symbols: &Symbols,
    diags: &mut Vec<Diagnostic>,
) -> bool {
    let ty = symbols.resolve_type(mid, file, &arg.ty, diags);
    if ty == CheckedType::Error {
        return false;
    }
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
                format!(
                    "{what} cannot have mode `{}`",
                    ArgMode::from_syntax(arg.mode).symbol()
                ),
            )
            .at(file, arg.span, format!("write {want}"))
            .note("`+` an input the learner must have bound, `-` an output the literal binds, `#` a constant"),
        );
    } else {
        return true;
    }
    false
}
