//! The ordered rule lists of one TRP, concept or predicate, aligned: a longest common
//! subsequence (Myers, from the `similar` crate) over rules compared up to a consistent
//! renaming of variables, then moves (a rule deleted at one place and inserted at another),
//! changed rules (paired within one replaced stretch, by head first), and what is left added
//! or removed. Inside a changed rule the literals are aligned the same way, and a comparison
//! whose constant alone changed is a threshold change.

use super::{Change, Detail, Overtaken, RuleRef, EQ_RULE};
use similar::{capture_diff_slices, Algorithm, DiffOp};
use std::collections::HashMap;
use std::hash::{Hash, Hasher};
use trp_grammar::ast::{Literal, Term};
use trp_grammar::{print_literal, print_literals, print_quantity};

/// One rule, clause or concept rule, seen for comparison.
#[derive(Debug, Clone)]
pub struct RuleView {
    /// The head with variables named by role (`goal`, `go_fwd`, `orient(P0)`, `obstacle`).
    pub head: String,
    /// The head as written.
    pub head_orig: String,
    pub body: Vec<Literal>,
    pub body_orig: Vec<Literal>,
    /// The rule on one line, as the printer writes it.
    pub text: String,
    pub line: u32,
}

/// A rule as an alignment key: equal when heads and bodies are (canonical names).
struct Key<'a> {
    hash: u64,
    head: &'a str,
    body: &'a [Literal],
}

impl PartialEq for Key<'_> {
    fn eq(&self, other: &Self) -> bool {
        self.hash == other.hash
            && self.head == other.head
            && self.body.len() == other.body.len()
            && self
                .body
                .iter()
                .zip(other.body)
                .all(|(a, b)| EQ_RULE.eq(a, b))
    }
}
impl Eq for Key<'_> {}
impl Hash for Key<'_> {
    fn hash<H: Hasher>(&self, state: &mut H) {
        self.hash.hash(state);
    }
}

fn key<'a>(head: &'a str, body: &'a [Literal]) -> Key<'a> {
    let mut h = std::collections::hash_map::DefaultHasher::new();
    head.hash(&mut h);
    body.len().hash(&mut h);
    for l in body {
        EQ_RULE.hash(l, &mut h);
    }
    Key {
        hash: h.finish(),
        head,
        body,
    }
}

fn rule_ref(views: &[RuleView], i: usize) -> RuleRef {
    let v = &views[i];
    RuleRef {
        index: i + 1,
        line: v.line,
        text: v.text.clone(),
    }
}

/// Each key's equivalence class as a number, classes numbered by first appearance: what
/// the sequence diff compares (it wants totally ordered items).
fn classes(old: &[Key], new: &[Key]) -> (Vec<usize>, Vec<usize>) {
    let mut ids: HashMap<&Key, usize> = HashMap::new();
    let mut id = |k| {
        let next = ids.len();
        *ids.entry(k).or_insert(next)
    };
    let a = old.iter().map(&mut id).collect();
    let b = new.iter().map(&mut id).collect();
    (a, b)
}

