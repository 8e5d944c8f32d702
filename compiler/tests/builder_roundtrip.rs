//! Property test of the grammar's builder, printer and structural equality together: random
//! well-typed modules built with `trp_grammar::build` (fresh variables from `Vars`, random
//! parameter names, thresholds, units, docs and comments) print, check without errors, and
//! parse back to a tree structurally equal to the one built (comments included); a change of
//! layout only, or of comments only, compares equal (and hashes alike); renaming a variable
//! consistently compares equal up to renaming and unequal as written, and an inconsistent
//! renaming is unequal in both modes.

use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use trp_compiler::{compile_source, MessageFormat};
use trp_grammar::ast::*;
use trp_grammar::build::{self, BuildResult, Vars};
use trp_grammar::lexer::{lex, Token};
use trp_grammar::{parse, print, Equivalence};

/// One literal (or a short conjunction) of a condition, as plain data.
#[derive(Debug, Clone)]
enum Lit {
    Closest { op: CmpOp, d: f64 },
    Attr { d: f64 },
    Bearing { degrees: bool, a: f64 },
    LandmarkKind { kind: &'static str, d: f64 },
    Zone { free: bool },
    NotInGoal,
    InGoalWithin { d: f64 },
    GoalDist { d: f64 },
    GoalAngle { a: f64 },
    Rear,
    NotCloser { d: f64 },
    Near,
    Clearance { d: f64 },
    Helper { action: &'static str },
}

const PRIMITIVES: &[&str] = &["go_fwd", "go_backward", "turn_left", "turn_right", "stop"];
const PARAM_NAMES: &[&str] = &["S", "St", "S0", "State_1", "World"];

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

/// Distances: everyday, arbitrary precision, and the odd zero of either sign.
fn dist() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => 0.05f64..4.0,
        1 => prop::sample::select(vec![0.0, -0.0, 0.49, 1.0, 1e-7]),
    ]
}

fn lit() -> impl Strategy<Value = Lit> {
    prop_oneof![
        (cmp_op(), dist()).prop_map(|(op, d)| Lit::Closest { op, d }),
        dist().prop_map(|d| Lit::Attr { d }),
        (any::<bool>(), -180.0f64..180.0).prop_map(|(degrees, a)| Lit::Bearing {
            degrees,
            a: if degrees { a } else { a.to_radians() }
        }),
        (
            prop::sample::select(vec!["left", "right", "corner", "wall"]),
            dist()
        )
            .prop_map(|(kind, d)| Lit::LandmarkKind { kind, d }),
        any::<bool>().prop_map(|free| Lit::Zone { free }),
        Just(Lit::NotInGoal),
        dist().prop_map(|d| Lit::InGoalWithin { d }),
        dist().prop_map(|d| Lit::GoalDist { d }),
        (-3.0f64..3.0).prop_map(|a| Lit::GoalAngle { a }),
        Just(Lit::Rear),
        dist().prop_map(|d| Lit::NotCloser { d }),
        Just(Lit::Near),
        dist().prop_map(|d| Lit::Clearance { d }),
        prop::sample::select(PRIMITIVES).prop_map(|action| Lit::Helper { action }),
    ]
}

fn meters(d: f64) -> BuildResult<Term> {
    build::quantity(d, Some(Unit::M))
}

