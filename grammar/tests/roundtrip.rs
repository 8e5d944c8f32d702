//! Property tests of the printer: for arbitrary syntax trees (every item, rule, literal and
//! term kind, units and negative numbers, nested `not`, docs and comments everywhere they
//! can be), printing then parsing gives the same tree back, and printing is idempotent.

use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use trp_grammar::ast::*;
use trp_grammar::{parse, print};

const KEYWORDS: &[&str] = &[
    "use", "enum", "pred", "extern", "concept", "trp", "goal", "learn", "head", "body", "compare",
    "set", "not",
];

fn sp() -> Span {
    Span::default()
}

fn ident(name: String) -> Ident {
    Ident { name, span: sp() }
}

fn lower() -> impl Strategy<Value = Ident> {
    "[a-z][a-z0-9_]{0,7}"
        .prop_filter("keyword", |s| !KEYWORDS.contains(&s.as_str()))
        .prop_map(ident)
}

fn upper() -> impl Strategy<Value = Ident> {
    "[A-Z][A-Za-z0-9_]{0,6}".prop_map(ident)
}

fn var() -> impl Strategy<Value = Ident> {
    prop_oneof![upper(), "_[A-Za-z0-9][A-Za-z0-9_]{0,4}".prop_map(ident)]
}

fn ty() -> impl Strategy<Value = TypeRef> {
    upper().prop_map(|name| TypeRef { name })
}

/// Comment and doc text as the lexer gives it back: no trailing whitespace, no newline.
fn text() -> impl Strategy<Value = String> {
    prop_oneof![
        Just(String::new()),
        "[a-zA-Z0-9/!][a-zA-Z0-9 ,./!()`-]{0,24}".prop_map(|s| s.trim_end().to_string()),
    ]
}

fn docs() -> impl Strategy<Value = Docs> {
    prop::collection::vec(text(), 0..3)
}

fn comments() -> impl Strategy<Value = Vec<Comment>> {
    prop::collection::vec(text().prop_map(|text| Comment { text, span: sp() }), 0..3)
}

fn number() -> impl Strategy<Value = f64> {
    prop_oneof![
        prop::sample::select(vec![
            0.0, -0.0, 5.0, 0.49, -1.51, 0.05, 1e-7, 1e300, -2.5e-12
        ]),
        any::<f64>().prop_filter("finite", |v| v.is_finite()),
        (-10_000i32..10_000).prop_map(|i| f64::from(i) / 100.0),
    ]
}

fn unit() -> impl Strategy<Value = Option<Unit>> {
    prop::option::of(prop::sample::select(vec![Unit::M, Unit::Rad, Unit::Deg]))
}

fn term() -> impl Strategy<Value = Term> {
    let leaf = prop_oneof![
        var().prop_map(Term::Var),
        Just(Term::Wildcard(sp())),
        (number(), unit()).prop_map(|(value, unit)| Term::Number {
            value,
            unit,
            span: sp()
        }),
        lower().prop_map(Term::Symbol),
    ];
    leaf.prop_recursive(3, 12, 3, |inner| {
        (lower(), prop::collection::vec(inner, 0..3)).prop_map(|(name, args)| Term::Call {
            name,
            args,
            span: sp(),
        })
    })
}

fn cmp_op() -> impl Strategy<Value = CmpOp> {
    prop::sample::select(vec![
        CmpOp::Lt,
        CmpOp::Le,
        CmpOp::Gt,
        CmpOp::Ge,
        CmpOp::Eq,
        CmpOp::Ne,
    ])
}

fn literal() -> impl Strategy<Value = Literal> {
    let leaf = prop_oneof![
        (lower(), prop::collection::vec(term(), 0..4)).prop_map(|(name, args)| Literal::Call {
            name,
            args,
            span: sp()
        }),
        (term(), cmp_op(), term()).prop_map(|(lhs, op, rhs)| Literal::Compare {
            lhs,
            op,
            rhs,
            span: sp()
        }),
    ];
    leaf.prop_recursive(3, 10, 3, |inner| {
        prop::collection::vec(inner, 1..3).prop_map(|body| Literal::Not { body, span: sp() })
    })
}

fn body() -> impl Strategy<Value = Vec<Literal>> {
    prop::collection::vec(literal(), 0..4)
}

fn nonempty_body() -> impl Strategy<Value = Vec<Literal>> {
    prop::collection::vec(literal(), 1..4)
}

fn mode() -> impl Strategy<Value = Mode> {
    prop::sample::select(vec![Mode::In, Mode::Out, Mode::Const])
}

