//! `trp diff`'s library: what changed between two checked programs, as data. Pure (no I/O):
//! [`diff`] compares two trees structurally, [`behaviour`] compares two compiled programs on
//! recorded states; the CLI reads the files and renders the result.
//!
//! What counts as a difference is what changes what the program means, not its text:
//! * layout, docs and comments never do (the trees are compared, spans and trivia ignored);
//! * variables are compared by role (parameter `i`, or the `k`-th local variable of its rule),
//!   so a consistent renaming is no change (see [`canon`]);
//! * items are matched by kind and name; an item found under a new name whose body is the
//!   same up to renaming ([`trp_grammar::Equivalence::UP_TO_RENAMING`], after the renames
//!   found so far are carried over) is *renamed*, not removed and added, and every reference
//!   to it is carried over too; an enum's variants left over on both sides are renamed when
//!   they are as many;
//! * the rules of a TRP, concept or predicate are an ordered list (first match wins), aligned
//!   by a longest common subsequence (`similar`'s Myers diff); a rule that left one place and
//!   reappears in another is *moved*, with the rules it overtook, and whether that can change
//!   a decision (it can where both apply and they choose differently);
//! * inside a changed rule, literals are aligned the same way; a comparison whose constant
//!   alone changed is a *threshold* change with both values and units, printed by the one
//!   printer (`D <= 0.49 m` → `D <= 0.52 m`). Degrees and radians compare by value.
//!
//! Rule indices are 1-based, as a listing counts them.

pub mod behaviour;
mod canon;
mod rules;

use canon::{canonical_item, Renames};
use rules::RuleView;
use serde::Serialize;
use std::collections::{BTreeSet, HashMap};
use trp_grammar::ast::*;
use trp_grammar::{print_item, print_params, print_term, print_trp_rule, Equivalence};

/// Items compare up to renaming (after variables are named by role, see [`canon`]).
const EQ_ITEM: Equivalence = Equivalence {
    angles_in_radians: true,
    ..Equivalence::UP_TO_RENAMING
};
/// Rules and literals compare with role-named variables as they are: a parameter is not a
/// local, so the renaming mode (one scope per node compared) would be too lenient here.
const EQ_RULE: Equivalence = Equivalence {
    angles_in_radians: true,
    ..Equivalence::STRUCTURAL
};

/// One side of a comparison: a checked tree and the text it was parsed from (for lines).
#[derive(Debug, Clone, Copy)]
pub struct Side<'a> {
    pub module: &'a Module,
    pub text: &'a str,
}

/// Every difference between two programs; empty when they mean the same.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Diff {
    pub items: Vec<ItemDiff>,
    /// Old names to new ones, for TRPs, concepts, predicates and enums.
    #[serde(skip)]
    pub renamed: HashMap<String, String>,
}

impl Diff {
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// The new name of the old item `name` (itself when not renamed).
    pub fn new_name<'a>(&'a self, name: &'a str) -> &'a str {
        self.renamed.get(name).map_or(name, String::as_str)
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ItemKindName {
    Use,
    Enum,
    Pred,
    Concept,
    Trp,
    Learn,
    Grammar,
}

impl ItemKindName {
    pub fn keyword(self) -> &'static str {
        match self {
            ItemKindName::Use => "use",
            ItemKindName::Enum => "enum",
            ItemKindName::Pred => "pred",
            ItemKindName::Concept => "concept",
            ItemKindName::Trp => "trp",
            ItemKindName::Learn => "learn",
            ItemKindName::Grammar => "grammar",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    Added,
    Removed,
    /// Same body under a new name (`changes` may still list renamed variants).
    Renamed,
    Changed,
}

/// What happened to one item.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ItemDiff {
    pub kind: ItemKindName,
    /// The new name (the old one for a removed item); a `use`'s module path.
    pub name: String,
    /// The old name, when renamed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub old_name: Option<String>,
    pub status: Status,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub old_line: Option<u32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub new_line: Option<u32>,
    /// The whole item as the printer writes it (docs and comments left out), for an added
    /// or removed item.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub text: Option<String>,
    pub changes: Vec<Change>,
}

/// A rule by its place: 1-based index in its list, line, and text on one line.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RuleRef {
    pub index: usize,
    pub line: u32,
    pub text: String,
}

/// A rule whose order against a moved one flipped.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Overtaken {
    pub old_index: usize,
    pub new_index: usize,
    /// The rule, as in the new program.
    pub text: String,
    /// It came before the moved rule in the old program (and after it in the new one).
    pub was_before: bool,
    /// On states where both rules apply: the old program's head and the new one's.
    pub old_choice: String,
    pub new_choice: String,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "change", rename_all = "snake_case")]