/// The literals of `lit`, with fresh variables for what they bind; `s` is the state.
fn literals(lit: &Lit, s: &str, vars: &mut Vars) -> BuildResult<Vec<Literal>> {
    let st = || build::var(s);
    let w = build::wildcard;
    Ok(match lit {
        Lit::Closest { op, d } => {
            let dv = vars.fresh_for_type("Meters");
            vec![
                build::call("closest_obst", vec![st()?, w(), dv.clone(), w()])?,
                build::compare(dv, *op, meters(*d)?),
            ]
        }
        Lit::Attr { d } => {
            let l = vars.fresh_for_type("Landmark");
            vec![
                build::call("closest_obst", vec![st()?, l.clone(), w(), w()])?,
                build::compare(build::apply("attr", vec![l])?, CmpOp::Gt, meters(*d)?),
            ]
        }
        Lit::Bearing { degrees, a } => {
            let av = vars.fresh_for_type("Radians");
            let unit = if *degrees { Unit::Deg } else { Unit::Rad };
            vec![
                build::call("closest_obst", vec![st()?, w(), w(), av.clone()])?,
                build::compare(av, CmpOp::Lt, build::quantity(*a, Some(unit))?),
            ]
        }
        Lit::LandmarkKind { kind, d } => {
            let l = vars.fresh_for_type("Landmark");
            vec![
                build::call("landmark", vec![st()?, l.clone()])?,
                build::compare(
                    build::apply("kind", vec![l.clone()])?,
                    CmpOp::Eq,
                    build::symbol(kind)?,
                ),
                build::compare(build::apply("dist", vec![l])?, CmpOp::Le, meters(*d)?),
            ]
        }
        Lit::Zone { free } => vec![build::compare(
            build::apply("front_zone", vec![st()?])?,
            CmpOp::Eq,
            build::symbol(if *free { "obstacle_free" } else { "obstacle" })?,
        )],
        Lit::NotInGoal => vec![build::not(vec![build::call("in_goal", vec![st()?])?])?],
        Lit::InGoalWithin { d } => vec![build::call("in_goal_within", vec![st()?, meters(*d)?])?],
        Lit::GoalDist { d } => vec![build::compare(
            build::apply("goal_dist", vec![st()?])?,
            CmpOp::Gt,
            meters(*d)?,
        )],
        Lit::GoalAngle { a } => vec![build::compare(
            build::apply("goal_angle", vec![st()?])?,
            CmpOp::Ge,
            build::quantity(*a, Some(Unit::Rad))?,
        )],
        Lit::Rear => vec![build::call("rear", vec![st()?])?],
        Lit::NotCloser { d } => {
            // Inside `not`, a variable is local to the negation: fresh all the same.
            let dv = vars.fresh_for_type("Meters");
            vec![build::not(vec![
                build::call("closest_obst", vec![st()?, w(), dv.clone(), w()])?,
                build::compare(dv, CmpOp::Lt, meters(*d)?),
            ])?]
        }
        Lit::Near => {
            let l = vars.fresh_for_type("Landmark");
            vec![
                build::call("near", vec![st()?, l.clone()])?,
                build::compare(
                    build::apply("kind", vec![l])?,
                    CmpOp::Ne,
                    build::symbol("wall")?,
                ),
            ]
        }
        Lit::Clearance { d } => vec![build::compare(
            build::apply("clearance", vec![st()?])?,
            CmpOp::Gt,
            meters(*d)?,
        )],
        Lit::Helper { action } => vec![build::compare(
            build::apply("helper", vec![st()?])?,
            CmpOp::Eq,
            build::symbol(action)?,
        )],
    })
}

/// Comment and doc text as the lexer gives it back.
fn text() -> impl Strategy<Value = String> {
    "[a-zA-Z0-9][a-zA-Z0-9 ,.()`-]{0,20}".prop_map(|s| s.trim_end().to_string())
}

/// Optional docs and comment for a node.
fn notes() -> impl Strategy<Value = (Option<String>, Option<String>)> {
    (prop::option::of(text()), prop::option::of(text()))
}

#[derive(Debug, Clone)]
struct Rule {
    action: &'static str,
    /// Call the helper TRP with explicit arguments (`helper(S)`), not implicitly (`helper`).
    explicit: bool,
    body: Vec<Lit>,
    notes: (Option<String>, Option<String>),
}

/// A rule of `top` (which may test `helper`) or of `helper` (which may not: a cycle).
fn rule(actions: &'static [&'static str]) -> impl Strategy<Value = Rule> {
    let in_top = actions.contains(&"helper");
    (
        prop::sample::select(actions),
        any::<bool>(),
        prop::collection::vec(
            lit().prop_filter("helper may not test itself", move |l| {
                in_top || !matches!(l, Lit::Helper { .. })
            }),
            0..4,
        ),
        notes(),
    )
        .prop_map(|(action, explicit, body, notes)| Rule {
            action,
            explicit,
            body,
            notes,
        })
}

#[derive(Debug, Clone)]
struct Recipe {
    state: &'static str,
    zone_threshold: f64,
    near_threshold: f64,
    helper: Vec<Rule>,
    top: Vec<Rule>,
    noise: f64,
    minpos: u32,
    item_notes: Vec<(Option<String>, Option<String>)>,
    module_doc: Option<String>,
}

const TOP_ACTIONS: &[&str] = &[
    "go_fwd",
    "go_backward",
    "turn_left",
    "turn_right",
    "stop",
    "helper",
];