/// The changes from `old` to `new`, in the order of the new list (removals where they were).
pub fn diff(old: &[RuleView], new: &[RuleView]) -> Vec<Change> {
    let ok: Vec<Key> = old.iter().map(|r| key(&r.head, &r.body)).collect();
    let nk: Vec<Key> = new.iter().map(|r| key(&r.head, &r.body)).collect();
    let (oc, nc) = classes(&ok, &nk);
    let ops = capture_diff_slices(Algorithm::Myers, &oc, &nc);

    // Kept pairs (old, new), and the stretches that were replaced.
    let mut kept: Vec<(usize, usize)> = Vec::new();
    let mut hunks: Vec<(Vec<usize>, Vec<usize>)> = Vec::new();
    for op in &ops {
        match *op {
            DiffOp::Equal {
                old_index,
                new_index,
                len,
            } => kept.extend((0..len).map(|k| (old_index + k, new_index + k))),
            DiffOp::Delete {
                old_index, old_len, ..
            } => hunks.push(((old_index..old_index + old_len).collect(), Vec::new())),
            DiffOp::Insert {
                new_index, new_len, ..
            } => hunks.push((Vec::new(), (new_index..new_index + new_len).collect())),
            DiffOp::Replace {
                old_index,
                old_len,
                new_index,
                new_len,
            } => hunks.push((
                (old_index..old_index + old_len).collect(),
                (new_index..new_index + new_len).collect(),
            )),
        }
    }

    // Moves: the same rule deleted in one place and inserted in another.
    let mut moved: Vec<(usize, usize)> = Vec::new();
    let mut used_new = vec![false; new.len()];
    let mut used_old = vec![false; old.len()];
    let deleted: Vec<usize> = hunks.iter().flat_map(|h| h.0.iter().copied()).collect();
    let inserted: Vec<usize> = hunks.iter().flat_map(|h| h.1.iter().copied()).collect();
    for &o in &deleted {
        if let Some(&n) = inserted.iter().find(|&&n| !used_new[n] && ok[o] == nk[n]) {
            used_new[n] = true;
            used_old[o] = true;
            moved.push((o, n));
        }
    }

    // Changed: within one stretch, same head first, then the rest in order when they share
    // a literal (or are the stretch's only pair).
    let mut changed: Vec<(usize, usize)> = Vec::new();
    for (olds, news) in &hunks {
        let olds: Vec<usize> = olds.iter().copied().filter(|&o| !used_old[o]).collect();
        let news: Vec<usize> = news.iter().copied().filter(|&n| !used_new[n]).collect();
        for &o in &olds {
            if let Some(&n) = news
                .iter()
                .find(|&&n| !used_new[n] && old[o].head == new[n].head)
            {
                used_new[n] = true;
                used_old[o] = true;
                changed.push((o, n));
            }
        }
        let olds: Vec<usize> = olds.into_iter().filter(|&o| !used_old[o]).collect();
        let news: Vec<usize> = news.into_iter().filter(|&n| !used_new[n]).collect();
        let only_pair = olds.len() == 1 && news.len() == 1;
        for (&o, &n) in olds.iter().zip(&news) {
            if only_pair || shares_literal(&old[o], &new[n]) {
                used_new[n] = true;
                used_old[o] = true;
                changed.push((o, n));
            }
        }
    }

    // Every rule present on both sides, for what a move overtakes.
    let mut pairs: Vec<(usize, usize)> = kept.clone();
    pairs.extend(&moved);
    pairs.extend(&changed);

    // Emit in new order; a removed rule goes after the new rule that follows its old
    // predecessor's partner (so it shows where it was).
    let mut out: Vec<(usize, usize, Change)> = Vec::new(); // (new position, tie, change)
    for &(o, n) in &moved {
        out.push((n, 1, moved_change(old, new, o, n, &pairs)));
    }
    for &(o, n) in &changed {
        out.push((n, 1, changed_change(old, new, o, n)));
    }
    for &(o, n) in &kept {
        used_old[o] = true;
        used_new[n] = true;
    }
    for (n, used) in used_new.iter().enumerate() {
        if !used {
            out.push((
                n,
                1,
                Change::RuleAdded {
                    rule: rule_ref(new, n),
                },
            ));
        }
    }
    let mut by_old = pairs.clone();
    by_old.sort_unstable();
    for (o, used) in used_old.iter().enumerate() {
        if !used {
            // Place after the new partner of the nearest kept rule before it.
            let before = by_old.partition_point(|&(po, _)| po < o);
            let anchor = before
                .checked_sub(1)
                .and_then(|i| by_old.get(i))
                .map_or(0, |&(_, pn)| pn + 1);
            out.push((
                anchor,
                0,
                Change::RuleRemoved {
                    rule: rule_ref(old, o),
                },
            ));
        }
    }
    out.sort_by_key(|(n, tie, _)| (*n, *tie));
    out.into_iter().map(|(_, _, c)| c).collect()
}