pub enum Change {
    /// Parameters or result type changed: both headers.
    Signature {
        old: String,
        new: String,
    },
    VariantAdded {
        name: String,
    },
    VariantRemoved {
        name: String,
    },
    VariantRenamed {
        old: String,
        new: String,
    },
    ImportAdded {
        name: String,
    },
    ImportRemoved {
        name: String,
    },
    RuleAdded {
        rule: RuleRef,
    },
    RuleRemoved {
        rule: RuleRef,
    },
    /// The same rule at another place in the list; order matters (first match wins).
    RuleMoved {
        old: RuleRef,
        new: RuleRef,
        overtaken: Vec<Overtaken>,
        /// Some overtaken rule chooses differently, so states where both apply change.
        can_change_decisions: bool,
    },
    RuleChanged {
        old: RuleRef,
        new: RuleRef,
        details: Vec<Detail>,
    },
    /// A `learn` block entry, a grammar production (or a predicate's whole body, extern on
    /// one side) added, removed or changed.
    EntryAdded {
        text: String,
    },
    EntryRemoved {
        text: String,
    },
    EntryChanged {
        old: String,
        new: String,
    },
}

/// A change inside one rule.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "detail", rename_all = "snake_case")]
pub enum Detail {
    /// The action, value or clause head.
    Head {
        old: String,
        new: String,
    },
    /// The same comparison with another constant.
    Threshold {
        old: String,
        new: String,
        old_value: f64,
        new_value: f64,
        old_unit: Option<String>,
        new_unit: Option<String>,
        /// The constants as a literal reads (`0.49 m`).
        old_quantity: String,
        new_quantity: String,
    },
    LiteralChanged {
        old: String,
        new: String,
    },
    LiteralAdded {
        text: String,
    },
    LiteralRemoved {
        text: String,
    },
    /// The same literals in another order (it decides which solution is found first).
    LiteralsReordered {
        old: String,
        new: String,
    },
}

/// Byte offsets to 1-based lines.
struct Lines(Vec<usize>);

impl Lines {
    fn new(text: &str) -> Self {
        Lines(
            std::iter::once(0)
                .chain(text.match_indices('\n').map(|(i, _)| i + 1))
                .collect(),
        )
    }
    fn line(&self, span: Span) -> u32 {
        let i = self.0.partition_point(|&s| s <= span.start as usize);
        i.max(1) as u32
    }
}

fn kind_of(item: &Item) -> ItemKindName {
    match &item.kind {
        ItemKind::Use(_) => ItemKindName::Use,
        ItemKind::Enum(_) => ItemKindName::Enum,
        ItemKind::Pred(_) => ItemKindName::Pred,
        ItemKind::Concept(_) => ItemKindName::Concept,
        ItemKind::Trp(_) => ItemKindName::Trp,
        ItemKind::Learn(_) => ItemKindName::Learn,
        ItemKind::Grammar(_) => ItemKindName::Grammar,
    }
}

fn name_of(item: &Item) -> String {
    match &item.kind {
        ItemKind::Use(u) => use_path(u),
        ItemKind::Enum(e) => e.name.name.clone(),
        ItemKind::Pred(p) => p.name.name.clone(),
        ItemKind::Concept(c) => c.name.name.clone(),
        ItemKind::Trp(t) => t.name.name.clone(),
        ItemKind::Learn(l) => l.target.name.clone(),
        ItemKind::Grammar(g) => g.name.name.clone(),
    }
}