fn recipe() -> impl Strategy<Value = Recipe> {
    (
        prop::sample::select(PARAM_NAMES),
        dist(),
        dist(),
        prop::collection::vec(rule(PRIMITIVES), 0..3),
        prop::collection::vec(rule(TOP_ACTIONS), 1..5),
        0.0f64..0.5,
        1u32..20,
        prop::collection::vec(notes(), 8),
        prop::option::of(text()),
    )
        .prop_map(
            |(
                state,
                zone_threshold,
                near_threshold,
                helper,
                top,
                noise,
                minpos,
                item_notes,
                module_doc,
            )| {
                Recipe {
                    state,
                    zone_threshold,
                    near_threshold,
                    helper,
                    top,
                    noise,
                    minpos,
                    item_notes,
                    module_doc,
                }
            },
        )
}

fn annotate<T>(
    node: T,
    notes: &(Option<String>, Option<String>),
    with_docs: impl Fn(T, &[&str]) -> BuildResult<T>,
    with_comment: impl Fn(T, &str) -> BuildResult<T>,
) -> BuildResult<T> {
    let node = match &notes.0 {
        Some(d) => with_docs(node, &[d.as_str()])?,
        None => node,
    };
    match &notes.1 {
        Some(c) => with_comment(node, c),
        None => Ok(node),
    }
}

fn trp_rules(rules: &[Rule], s: &str, params: &[Param]) -> BuildResult<Vec<TrpRule>> {
    rules
        .iter()
        .map(|r| {
            let mut vars = Vars::from_params(params);
            let mut body = Vec::new();
            for l in &r.body {
                body.extend(literals(l, s, &mut vars)?);
            }
            let rule = if r.action == "helper" && r.explicit {
                build::action_with_args(r.action, vec![build::var(s)?], body)?
            } else {
                build::action(r.action, body)?
            };
            annotate(rule, &r.notes, TrpRule::with_docs, TrpRule::with_comment)
        })
        .collect()
}

fn build_module(r: &Recipe) -> BuildResult<Module> {
    let s = r.state;
    let state = || build::param(None, s, "State");
    let mut items = vec![
        build::use_names(
            &["nav"],
            &[
                "State",
                "Landmark",
                "Meters",
                "closest_obst",
                "landmark",
                "dist",
                "attr",
                "kind",
                "goal_dist",
                "goal_angle",
                "in_goal",
                "in_goal_within",
                "rear",
            ],
        )?,
        build::enumeration("Zone", &["obstacle", "obstacle_free"])?,
    ];

    // concept front_zone(S: State) -> Zone { obstacle :- closest_obst(S, _, D, _), D <= t m. obstacle_free. }
    let params = vec![state()?];
    let mut vars = Vars::from_params(&params);
    let d = vars.fresh_for_type("Meters");
    items.push(build::concept(
        "front_zone",
        params,
        "Zone",
        vec![
            build::value_rule(
                build::symbol("obstacle")?,
                vec![
                    build::call(
                        "closest_obst",
                        vec![
                            build::var(s)?,
                            build::wildcard(),
                            d.clone(),
                            build::wildcard(),
                        ],
                    )?,
                    build::compare(d, CmpOp::Le, meters(r.zone_threshold)?),
                ],
            ),
            build::value_rule(build::symbol("obstacle_free")?, vec![]),
        ],
    )?);

    // pred near(+S: State, -L: Landmark): each clause names its own variables.
    let clause_vars = || {
        let mut v = Vars::new();
        (v.fresh_for_type("State"), v.fresh_for_type("Landmark"))
    };
    let (cs, cl) = clause_vars();
    let near1 = build::clause(
        "near",
        vec![cs.clone(), cl.clone()],
        vec![
            build::call("landmark", vec![cs, cl.clone()])?,
            build::compare(
                build::apply("dist", vec![cl])?,
                CmpOp::Le,
                meters(r.near_threshold)?,
            ),
        ],
    )?;
    let (cs, cl) = clause_vars();
    let near2 = build::clause(
        "near",
        vec![cs.clone(), cl.clone()],
        vec![build::call(
            "closest_obst",
            vec![cs, cl, build::wildcard(), build::wildcard()],
        )?],
    )?;
    items.push(build::pred(
        "near",
        vec![
            build::param(Some(Mode::In), "S", "State")?,
            build::param(Some(Mode::Out), "L", "Landmark")?,
        ],
        None,
        vec![near1, near2],
    )?);

    // pred clearance(+S: State) -> Meters { clearance(S) = D :- closest_obst(S, _, D, _). }
    let mut v = Vars::new();
    let (cs, cd) = (v.fresh_for_type("State"), v.fresh_for_type("Meters"));
    items.push(build::pred(
        "clearance",
        vec![build::param(Some(Mode::In), "S", "State")?],
        Some("Meters"),
        vec![build::clause_with_result(
            "clearance",
            vec![cs.clone()],
            cd.clone(),
            vec![build::call(
                "closest_obst",
                vec![cs, build::wildcard(), cd, build::wildcard()],
            )?],
        )?],
    )?);

    let params = vec![state()?];
    let mut helper = trp_rules(&r.helper, s, &params)?;
    helper.push(build::action("go_fwd", vec![])?);
    items.push(build::trp("helper", params, helper)?);

    let params = vec![state()?];
    let mut top = vec![build::goal(vec![build::call(
        "in_goal",
        vec![build::var(s)?],
    )?])];
    top.extend(trp_rules(&r.top, s, &params)?);
    top.push(build::action("stop", vec![])?);
    items.push(build::trp("top", params, top)?);

    items.push(build::learn(
        "top",
        vec![
            build::head_mode("top", &[(Mode::In, "State")], Some((Mode::Const, "Action")))?,
            build::body_mode(
                "front_zone",
                &[(Mode::In, "State")],
                Some((Mode::Const, "Zone")),
            )?,
            build::body_mode(
                "closest_obst",
                &[
                    (Mode::In, "State"),
                    (Mode::Out, "Landmark"),
                    (Mode::Out, "Meters"),
                    (Mode::Out, "Radians"),
                ],
                None,
            )?,
            build::compare_types(&["Meters", "Radians"])?,
            build::settings(vec![
                ("noise", build::number(r.noise)?),
                ("minpos", build::number(f64::from(r.minpos))?),
            ])?,
        ],
    )?);

    let items = items
        .into_iter()
        .zip(r.item_notes.iter())
        .map(|(item, notes)| annotate(item, notes, Item::with_docs, Item::with_comment))
        .collect::<BuildResult<Vec<_>>>()?;
    let m = build::module(items);
    match &r.module_doc {
        Some(d) => m.with_docs(&[d]),
        None => Ok(m),
    }
}

