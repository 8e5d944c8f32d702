//! How often a controller's decisions agree with recorded actions: a confusion table,
//! recorded action by decided action, and its summary. Pure (no I/O), so that `trp tick`,
//! `trp eval` and `trp diff` count and report agreement the same way.
//!
//! ```
//! use trp_runtime::agreement::Agreement;
//! use trp_runtime::Action;
//!
//! let mut a = Agreement::default();
//! a.count(Action::GoFwd, Action::GoFwd);
//! a.count(Action::GoFwd, Action::TurnLeft);
//! a.count(Action::TurnLeft, Action::TurnLeft);
//! assert_eq!((a.agreed(), a.compared()), (2, 3));
//! assert_eq!(a.get(Action::GoFwd, Action::TurnLeft), 1);
//! assert_eq!(
//!     a.summary().unwrap(),
//!     "agreement: 2/3 (66.7%) decisions match the recorded actions\n  \
//!      recorded go_fwd           2:  50.0% agree (decided instead: turn_left 1)\n  \
//!      recorded turn_left        1: 100.0% agree"
//! );
//! ```

use crate::state::Action;
use alloc::format;
use alloc::string::String;
use alloc::vec::Vec;

const N: usize = Action::ALL.len();

/// The position of `a` in [`Action::ALL`].
fn index(a: Action) -> usize {
    match a {
        Action::GoFwd => 0,
        Action::GoBackward => 1,
        Action::TurnLeft => 2,
        Action::TurnRight => 3,
        Action::Stop => 4,
        Action::Nil => 5,
    }
}

/// Decisions counted against recorded actions: `table[recorded][decided]`, indexed in the
/// order of [`Action::ALL`].
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Agreement {
    table: [[u64; N]; N],
}

/// One recorded action's row of the table.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Row {
    pub recorded: Action,
    /// Decisions compared with this recorded action.
    pub total: u64,
    /// Of these, the decisions that were this action.
    pub agreed: u64,
    /// The other actions decided, each with its count, in the order of [`Action::ALL`].
    pub instead: Vec<(Action, u64)>,
}

impl Agreement {
    /// Counts one decision against the action recorded for the same state.
    pub fn count(&mut self, recorded: Action, decided: Action) {
        self.table[index(recorded)][index(decided)] += 1;
    }

    /// Adds another table's counts (episodes of one evaluation, say).
    pub fn merge(&mut self, other: &Agreement) {
        for (row, other_row) in self.table.iter_mut().zip(&other.table) {
            for (cell, n) in row.iter_mut().zip(other_row) {
                *cell += n;
            }
        }
    }

    /// How often `decided` was decided where `recorded` was recorded.
    pub fn get(&self, recorded: Action, decided: Action) -> u64 {
        self.table[index(recorded)][index(decided)]
    }

    /// Decisions compared.
    pub fn compared(&self) -> u64 {
        self.table.iter().flatten().sum()
    }

    /// Decisions equal to the recorded action.
    pub fn agreed(&self) -> u64 {
        (0..N).map(|i| self.table[i][i]).sum()
    }

    /// The fraction of decisions that agree, `None` when nothing was compared.
    pub fn rate(&self) -> Option<f64> {
        let compared = self.compared();
        (compared > 0).then(|| self.agreed() as f64 / compared as f64)
    }

    /// The rows of the recorded actions that occur, in the order of [`Action::ALL`].
    pub fn rows(&self) -> Vec<Row> {
        Action::ALL
            .iter()
            .zip(&self.table)
            .enumerate()
            .filter_map(|(i, (&recorded, row))| {
                let total: u64 = row.iter().sum();
                (total > 0).then(|| Row {
                    recorded,
                    total,
                    agreed: row[i],
                    instead: Action::ALL
                        .iter()
                        .zip(row)
                        .enumerate()
                        .filter(|&(j, (_, &n))| j != i && n > 0)
                        .map(|(_, (&a, &n))| (a, n))
                        .collect(),
                })
            })
            .collect()
    }

    /// The overall agreement, then one line per recorded action with what was decided
    /// instead; `None` when nothing was compared.
    pub fn summary(&self) -> Option<String> {
        let compared = self.compared();
        if compared == 0 {
            return None;
        }
        let agreed = self.agreed();
        let percent = |n: u64, of: u64| 100.0 * n as f64 / of as f64;
        let mut out = format!(
            "agreement: {agreed}/{compared} ({:.1}%) decisions match the recorded actions",
            percent(agreed, compared)
        );
        for row in self.rows() {
            let instead: Vec<String> = row
                .instead
                .iter()
                .map(|(a, n)| format!("{a} {n}"))
                .collect();
            out.push_str(&format!(
                "\n  recorded {:<11} {:>6}: {:5.1}% agree{}",
                row.recorded.name(),
                row.total,
                percent(row.agreed, row.total),
                if instead.is_empty() {
                    String::new()
                } else {
                    format!(" (decided instead: {})", instead.join(", "))
                }
            ));
        }
        Some(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn index_follows_all() {
        for (i, a) in Action::ALL.into_iter().enumerate() {
            assert_eq!(index(a), i);
        }
    }

    #[test]
    fn an_empty_table_has_no_rate_and_no_summary() {
        let a = Agreement::default();
        assert_eq!(a.rate(), None);
        assert_eq!(a.summary(), None);
        assert!(a.rows().is_empty());
    }

    #[test]
    fn rows_count_each_recorded_action_and_what_was_decided_instead() {
        let mut a = Agreement::default();
        for (r, d) in [
            (Action::Stop, Action::Stop),
            (Action::Stop, Action::GoFwd),
            (Action::Stop, Action::Nil),
            (Action::Stop, Action::GoFwd),
            (Action::Nil, Action::Nil),
        ] {
            a.count(r, d);
        }
        assert_eq!(a.rate(), Some(0.4));
        assert_eq!(
            a.rows(),
            vec![
                Row {
                    recorded: Action::Stop,
                    total: 4,
                    agreed: 1,
                    instead: vec![(Action::GoFwd, 2), (Action::Nil, 1)],
                },
                Row {
                    recorded: Action::Nil,
                    total: 1,
                    agreed: 1,
                    instead: vec![],
                },
            ]
        );
        let mut b = a.clone();
        b.merge(&a);
        assert_eq!(b.compared(), 10);
        assert_eq!(b.get(Action::Stop, Action::GoFwd), 4);
        assert_eq!(b.rate(), a.rate());
    }
}