fn use_path(u: &UseDecl) -> String {
    u.path
        .iter()
        .map(|p| p.name.as_str())
        .collect::<Vec<_>>()
        .join("::")
}

/// One line, as the printer writes it.
fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// The item as printed, without docs and comments.
fn item_text(item: &Item) -> String {
    print_item(item)
        .lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .map(|l| format!("{l}\n"))
        .collect()
}

/// The differences from `old` to `new`.
pub fn diff(old: Side<'_>, new: Side<'_>) -> Diff {
    let (old_lines, new_lines) = (Lines::new(old.text), Lines::new(new.text));
    let olds: Vec<&Item> = non_use(old.module);
    let news: Vec<&Item> = non_use(new.module);
    let mut renames = Renames::default();
    let mut variant_changes: HashMap<String, Vec<Change>> = HashMap::new();
    let mut renamed_items: HashMap<(ItemKindName, String), String> = HashMap::new();

    find_enum_renames(&olds, &news, &mut renames, &mut renamed_items);
    find_variant_changes(&olds, &news, &mut renames, &mut variant_changes);
    find_callable_renames(&olds, &news, &mut renames, &mut renamed_items);

    // The old program in the new one's names.
    let olds_renamed: Vec<Item> = olds
        .iter()
        .map(|i| {
            let mut i = (*i).clone();
            renames.item(&mut i);
            i
        })
        .collect();

    let new_keys: HashMap<(ItemKindName, String), usize> = news
        .iter()
        .enumerate()
        .map(|(i, it)| ((kind_of(it), name_of(it)), i))
        .collect();
    let mut partner_of_new: Vec<Option<usize>> = vec![None; news.len()];
    let mut partner_of_old: Vec<Option<usize>> = vec![None; olds.len()];
    for (o, it) in olds_renamed.iter().enumerate() {
        if let Some(&n) = new_keys.get(&(kind_of(it), name_of(it))) {
            if partner_of_new[n].is_none() {
                partner_of_new[n] = Some(o);
                partner_of_old[o] = Some(n);
            }
        }
    }

    let mut entries: Vec<(usize, u8, ItemDiff)> = Vec::new();
    for (n, new_item) in news.iter().enumerate() {
        let new_line = Some(new_lines.line(new_item.span));
        let kind = kind_of(new_item);
        let name = name_of(new_item);
        let Some(o) = partner_of_new[n] else {
            entries.push((
                n,
                1,
                ItemDiff {
                    kind,
                    name,
                    old_name: None,
                    status: Status::Added,
                    old_line: None,
                    new_line,
                    text: Some(item_text(new_item)),
                    changes: Vec::new(),
                },
            ));
            continue;
        };
        let old_name = name_of(olds[o]);
        let mut changes = match kind {
            ItemKindName::Enum => variant_changes.remove(&name).unwrap_or_default(),
            _ => Vec::new(),
        };
        let (a, b) = (canonical_item(&olds_renamed[o]), canonical_item(new_item));
        if !EQ_ITEM.eq(&a, &b) {
            changes.extend(item_changes(
                (&olds_renamed[o], &a, &old_lines),
                (new_item, &b, &new_lines),
            ));
        }
        let renamed = renamed_items.contains_key(&(kind, old_name.clone()));
        if changes.is_empty() && !renamed {
            continue;
        }
        entries.push((
            n,
            1,
            ItemDiff {
                kind,
                name,
                old_name: renamed.then_some(old_name),
                status: if renamed && changes.is_empty() {
                    Status::Renamed
                } else {
                    Status::Changed
                },
                old_line: Some(old_lines.line(olds[o].span)),
                new_line,
                text: None,
                changes,
            },
        ));
    }
    for (o, old_item) in olds.iter().enumerate() {
        if partner_of_old[o].is_some() {
            continue;
        }
        // After the new partner of the nearest paired item before it.
        let anchor = (0..o)
            .rev()
            .find_map(|p| partner_of_old[p])
            .map_or(0, |n| n + 1);
        entries.push((
            anchor,
            0,
            ItemDiff {
                kind: kind_of(old_item),
                name: name_of(old_item),
                old_name: None,
                status: Status::Removed,
                old_line: Some(old_lines.line(old_item.span)),
                new_line: None,
                text: Some(item_text(old_item)),
                changes: Vec::new(),
            },
        ));
    }
    entries.sort_by_key(|(n, tie, _)| (*n, *tie));
    let mut items: Vec<ItemDiff> = use_changes(old, new, &renames, &old_lines, &new_lines);
    items.extend(entries.into_iter().map(|(_, _, d)| d));
    // Variants are left out: a variant may share a name with a TRP.
    let mut renamed: HashMap<String, String> = renames.callables.clone();
    renamed.extend(renames.types.clone());
    Diff { items, renamed }
}