/// The same tokens in the same order, separated by other whitespace (`picks` chooses it).
/// Comments stay on lines of their own (a comment after code on its line would attach to
/// that code instead: a change of meaning for the printer, not of layout).
fn relayout(text: &str, picks: &[u8]) -> String {
    const GAPS: &[&str] = &[" ", "\n", "  ", "\t", "\n\n    ", " \n  "];
    let (tokens, errors) = lex(text);
    assert!(errors.is_empty());
    let mut out = String::new();
    for (i, (start, tok, end)) in tokens.iter().enumerate() {
        if matches!(tok, Token::Comment(_)) && !out.is_empty() && !out.ends_with('\n') {
            out.push('\n');
        }
        out.push_str(&text[*start..*end]);
        if matches!(tok, Token::Comment(_)) {
            out.push('\n');
        } else {
            let pick = picks.get(i % picks.len().max(1)).copied().unwrap_or(0);
            out.push_str(GAPS[usize::from(pick) % GAPS.len()]);
        }
    }
    out
}

/// `// note` lines inserted before some lines of `text` (after any module docs).
fn with_more_comments(text: &str, picks: &[u8]) -> String {
    let mut out = String::new();
    for (i, line) in text.lines().enumerate() {
        let pick = picks.get(i % picks.len().max(1)).copied().unwrap_or(0);
        if !line.starts_with("//!") && pick % 3 == 0 {
            out.push_str(&format!("// note {i}\n"));
        }
        out.push_str(line);
        out.push('\n');
    }
    out
}

fn rename_term(t: &mut Term, from: &str, to: &str) {
    match t {
        Term::Var(id) if id.name == from => id.name = to.to_string(),
        Term::Call { args, .. } => args.iter_mut().for_each(|a| rename_term(a, from, to)),
        _ => {}
    }
}

fn rename_lits(lits: &mut [Literal], from: &str, to: &str) {
    for l in lits {
        match l {
            Literal::Call { args, .. } => args.iter_mut().for_each(|a| rename_term(a, from, to)),
            Literal::Compare { lhs, rhs, .. } => {
                rename_term(lhs, from, to);
                rename_term(rhs, from, to);
            }
            Literal::Not { body, .. } => rename_lits(body, from, to),
        }
    }
}

/// The `top` TRP of a built module.
fn top_mut(m: &mut Module) -> &mut TrpDecl {
    m.items
        .iter_mut()
        .find_map(|i| match &mut i.kind {
            ItemKind::Trp(t) if t.name.name == "top" => Some(t),
            _ => None,
        })
        .expect("the recipe always builds `top`")
}