fn shares_literal(a: &RuleView, b: &RuleView) -> bool {
    a.body_orig
        .iter()
        .any(|l| b.body_orig.iter().any(|m| EQ_RULE.eq(l, m)))
        || a.body
            .iter()
            .any(|l| b.body.iter().any(|m| EQ_RULE.eq(l, m)))
}

/// A rule that moved, and the rules whose order against it flipped.
fn moved_change(
    old: &[RuleView],
    new: &[RuleView],
    o: usize,
    n: usize,
    pairs: &[(usize, usize)],
) -> Change {
    let mut overtaken = Vec::new();
    let mut can_change = false;
    for &(po, pn) in pairs {
        if (po, pn) == (o, n) || (po < o) == (pn < n) {
            continue;
        }
        // Before it in the old order: on states where both apply the other rule won, and now
        // the moved one does (or the reverse).
        let (old_winner, new_winner) = if po < o {
            (&old[po], &new[n])
        } else {
            (&old[o], &new[pn])
        };
        let same = old_winner.head == new_winner.head;
        can_change |= !same;
        overtaken.push(Overtaken {
            old_index: po + 1,
            new_index: pn + 1,
            text: new[pn].text.clone(),
            was_before: po < o,
            old_choice: old_winner.head_orig.clone(),
            new_choice: new_winner.head_orig.clone(),
        });
    }
    Change::RuleMoved {
        old: rule_ref(old, o),
        new: rule_ref(new, n),
        overtaken,
        can_change_decisions: can_change,
    }
}

fn changed_change(old: &[RuleView], new: &[RuleView], o: usize, n: usize) -> Change {
    let (a, b) = (&old[o], &new[n]);
    let mut details = Vec::new();
    if a.head != b.head {
        details.push(Detail::Head {
            old: a.head_orig.clone(),
            new: b.head_orig.clone(),
        });
    }
    // Literals by role-named variables, or by the names as written: learners name their
    // variables stably, and one new variable renumbers every later one by role.
    let by_role = literal_details(&a.body, &b.body, &a.body_orig, &b.body_orig);
    let by_name = literal_details(&a.body_orig, &b.body_orig, &a.body_orig, &b.body_orig);
    details.extend(if by_name.len() < by_role.len() {
        by_name
    } else {
        by_role
    });
    Change::RuleChanged {
        old: rule_ref(old, o),
        new: rule_ref(new, n),
        details,
    }
}