fn non_use(m: &Module) -> Vec<&Item> {
    m.items
        .iter()
        .filter(|i| !matches!(i.kind, ItemKind::Use(_)))
        .collect()
}

fn enum_of(item: &Item) -> Option<&EnumDecl> {
    match &item.kind {
        ItemKind::Enum(e) => Some(e),
        _ => None,
    }
}

/// Enums missing on each side with the same variants: renamed.
fn find_enum_renames(
    olds: &[&Item],
    news: &[&Item],
    renames: &mut Renames,
    renamed: &mut HashMap<(ItemKindName, String), String>,
) {
    let new_names: BTreeSet<&str> = news
        .iter()
        .filter_map(|i| enum_of(i))
        .map(|e| e.name.name.as_str())
        .collect();
    let old_names: BTreeSet<&str> = olds
        .iter()
        .filter_map(|i| enum_of(i))
        .map(|e| e.name.name.as_str())
        .collect();
    let variants = |e: &EnumDecl| -> BTreeSet<String> {
        e.variants.iter().map(|v| v.name.name.clone()).collect()
    };
    let mut taken: BTreeSet<String> = BTreeSet::new();
    for oe in olds.iter().filter_map(|i| enum_of(i)) {
        if new_names.contains(oe.name.name.as_str()) {
            continue;
        }
        let found = news.iter().filter_map(|i| enum_of(i)).find(|ne| {
            !old_names.contains(ne.name.name.as_str())
                && !taken.contains(&ne.name.name)
                && variants(ne) == variants(oe)
        });
        if let Some(ne) = found {
            taken.insert(ne.name.name.clone());
            renames
                .types
                .insert(oe.name.name.clone(), ne.name.name.clone());
            renamed.insert(
                (ItemKindName::Enum, oe.name.name.clone()),
                ne.name.name.clone(),
            );
        }
    }
}

/// Variants of one enum (paired by its new name): those on one side only, and those renamed
/// (as many left over on each side, paired in order). A variant name declared by more than
/// one enum on a side is not carried over: its uses could mean either.
fn find_variant_changes(
    olds: &[&Item],
    news: &[&Item],
    renames: &mut Renames,
    changes: &mut HashMap<String, Vec<Change>>,
) {
    let count = |items: &[&Item]| -> HashMap<String, usize> {
        let mut m = HashMap::new();
        for e in items.iter().filter_map(|i| enum_of(i)) {
            for v in &e.variants {
                *m.entry(v.name.name.clone()).or_insert(0) += 1;
            }
        }
        m
    };
    let (old_counts, new_counts) = (count(olds), count(news));
    for oe in olds.iter().filter_map(|i| enum_of(i)) {
        let new_name = renames
            .types
            .get(&oe.name.name)
            .cloned()
            .unwrap_or_else(|| oe.name.name.clone());
        let Some(ne) = news
            .iter()
            .filter_map(|i| enum_of(i))
            .find(|e| e.name.name == new_name)
        else {
            continue;
        };
        let in_new: BTreeSet<&str> = ne.variants.iter().map(|v| v.name.name.as_str()).collect();
        let in_old: BTreeSet<&str> = oe.variants.iter().map(|v| v.name.name.as_str()).collect();
        let gone: Vec<&str> = oe
            .variants
            .iter()
            .map(|v| v.name.name.as_str())
            .filter(|v| !in_new.contains(v))
            .collect();
        let came: Vec<&str> = ne
            .variants
            .iter()
            .map(|v| v.name.name.as_str())
            .filter(|v| !in_old.contains(v))
            .collect();
        let mut list = Vec::new();
        if gone.len() == came.len() {
            for (g, c) in gone.iter().zip(&came) {
                list.push(Change::VariantRenamed {
                    old: g.to_string(),
                    new: c.to_string(),
                });
                if old_counts.get(*g) == Some(&1) && new_counts.get(*c) == Some(&1) {
                    renames.variants.insert(g.to_string(), c.to_string());
                }
            }
        } else {
            list.extend(gone.iter().map(|g| Change::VariantRemoved {
                name: g.to_string(),
            }));
            list.extend(came.iter().map(|c| Change::VariantAdded {
                name: c.to_string(),
            }));
        }
        if !list.is_empty() {
            changes.insert(new_name, list);
        }
    }
}

