//! Property tests of the printer: for arbitrary syntax trees (every item, rule, literal and
//! term kind, units and negative numbers, nested `not`, docs and comments everywhere they
//! can be), printing then parsing gives the same tree back, and printing is idempotent.
//!
//! The trees are made with `trp_grammar::build`; the generated names are valid by
//! construction, so a refusal is a builder bug and fails the test. Where the grammar allows
//! more than the builder makes (an empty `use` list, a TRP whose result is not `Action`, a
//! block's trailing comments), the built node is edited.

use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use trp_grammar::ast::*;
use trp_grammar::build::{self, BuildResult};
use trp_grammar::{parse, print, Equivalence, Structural, VisitMut};

const KEYWORDS: &[&str] = &[
    "use", "enum", "pred", "extern", "concept", "trp", "goal", "learn", "head", "body", "compare",
    "set", "not", "grammar",
];

/// A built node; the generators only make valid names, so an error is the builder's.
fn ok<T>(built: BuildResult<T>) -> T {
    built.unwrap_or_else(|e| panic!("the builder refused a valid node: {e}"))
}

fn ident(name: String) -> Ident {
    Ident::new(name, Span::default())
}

fn lower() -> impl Strategy<Value = String> {
    "[a-z][a-z0-9_]{0,7}".prop_filter("keyword", |s| !KEYWORDS.contains(&s.as_str()))
}

fn upper() -> impl Strategy<Value = String> {
    "[A-Z][A-Za-z0-9_]{0,6}"
}

fn var() -> impl Strategy<Value = String> {
    prop_oneof![upper(), "_[A-Za-z0-9][A-Za-z0-9_]{0,4}"]
}

/// Comment and doc text as the lexer gives it back: no trailing whitespace, no newline.
fn text() -> impl Strategy<Value = String> {
    prop_oneof![
        Just(String::new()),
        "[a-zA-Z0-9/!][a-zA-Z0-9 ,./!()`-]{0,24}".prop_map(|s| s.trim_end().to_string()),
    ]
}

fn docs() -> impl Strategy<Value = Vec<String>> {
    prop::collection::vec(text(), 0..3)
}

fn comments() -> impl Strategy<Value = Vec<String>> {
    prop::collection::vec(text(), 0..3)
}

fn comment_nodes(texts: Vec<String>) -> Vec<Comment> {
    texts
        .into_iter()
        .map(|text| Comment {
            text,
            span: Span::default(),
        })
        .collect()
}