/// Renames variable `from` to `to` in `top`: its parameter (when `param`) and its rules (when
/// `rules`).
fn rename_in_top(m: &Module, from: &str, to: &str, param: bool, rules: bool) -> Module {
    let mut m = m.clone();
    let t = top_mut(&mut m);
    if param {
        for p in &mut t.params {
            if p.name.name == from {
                p.name.name = to.to_string();
            }
        }
    }
    if rules {
        for r in &mut t.rules {
            match &mut r.kind {
                TrpRuleKind::Goal { condition } => rename_lits(condition, from, to),
                TrpRuleKind::Action { action, condition } => {
                    if let Some(args) = &mut action.args {
                        args.iter_mut().for_each(|a| rename_term(a, from, to));
                    }
                    rename_lits(condition, from, to);
                }
            }
        }
    }
    m
}

fn checks_clean(text: &str) -> Result<(), String> {
    let c = compile_source("built.trp", text);
    if c.has_errors() {
        Err(format!("{text}\n{}", c.render(false, MessageFormat::Human)))
    } else {
        Ok(())
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 150, rng_seed: RngSeed::Fixed(0x6275), ..ProptestConfig::default() })]

    #[test]
    fn built_modules_print_check_and_parse_back_equal(
        r in recipe(),
        picks in prop::collection::vec(any::<u8>(), 1..40),
    ) {
        let built = build_module(&r);
        prop_assert!(built.is_ok(), "{:?}", built.err());
        let built = built.unwrap();
        let printed = print(&built);
        prop_assert_eq!(checks_clean(&printed), Ok(()));

        let parsed = parse(&printed);
        prop_assert!(parsed.errors.is_empty(), "{:?}\n{}", parsed.errors, printed);
        let back = parsed.module;
        for mode in [Equivalence::STRUCTURAL, Equivalence::WITH_COMMENTS, Equivalence::UP_TO_RENAMING] {
            prop_assert!(mode.eq(&built, &back), "{:?}\n{}", mode, printed);
            prop_assert_eq!(mode.hash_u64(&built), mode.hash_u64(&back));
        }
        prop_assert_eq!(back.without_spans(), built.without_spans());

        // Layout only: the same tokens, other whitespace.
        let moved = relayout(&printed, &picks);
        let moved = parse(&moved);
        prop_assert!(moved.errors.is_empty(), "{:?}", moved.errors);
        prop_assert!(Equivalence::STRUCTURAL.eq(&built, &moved.module));
        prop_assert!(Equivalence::WITH_COMMENTS.eq(&built, &moved.module));
        prop_assert_eq!(Equivalence::STRUCTURAL.hash_u64(&built), Equivalence::STRUCTURAL.hash_u64(&moved.module));
        prop_assert_eq!(print(&moved.module), printed.clone());

        // Comments only: equal unless comments are compared.
        let noted = with_more_comments(&printed, &picks);
        let noted_tree = parse(&noted);
        prop_assert!(noted_tree.errors.is_empty(), "{:?}\n{}", noted_tree.errors, noted);
        prop_assert!(Equivalence::STRUCTURAL.eq(&built, &noted_tree.module));
        prop_assert_eq!(Equivalence::STRUCTURAL.hash_u64(&built), Equivalence::STRUCTURAL.hash_u64(&noted_tree.module));
        if noted != printed {
            prop_assert!(!Equivalence::WITH_COMMENTS.eq(&built, &noted_tree.module), "{}", noted);
        }

        // A consistent renaming of the state variable in `top` (a name no rule uses).
        let renamed = rename_in_top(&built, r.state, "Renamed", true, true);
        prop_assert_eq!(checks_clean(&print(&renamed)), Ok(()));
        prop_assert!(Equivalence::UP_TO_RENAMING.eq(&built, &renamed));
        prop_assert_eq!(Equivalence::UP_TO_RENAMING.hash_u64(&built), Equivalence::UP_TO_RENAMING.hash_u64(&renamed));
        prop_assert!(!Equivalence::STRUCTURAL.eq(&built, &renamed));
        // Renaming only the parameter unbinds the rules' uses (`goal in_goal(S)` at least).
        let param_only = rename_in_top(&built, r.state, "Renamed", true, false);
        prop_assert!(!Equivalence::UP_TO_RENAMING.eq(&built, &param_only));
        prop_assert!(!Equivalence::STRUCTURAL.eq(&built, &param_only));
    }
}