/// TRPs, concepts and predicates missing on each side whose bodies are the same once the
/// renames found so far (and this one) are carried over: renamed. Repeated until nothing new
/// is found, so a TRP that delegates to a renamed TRP is found too.
fn find_callable_renames(
    olds: &[&Item],
    news: &[&Item],
    renames: &mut Renames,
    renamed: &mut HashMap<(ItemKindName, String), String>,
) {
    let callable = |k: ItemKindName| {
        matches!(
            k,
            ItemKindName::Pred | ItemKindName::Concept | ItemKindName::Trp
        )
    };
    let new_names: BTreeSet<(ItemKindName, String)> =
        news.iter().map(|i| (kind_of(i), name_of(i))).collect();
    let old_names: BTreeSet<(ItemKindName, String)> =
        olds.iter().map(|i| (kind_of(i), name_of(i))).collect();
    let news_canon: Vec<Item> = news.iter().map(|i| canonical_item(i)).collect();
    let mut taken: BTreeSet<usize> = BTreeSet::new();
    // Each round finds at least one rename or stops; there are at most `olds.len()`.
    for _ in 0..=olds.len() {
        let mut found_any = false;
        for old in olds {
            let (k, name) = (kind_of(old), name_of(old));
            if !callable(k)
                || new_names.contains(&(k, name.clone()))
                || renames.callables.contains_key(&name)
            {
                continue;
            }
            for (n, new) in news.iter().enumerate() {
                let new_name = name_of(new);
                if kind_of(new) != k
                    || taken.contains(&n)
                    || old_names.contains(&(k, new_name.clone()))
                {
                    continue;
                }
                let mut trial = renames.clone();
                trial.callables.insert(name.clone(), new_name.clone());
                let mut candidate = (*old).clone();
                trial.item(&mut candidate);
                if EQ_ITEM.eq(&canonical_item(&candidate), &news_canon[n]) {
                    taken.insert(n);
                    renames.callables.insert(name.clone(), new_name.clone());
                    renamed.insert((k, name.clone()), new_name);
                    found_any = true;
                    break;
                }
            }
        }
        if !found_any {
            break;
        }
    }
}

/// Imported names per module path.
fn imports(m: &Module, renames: Option<&Renames>) -> Vec<(String, BTreeSet<String>, Span)> {
    let mut out: Vec<(String, BTreeSet<String>, Span)> = Vec::new();
    for item in &m.items {
        let ItemKind::Use(u) = &item.kind else {
            continue;
        };
        let mut u = u.clone();
        if let Some(r) = renames {
            let mut wrapped = Item {
                docs: Vec::new(),
                comments: Vec::new(),
                kind: ItemKind::Use(u),
                span: item.span,
                id: item.id,
            };
            r.item(&mut wrapped);
            let ItemKind::Use(back) = wrapped.kind else {
                continue;
            };
            u = back;
        }
        let names: BTreeSet<String> = match &u.names {
            UseNames::Glob(_) => std::iter::once("*".to_string()).collect(),
            UseNames::Names(ns) => ns.iter().map(|n| n.name.clone()).collect(),
        };
        let path = use_path(&u);
        match out.iter_mut().find(|(p, _, _)| *p == path) {
            Some((_, set, _)) => set.extend(names),
            None => out.push((path, names, item.span)),
        }
    }
    out
}