fn params() -> impl Strategy<Value = Vec<Param>> {
    prop::collection::vec(
        (prop::option::of(mode()), upper(), ty()).prop_map(|(mode, name, ty)| Param {
            mode,
            name,
            ty,
            span: sp(),
        }),
        0..4,
    )
}

fn use_decl() -> impl Strategy<Value = ItemKind> {
    let names = prop_oneof![
        Just(UseNames::Glob(sp())),
        prop::collection::vec(prop_oneof![lower(), upper()], 0..4).prop_map(UseNames::Names),
    ];
    (prop::collection::vec(lower(), 1..4), names)
        .prop_map(|(path, names)| ItemKind::Use(UseDecl { path, names }))
}

fn enum_decl() -> impl Strategy<Value = ItemKind> {
    let variant = (docs(), comments(), lower()).prop_map(|(docs, comments, name)| Variant {
        docs,
        comments,
        name,
        span: sp(),
    });
    (upper(), prop::collection::vec(variant, 0..5), comments()).prop_map(
        |(name, variants, trailing_comments)| {
            ItemKind::Enum(EnumDecl {
                name,
                variants,
                trailing_comments,
            })
        },
    )
}

fn pred_decl() -> impl Strategy<Value = ItemKind> {
    let clause = (
        docs(),
        comments(),
        lower(),
        prop::collection::vec(term(), 0..4),
        prop::option::of(term()),
        body(),
    )
        .prop_map(|(docs, comments, head, args, result, body)| Clause {
            docs,
            comments,
            head,
            args,
            result,
            body,
            span: sp(),
        });
    let pred_body = prop_oneof![
        Just(PredBody::Extern),
        (prop::collection::vec(clause, 0..4), comments()).prop_map(
            |(clauses, trailing_comments)| PredBody::Clauses {
                clauses,
                trailing_comments
            }
        ),
    ];
    (lower(), params(), prop::option::of(ty()), pred_body).prop_map(
        |(name, params, result, body)| {
            ItemKind::Pred(PredDecl {
                name,
                params,
                result,
                body,
            })
        },
    )
}

fn concept_decl() -> impl Strategy<Value = ItemKind> {
    let rule =
        (docs(), comments(), term(), body()).prop_map(|(docs, comments, value, body)| ValueRule {
            docs,
            comments,
            value,
            body,
            span: sp(),
        });
    (
        lower(),
        params(),
        ty(),
        prop::collection::vec(rule, 0..4),
        comments(),
    )
        .prop_map(|(name, params, result, rules, trailing_comments)| {
            ItemKind::Concept(ConceptDecl {
                name,
                params,
                result,
                rules,
                trailing_comments,
            })
        })
}

fn trp_decl() -> impl Strategy<Value = ItemKind> {
    let action = (
        lower(),
        prop::option::of(prop::collection::vec(term(), 0..3)),
    )
        .prop_map(|(name, args)| ActionRef {
            name,
            args,
            span: sp(),
        });
    let kind = prop_oneof![
        nonempty_body().prop_map(|condition| TrpRuleKind::Goal { condition }),
        (action, body()).prop_map(|(action, condition)| TrpRuleKind::Action { action, condition }),
    ];
    let rule = (docs(), comments(), kind).prop_map(|(docs, comments, kind)| TrpRule {
        docs,
        comments,
        kind,
        span: sp(),
    });
    (
        lower(),
        params(),
        ty(),
        prop::collection::vec(rule, 0..5),
        comments(),
    )
        .prop_map(|(name, params, result, rules, trailing_comments)| {
            ItemKind::Trp(TrpDecl {
                name,
                params,
                result,
                rules,
                trailing_comments,
            })
        })
}

fn learn_decl() -> impl Strategy<Value = ItemKind> {
    let mode_arg = || {
        (mode(), ty()).prop_map(|(mode, ty)| ModeArg {
            mode,
            ty,
            span: sp(),
        })
    };
    let mode_decl = || {
        (
            lower(),
            prop::collection::vec(mode_arg(), 0..4),
            prop::option::of(mode_arg()),
        )
            .prop_map(|(name, args, result)| ModeDecl { name, args, result })
    };
    let setting = (lower(), term()).prop_map(|(name, value)| Setting {
        name,
        value,
        span: sp(),
    });
    let kind = prop_oneof![
        mode_decl().prop_map(LearnEntryKind::Head),
        mode_decl().prop_map(LearnEntryKind::Body),
        prop::collection::vec(ty(), 1..4).prop_map(LearnEntryKind::Compare),
        prop::collection::vec(setting, 1..4).prop_map(LearnEntryKind::Set),
    ];
    let entry = (comments(), kind).prop_map(|(comments, kind)| LearnEntry {
        comments,
        kind,
        span: sp(),
    });
    (lower(), prop::collection::vec(entry, 0..5), comments()).prop_map(
        |(target, entries, trailing_comments)| {
            ItemKind::Learn(LearnDecl {
                target,
                entries,
                trailing_comments,
            })
        },
    )
}