/// Literal changes from `a` to `b` (compared as given; `a_show`, `b_show` are printed).
fn literal_details(
    a: &[Literal],
    b: &[Literal],
    a_show: &[Literal],
    b_show: &[Literal],
) -> Vec<Detail> {
    let ak: Vec<Key> = a.iter().map(|l| key("", std::slice::from_ref(l))).collect();
    let bk: Vec<Key> = b.iter().map(|l| key("", std::slice::from_ref(l))).collect();
    let (ac, bc) = classes(&ak, &bk);
    let ops = capture_diff_slices(Algorithm::Myers, &ac, &bc);
    let mut out = Vec::new();
    let mut removed: Vec<usize> = Vec::new();
    let mut added: Vec<usize> = Vec::new();
    for op in ops {
        match op {
            DiffOp::Equal { .. } => {}
            DiffOp::Delete {
                old_index, old_len, ..
            } => removed.extend(old_index..old_index + old_len),
            DiffOp::Insert {
                new_index, new_len, ..
            } => added.extend(new_index..new_index + new_len),
            DiffOp::Replace {
                old_index,
                old_len,
                new_index,
                new_len,
            } => {
                let olds: Vec<usize> = (old_index..old_index + old_len).collect();
                let mut news: Vec<Option<usize>> =
                    (new_index..new_index + new_len).map(Some).collect();
                let mut left = Vec::new();
                for &i in &olds {
                    let hit = news
                        .iter_mut()
                        .find(|j| j.is_some_and(|j| threshold_pair(&a[i], &b[j]).is_some()));
                    match hit.and_then(Option::take) {
                        Some(j) => {
                            if let Some(d) = threshold_detail(&a[i], &b[j], &a_show[i], &b_show[j])
                            {
                                out.push(d);
                            }
                        }
                        None => left.push(i),
                    }
                }
                let rest: Vec<usize> = news.into_iter().flatten().collect();
                for (k, &i) in left.iter().enumerate() {
                    match rest.get(k) {
                        Some(&j) => out.push(Detail::LiteralChanged {
                            old: print_literal(&a_show[i]),
                            new: print_literal(&b_show[j]),
                        }),
                        None => removed.push(i),
                    }
                }
                added.extend(rest.iter().skip(left.len()));
            }
        }
    }
    // The same literals in another order: a reorder, not a removal and an addition (order
    // in a conjunction decides which solution is found first).
    if !removed.is_empty() && removed.len() == added.len() {
        let mut pending: Vec<usize> = added.clone();
        let all_found =
            removed
                .iter()
                .all(|&i| match pending.iter().position(|&j| ak[i] == bk[j]) {
                    Some(p) => {
                        pending.remove(p);
                        true
                    }
                    None => false,
                });
        if all_found {
            out.push(Detail::LiteralsReordered {
                old: print_literals(a_show),
                new: print_literals(b_show),
            });
            return out;
        }
    }
    for i in removed {
        out.push(Detail::LiteralRemoved {
            text: print_literal(&a_show[i]),
        });
    }
    for j in added {
        out.push(Detail::LiteralAdded {
            text: print_literal(&b_show[j]),
        });
    }
    out
}

/// A comparison with a constant on one side: the other side, the operator, which side the
/// constant is on, and the constant.
fn threshold_shape(l: &Literal) -> Option<(&Term, trp_grammar::ast::CmpOp, bool, &Term)> {
    let Literal::Compare { lhs, op, rhs, .. } = l else {
        return None;
    };
    match (lhs, rhs) {
        (other, n @ Term::Number { .. }) if !matches!(other, Term::Number { .. }) => {
            Some((other, *op, true, n))
        }
        (n @ Term::Number { .. }, other) if !matches!(other, Term::Number { .. }) => {
            Some((other, *op, false, n))
        }
        _ => None,
    }
}

/// `Some` when `a` and `b` are the same comparison with another constant.
fn threshold_pair<'a>(a: &'a Literal, b: &'a Literal) -> Option<(&'a Term, &'a Term)> {
    let (ta, oa, ra, na) = threshold_shape(a)?;
    let (tb, ob, rb, nb) = threshold_shape(b)?;
    (oa == ob && ra == rb && EQ_RULE.eq(ta, tb) && !EQ_RULE.eq(na, nb)).then_some((na, nb))
}

fn threshold_detail(
    a: &Literal,
    b: &Literal,
    a_show: &Literal,
    b_show: &Literal,
) -> Option<Detail> {
    let (na, nb) = threshold_pair(a, b)?;
    let (
        Term::Number {
            value: va,
            unit: ua,
            ..
        },
        Term::Number {
            value: vb,
            unit: ub,
            ..
        },
    ) = (na, nb)
    else {
        return None;
    };
    Some(Detail::Threshold {
        old: print_literal(a_show),
        new: print_literal(b_show),
        old_value: *va,
        new_value: *vb,
        old_unit: ua.map(|u| u.symbol().to_string()),
        new_unit: ub.map(|u| u.symbol().to_string()),
        old_quantity: print_quantity(*va, *ua),
        new_quantity: print_quantity(*vb, *ub),
    })
}