fn use_changes(
    old: Side<'_>,
    new: Side<'_>,
    renames: &Renames,
    old_lines: &Lines,
    new_lines: &Lines,
) -> Vec<ItemDiff> {
    let (o, n) = (
        imports(old.module, Some(renames)),
        imports(new.module, None),
    );
    let mut out = Vec::new();
    for (path, names, span) in &n {
        let before = o.iter().find(|(p, _, _)| p == path);
        let empty = BTreeSet::new();
        let old_names = before.map_or(&empty, |(_, s, _)| s);
        let mut changes: Vec<Change> = old_names
            .difference(names)
            .map(|x| Change::ImportRemoved { name: x.clone() })
            .collect();
        changes.extend(
            names
                .difference(old_names)
                .map(|x| Change::ImportAdded { name: x.clone() }),
        );
        if changes.is_empty() {
            continue;
        }
        out.push(ItemDiff {
            kind: ItemKindName::Use,
            name: path.clone(),
            old_name: None,
            status: if before.is_some() {
                Status::Changed
            } else {
                Status::Added
            },
            old_line: before.map(|(_, _, s)| old_lines.line(*s)),
            new_line: Some(new_lines.line(*span)),
            text: None,
            changes,
        });
    }
    for (path, names, span) in &o {
        if n.iter().any(|(p, _, _)| p == path) {
            continue;
        }
        out.push(ItemDiff {
            kind: ItemKindName::Use,
            name: path.clone(),
            old_name: None,
            status: Status::Removed,
            old_line: Some(old_lines.line(*span)),
            new_line: None,
            text: None,
            changes: names
                .iter()
                .map(|x| Change::ImportRemoved { name: x.clone() })
                .collect(),
        });
    }
    out
}

/// The changes inside a paired item that differs: `(as written, role-named, lines)` a side.
fn item_changes(old: (&Item, &Item, &Lines), new: (&Item, &Item, &Lines)) -> Vec<Change> {
    let mut out = Vec::new();
    match (&old.0.kind, &new.0.kind, &old.1.kind, &new.1.kind) {
        (ItemKind::Trp(a), ItemKind::Trp(b), ItemKind::Trp(ca), ItemKind::Trp(cb)) => {
            signature(&mut out, "trp", (a, ca), (b, cb), |t| {
                (&t.name, &t.params, Some(&t.result))
            });
            let va = trp_views(a, ca, old.2);
            let vb = trp_views(b, cb, new.2);
            out.extend(rules::diff(&va, &vb));
        }
        (
            ItemKind::Concept(a),
            ItemKind::Concept(b),
            ItemKind::Concept(ca),
            ItemKind::Concept(cb),
        ) => {
            signature(&mut out, "concept", (a, ca), (b, cb), |c| {
                (&c.name, &c.params, Some(&c.result))
            });
            let va = concept_views(a, ca, old.2);
            let vb = concept_views(b, cb, new.2);
            out.extend(rules::diff(&va, &vb));
        }
        (ItemKind::Pred(a), ItemKind::Pred(b), ItemKind::Pred(ca), ItemKind::Pred(cb)) => {
            signature(&mut out, "pred", (a, ca), (b, cb), |p| {
                (&p.name, &p.params, p.result.as_ref())
            });
            match (&a.body, &b.body, &ca.body, &cb.body) {
                (
                    PredBody::Clauses { clauses: xa, .. },
                    PredBody::Clauses { clauses: xb, .. },
                    PredBody::Clauses { clauses: cxa, .. },
                    PredBody::Clauses { clauses: cxb, .. },
                ) => {
                    let va = clause_views(xa, cxa, old.2);
                    let vb = clause_views(xb, cxb, new.2);
                    out.extend(rules::diff(&va, &vb));
                }
                (PredBody::Extern, PredBody::Extern, ..) => {}
                _ => out.push(Change::EntryChanged {
                    old: item_text(old.0).trim_end().to_string(),
                    new: item_text(new.0).trim_end().to_string(),
                }),
            }
        }
        (ItemKind::Learn(a), ItemKind::Learn(b), ..) => out.extend(learn_changes(a, b)),
        (ItemKind::Grammar(a), ItemKind::Grammar(b), ..) => out.extend(grammar_changes(a, b)),
        // Enums: their variants were compared before (a variant order is no difference).
        _ => {}
    }
    out
}