fn item() -> impl Strategy<Value = Item> {
    let kind = prop_oneof![
        use_decl(),
        enum_decl(),
        pred_decl(),
        concept_decl(),
        trp_decl(),
        learn_decl()
    ];
    (docs(), comments(), kind).prop_map(|(docs, comments, kind)| Item {
        docs,
        comments,
        kind,
        span: sp(),
    })
}

fn module() -> impl Strategy<Value = Module> {
    (docs(), prop::collection::vec(item(), 0..6), comments()).prop_map(
        |(docs, items, trailing_comments)| Module {
            docs,
            items,
            trailing_comments,
            span: sp(),
        },
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, rng_seed: RngSeed::Fixed(0x7270), ..ProptestConfig::default() })]

    #[test]
    fn print_then_parse_gives_the_tree_back(m in module()) {
        let printed = print(&m);
        let parsed = parse(&printed);
        prop_assert!(parsed.errors.is_empty(), "errors {:?} in\n{}", parsed.errors, printed);
        prop_assert_eq!(parsed.module.without_spans(), m.without_spans(), "printed:\n{}", printed);
        prop_assert_eq!(print(&parsed.module), printed);
    }
}

/// Byte offsets of the whitespace in `text` outside comments: places where a line comment
/// can be inserted without changing the program.
fn gaps(text: &str) -> Vec<usize> {
    let comments: Vec<(usize, usize)> = trp_grammar::lexer::lex(text)
        .0
        .iter()
        .filter(|t| matches!(t.1, trp_grammar::lexer::Token::Comment(_)))
        .map(|t| (t.0, t.2))
        .collect();
    text.char_indices()
        .filter(|(_, c)| *c == ' ' || *c == '\n')
        .map(|(i, _)| i)
        .filter(|i| !comments.iter().any(|&(s, e)| s <= *i && *i < e))
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, rng_seed: RngSeed::Fixed(0x7270), ..ProptestConfig::default() })]

    /// Comments dropped anywhere whitespace is are all kept by the formatter, and the
    /// formatted text is a fixed point.
    #[test]
    fn comments_anywhere_are_kept(m in module(), picks in prop::collection::vec(any::<prop::sample::Index>(), 1..6)) {
        let printed = print(&m);
        let places = gaps(&printed);
        prop_assume!(!places.is_empty());
        let mut at: Vec<usize> = picks.iter().map(|p| places[p.index(places.len())]).collect();
        at.sort_unstable();
        at.dedup();
        let mut text = printed.clone();
        for (n, &pos) in at.iter().enumerate().rev() {
            // Alternate own-line and end-of-line comments.
            let comment = if n % 2 == 0 { format!("\n// zq{n}\n") } else { format!(" // zq{n}\n") };
            text.insert_str(pos, &comment);
        }
        let parsed = parse(&text);
        prop_assert!(parsed.errors.is_empty(), "{:?}\n{}", parsed.errors, text);
        let formatted = print(&parsed.module);
        for n in 0..at.len() {
            let marker = format!("// zq{n}\n");
            prop_assert_eq!(formatted.matches(&marker).count(), 1, "{} lost in\n{}", marker, formatted);
        }
        prop_assert_eq!(parsed.module.items.len(), m.items.len());
        prop_assert_eq!(print(&parse(&formatted).module), formatted);
    }

    /// Deleting one token of a valid file gives at most one error, never a cascade.
    #[test]
    fn one_deleted_token_gives_at_most_one_error(m in module(), pick in any::<prop::sample::Index>()) {
        let printed = print(&m);
        let tokens: Vec<(usize, usize)> = trp_grammar::lexer::lex(&printed)
            .0
            .iter()
            .filter(|t| !matches!(t.1, trp_grammar::lexer::Token::Comment(_)))
            .map(|t| (t.0, t.2))
            .collect();
        prop_assume!(!tokens.is_empty());
        let (start, end) = tokens[pick.index(tokens.len())];
        let broken = format!("{} {}", &printed[..start], &printed[end..]);
        let parsed = parse(&broken);
        prop_assert!(parsed.errors.len() <= 1, "{} errors for\n{}\n{:#?}", parsed.errors.len(), broken, parsed.errors);
    }
}