/// `node` with these doc lines and comments, through the builder's `with_docs` and
/// `with_comment`.
fn annotated<T>(
    node: T,
    docs: &[String],
    comments: &[String],
    with_docs: fn(T, &[&str]) -> BuildResult<T>,
    with_comment: fn(T, &str) -> BuildResult<T>,
) -> T {
    let lines: Vec<&str> = docs.iter().map(String::as_str).collect();
    let mut node = ok(with_docs(node, &lines));
    for c in comments {
        node = ok(with_comment(node, c));
    }
    node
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
        var().prop_map(|v| ok(build::var(&v))),
        Just(build::wildcard()),
        (number(), unit()).prop_map(|(value, unit)| ok(build::quantity(value, unit))),
        lower().prop_map(|s| ok(build::symbol(&s))),
    ];
    leaf.prop_recursive(3, 12, 3, |inner| {
        (lower(), prop::collection::vec(inner, 0..3))
            .prop_map(|(name, args)| ok(build::apply(&name, args)))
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
        (lower(), prop::collection::vec(term(), 0..4))
            .prop_map(|(name, args)| ok(build::call(&name, args))),
        (term(), cmp_op(), term()).prop_map(|(lhs, op, rhs)| build::compare(lhs, op, rhs)),
    ];
    leaf.prop_recursive(3, 10, 3, |inner| {
        prop::collection::vec(inner, 1..3).prop_map(|body| ok(build::not(body)))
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
        (prop::option::of(mode()), upper(), upper())
            .prop_map(|(mode, name, ty)| ok(build::param(mode, &name, &ty))),
        0..4,
    )
}

fn strs(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

fn use_decl() -> impl Strategy<Value = Item> {
    let names = prop::option::of(prop::collection::vec(prop_oneof![lower(), upper()], 0..4));
    (prop::collection::vec(lower(), 1..4), names).prop_map(|(path, names)| match names {
        None => ok(build::use_glob(&strs(&path))),
        Some(names) if names.is_empty() => {
            // `use m::{};` parses (the checker refuses it); the builder does not make it.
            let mut item = ok(build::use_names(&strs(&path), &["x"]));
            if let ItemKind::Use(u) = &mut item.kind {
                u.names = UseNames::Names(Vec::new());
            }
            item
        }
        Some(names) => ok(build::use_names(&strs(&path), &strs(&names))),
    })
}

fn enum_decl() -> impl Strategy<Value = Item> {
    let variant = (docs(), comments(), lower());
    (upper(), prop::collection::vec(variant, 0..5), comments()).prop_map(
        |(name, variants, trailing)| {
            let names: Vec<&str> = variants.iter().map(|(_, _, n)| n.as_str()).collect();
            let mut item = ok(build::enumeration(&name, &names));
            if let ItemKind::Enum(e) = &mut item.kind {
                for (v, (docs, comments, _)) in e.variants.iter_mut().zip(&variants) {
                    *v = annotated(
                        v.clone(),
                        docs,
                        comments,
                        Variant::with_docs,
                        Variant::with_comment,
                    );
                }
                e.trailing_comments = comment_nodes(trailing);
            }
            item
        },
    )
}

fn pred_decl() -> impl Strategy<Value = Item> {
    let clause = (
        docs(),
        comments(),
        lower(),
        prop::collection::vec(term(), 0..4),
        prop::option::of(term()),
        body(),
    )
        .prop_map(|(docs, comments, head, args, result, body)| {
            let clause = match result {
                Some(r) => ok(build::clause_with_result(&head, args, r, body)),
                None => ok(build::clause(&head, args, body)),
            };
            annotated(
                clause,
                &docs,
                &comments,
                Clause::with_docs,
                Clause::with_comment,
            )
        });
    let clauses = prop::option::of((prop::collection::vec(clause, 0..4), comments()));
    (lower(), params(), prop::option::of(upper()), clauses).prop_map(
        |(name, params, result, clauses)| match clauses {
            None => ok(build::extern_pred(&name, params, result.as_deref())),
            Some((clauses, trailing)) => {
                let mut item = ok(build::pred(&name, params, result.as_deref(), clauses));
                if let ItemKind::Pred(PredDecl {
                    body:
                        PredBody::Clauses {
                            trailing_comments, ..
                        },
                    ..
                }) = &mut item.kind
                {
                    *trailing_comments = comment_nodes(trailing);
                }
                item
            }
        },
    )
}

fn concept_decl() -> impl Strategy<Value = Item> {
    let rule = (docs(), comments(), term(), body()).prop_map(|(docs, comments, value, body)| {
        annotated(
            build::value_rule(value, body),
            &docs,
            &comments,
            ValueRule::with_docs,
            ValueRule::with_comment,
        )
    });
    (
        lower(),
        params(),
        upper(),
        prop::collection::vec(rule, 0..4),
        comments(),
    )
        .prop_map(|(name, params, result, rules, trailing)| {
            let mut item = ok(build::concept(&name, params, &result, rules));
            if let ItemKind::Concept(c) = &mut item.kind {
                c.trailing_comments = comment_nodes(trailing);
            }
            item
        })
}

fn trp_decl() -> impl Strategy<Value = Item> {
    let action_rule = (
        lower(),
        prop::option::of(prop::collection::vec(term(), 0..3)),
        body(),
    )
        .prop_map(|(name, args, condition)| match args {
            Some(args) => ok(build::action_with_args(&name, args, condition)),
            None => ok(build::action(&name, condition)),
        });
    let rule = prop_oneof![nonempty_body().prop_map(build::goal), action_rule];
    let rule = (docs(), comments(), rule).prop_map(|(docs, comments, rule)| {
        annotated(
            rule,
            &docs,
            &comments,
            TrpRule::with_docs,
            TrpRule::with_comment,
        )
    });
    (
        lower(),
        params(),
        upper(),
        prop::collection::vec(rule, 0..5),
        comments(),
    )
        .prop_map(|(name, params, result, rules, trailing)| {
            let mut item = ok(build::trp(&name, params, rules));
            if let ItemKind::Trp(t) = &mut item.kind {
                // The grammar takes any result type (the checker wants `Action`).
                t.result = TypeRef {
                    name: ident(result),
                };
                t.trailing_comments = comment_nodes(trailing);
            }
            item
        })
}

fn learn_decl() -> impl Strategy<Value = Item> {
    let mode_arg = || (mode(), upper());
    let mode_decl = || {
        (
            any::<bool>(),
            lower(),
            prop::collection::vec(mode_arg(), 0..4),
            prop::option::of(mode_arg()),
        )
            .prop_map(|(head, name, args, result)| {
                let args: Vec<(Mode, &str)> = args.iter().map(|(m, t)| (*m, t.as_str())).collect();
                let result = result.as_ref().map(|(m, t)| (*m, t.as_str()));
                if head {
                    ok(build::head_mode(&name, &args, result))
                } else {
                    ok(build::body_mode(&name, &args, result))
                }
            })
    };
    let kind = prop_oneof![
        mode_decl(),
        prop::collection::vec(upper(), 1..4)
            .prop_map(|types| ok(build::compare_types(&strs(&types)))),
        prop::collection::vec((lower(), term()), 1..4).prop_map(|settings| {
            ok(build::settings(
                settings
                    .iter()
                    .map(|(n, v)| (n.as_str(), v.clone()))
                    .collect(),
            ))
        }),
    ];
    (
        lower(),
        prop::collection::vec((comments(), kind), 0..5),
        comments(),
    )
        .prop_map(|(target, entries, trailing)| {
            let kinds = entries.iter().map(|(_, k)| k.clone()).collect();
            let mut item = ok(build::learn(&target, kinds));
            if let ItemKind::Learn(l) = &mut item.kind {
                for (e, (comments, _)) in l.entries.iter_mut().zip(entries) {
                    e.comments = comment_nodes(comments);
                }
                l.trailing_comments = comment_nodes(trailing);
            }
            item
        })
}

fn grammar_decl() -> impl Strategy<Value = Item> {
    let symbol = prop_oneof![
        upper().prop_map(|n| ok(build::non_terminal(&n))),
        (lower(), lower()).prop_map(|(t, a)| ok(build::terminal(&t, &a))),
    ];
    // Up to 40 symbols, so that some rules are wider than a line and get filled.
    let rule = (
        docs(),
        comments(),
        upper(),
        prop::collection::vec(symbol, 1..40),
    )
        .prop_map(|(docs, comments, head, body)| {
            let mut r = ok(build::grammar_rule(&head, body));
            r.docs = docs;
            r.comments = comment_nodes(comments);
            r
        });
    (lower(), prop::collection::vec(rule, 0..4), comments()).prop_map(|(name, rules, trailing)| {
        let mut item = ok(build::grammar(&name, rules));
        if let ItemKind::Grammar(g) = &mut item.kind {
            g.trailing_comments = comment_nodes(trailing);
        }
        item
    })
}

fn item() -> impl Strategy<Value = Item> {
    let item = prop_oneof![
        use_decl(),
        enum_decl(),
        pred_decl(),
        concept_decl(),
        trp_decl(),
        learn_decl(),
        grammar_decl()
    ];
    (docs(), comments(), item).prop_map(|(docs, comments, item)| {
        annotated(item, &docs, &comments, Item::with_docs, Item::with_comment)
    })
}

fn module() -> impl Strategy<Value = Module> {
    (docs(), prop::collection::vec(item(), 0..6), comments()).prop_map(|(docs, items, trailing)| {
        let mut m = ok(build::module(items).with_docs(&strs(&docs)));
        for c in &trailing {
            m = ok(m.with_trailing_comment(c));
        }
        m
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, rng_seed: RngSeed::Fixed(0x7270), ..ProptestConfig::default() })]

    #[test]
    fn print_then_parse_gives_the_tree_back(m in module()) {
        let printed = print(&m);
        let parsed = parse(&printed);
        prop_assert!(parsed.errors.is_empty(), "errors {:?} in\n{}", parsed.errors, printed);
        prop_assert_eq!(parsed.module.without_spans(), m.without_spans(), "printed:\n{}", printed);
        // Structural equality agrees, in every mode, and hashes alike.
        for mode in [Equivalence::WITH_COMMENTS, Equivalence::STRUCTURAL, Equivalence::UP_TO_RENAMING] {
            prop_assert!(mode.eq(&parsed.module, &m), "{:?}", mode);
            prop_assert_eq!(mode.hash_u64(&parsed.module), mode.hash_u64(&m));
        }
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

/// Renames every variable and parameter through one injective map, so each scope is renamed
/// consistently; counts the names changed.
struct RenameAll {
    names: std::collections::HashMap<String, String>,
    renamed: usize,
}

impl VisitMut for RenameAll {
    fn var(&mut self, id: &mut Ident) {
        let next = self.names.len();
        // Longer than any generated name, so never one of them.
        let to = self
            .names
            .entry(id.name.clone())
            .or_insert_with(|| format!("Renamed_{next}"));
        id.name = to.clone();
        self.renamed += 1;
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, rng_seed: RngSeed::Fixed(0x7270), ..ProptestConfig::default() })]

    /// An injective renaming of the variables is equal (and hashes alike) up to renaming, and
    /// unequal as written whenever it renamed something; the renamed tree round-trips too.
    #[test]
    fn consistent_renaming_is_equal_only_up_to_renaming(m in module()) {
        let mut renamed = m.clone();
        let mut visit = RenameAll { names: Default::default(), renamed: 0 };
        renamed.walk_mut(&mut visit);
        let up_to = Equivalence::UP_TO_RENAMING;
        prop_assert!(up_to.eq(&m, &renamed));
        prop_assert_eq!(up_to.hash_u64(&m), up_to.hash_u64(&renamed));
        prop_assert_eq!(Equivalence::STRUCTURAL.eq(&m, &renamed), visit.renamed == 0);
        let parsed = parse(&print(&renamed));
        prop_assert!(parsed.errors.is_empty(), "{:?}", parsed.errors);
        prop_assert!(Equivalence::WITH_COMMENTS.eq(&parsed.module, &renamed));
    }
}