/// Parameters or result changed (compared role-named): both headers, as written.
fn signature<T>(
    out: &mut Vec<Change>,
    keyword: &str,
    old: (&T, &T),
    new: (&T, &T),
    parts: impl Fn(&T) -> (&Ident, &Vec<Param>, Option<&TypeRef>),
) {
    let (_, pa, ra) = parts(old.1);
    let (_, pb, rb) = parts(new.1);
    if EQ_RULE.eq(pa, pb) && ra.map(|r| &r.name.name) == rb.map(|r| &r.name.name) {
        return;
    }
    let header = |t: &T| {
        let (name, ps, r) = parts(t);
        let mut s = format!("{keyword} {}({})", name.name, print_params(ps));
        if let Some(r) = r {
            s.push_str(&format!(" -> {}", r.name.name));
        }
        s
    };
    out.push(Change::Signature {
        old: header(old.0),
        new: header(new.0),
    });
}

fn action_head(a: &ActionRef) -> String {
    match &a.args {
        Some(args) => format!(
            "{}({})",
            a.name.name,
            args.iter().map(print_term).collect::<Vec<_>>().join(", ")
        ),
        None => a.name.name.clone(),
    }
}

fn trp_views(t: &TrpDecl, c: &TrpDecl, lines: &Lines) -> Vec<RuleView> {
    t.rules
        .iter()
        .zip(&c.rules)
        .map(|(r, cr)| {
            let (head, head_orig, body, body_orig) = match (&r.kind, &cr.kind) {
                (
                    TrpRuleKind::Goal { condition },
                    TrpRuleKind::Goal {
                        condition: canon_cond,
                    },
                ) => (
                    "goal".to_string(),
                    "goal".to_string(),
                    canon_cond.clone(),
                    condition.clone(),
                ),
                (
                    TrpRuleKind::Action { action, condition },
                    TrpRuleKind::Action {
                        action: ca,
                        condition: cc,
                    },
                ) => (
                    action_head(ca),
                    action_head(action),
                    cc.clone(),
                    condition.clone(),
                ),
                // Canonicalising keeps the shape; unreachable in practice.
                _ => (String::new(), String::new(), Vec::new(), Vec::new()),
            };
            RuleView {
                head,
                head_orig,
                body,
                body_orig,
                text: one_line(&print_trp_rule(r)),
                line: lines.line(r.span),
            }
        })
        .collect()
}

fn concept_views(t: &ConceptDecl, c: &ConceptDecl, lines: &Lines) -> Vec<RuleView> {
    t.rules
        .iter()
        .zip(&c.rules)
        .map(|(r, cr)| RuleView {
            head: print_term(&cr.value),
            head_orig: print_term(&r.value),
            body: cr.body.clone(),
            body_orig: r.body.clone(),
            text: one_line(&trp_grammar::print_value_rule(r)),
            line: lines.line(r.span),
        })
        .collect()
}

fn clause_views(cs: &[Clause], canon: &[Clause], lines: &Lines) -> Vec<RuleView> {
    let head = |c: &Clause| {
        let mut h = format!(
            "{}({})",
            c.head.name,
            c.args.iter().map(print_term).collect::<Vec<_>>().join(", ")
        );
        if let Some(r) = &c.result {
            h.push_str(&format!(" = {}", print_term(r)));
        }
        h
    };
    cs.iter()
        .zip(canon)
        .map(|(c, cc)| RuleView {
            head: head(cc),
            head_orig: head(c),
            body: cc.body.clone(),
            body_orig: c.body.clone(),
            text: one_line(&trp_grammar::print_clause(c)),
            line: lines.line(c.span),
        })
        .collect()
}

/// `learn` entries: a set of declarations (their order is no difference), one change each.
fn learn_changes(a: &LearnDecl, b: &LearnDecl) -> Vec<Change> {
    let text = |e: &LearnEntry| trp_grammar::print_learn_entry(e);
    let mut out = Vec::new();
    let mut matched = vec![false; b.entries.len()];
    let mut gone = Vec::new();
    for ea in &a.entries {
        match b
            .entries
            .iter()
            .enumerate()
            .find(|(j, eb)| !matched[*j] && EQ_RULE.eq(*eb, ea))
        {
            Some((j, _)) => matched[j] = true,
            None => gone.push(ea),
        }
    }
    let came: Vec<&LearnEntry> = b
        .entries
        .iter()
        .zip(&matched)
        .filter(|(_, m)| !**m)
        .map(|(e, _)| e)
        .collect();
    let mut came_used = vec![false; came.len()];
    for ea in gone {
        // The same kind of entry for the same name (or two `set` lines): changed.
        let same_slot = |eb: &LearnEntry| match (&ea.kind, &eb.kind) {
            (LearnEntryKind::Head(x), LearnEntryKind::Head(y))
            | (LearnEntryKind::Body(x), LearnEntryKind::Body(y)) => x.name.name == y.name.name,
            (LearnEntryKind::Set(_), LearnEntryKind::Set(_))
            | (LearnEntryKind::Compare(_), LearnEntryKind::Compare(_)) => true,
            _ => false,
        };
        match came
            .iter()
            .enumerate()
            .find(|(j, eb)| !came_used[*j] && same_slot(eb))
        {
            Some((j, eb)) => {
                came_used[j] = true;
                out.push(Change::EntryChanged {
                    old: text(ea),
                    new: text(eb),
                });
            }
            None => out.push(Change::EntryRemoved { text: text(ea) }),
        }
    }
    for (e, used) in came.iter().zip(came_used) {
        if !used {
            out.push(Change::EntryAdded { text: text(e) });
        }
    }
    out
}

/// A grammar's productions: a set (their order is no difference); a production of the same
/// non-terminal that changed shows both texts.
fn grammar_changes(a: &GrammarDecl, b: &GrammarDecl) -> Vec<Change> {
    let text = |r: &GrammarRule| one_line(&trp_grammar::printer::print_grammar_rule(r));
    let mut matched = vec![false; b.rules.len()];
    let mut gone = Vec::new();
    for ra in &a.rules {
        match (0..b.rules.len()).find(|&j| !matched[j] && EQ_RULE.eq(&b.rules[j], ra)) {
            Some(j) => matched[j] = true,
            None => gone.push(ra),
        }
    }
    let came: Vec<&GrammarRule> = b
        .rules
        .iter()
        .zip(&matched)
        .filter(|(_, m)| !**m)
        .map(|(r, _)| r)
        .collect();
    let mut came_used = vec![false; came.len()];
    let mut out = Vec::new();
    for ra in gone {
        match (0..came.len()).find(|&j| !came_used[j] && came[j].head.name == ra.head.name) {
            Some(j) => {
                came_used[j] = true;
                out.push(Change::EntryChanged {
                    old: text(ra),
                    new: text(came[j]),
                });
            }
            None => out.push(Change::EntryRemoved { text: text(ra) }),
        }
    }
    for (r, used) in came.iter().zip(came_used) {
        if !used {
            out.push(Change::EntryAdded { text: text(r) });
        }
    }
    out
}

#[cfg(test)]
mod tests;
