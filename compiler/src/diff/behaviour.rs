//! The behavioural half of `trp diff`: two compiled programs ticked on the same recorded
//! states. Counts the states where they choose different actions, a confusion table of old
//! action by new action ([`trp_runtime::agreement::Agreement`], the old program standing
//! where a recorded action usually does), which rules were responsible on each side, and the
//! first few states that differ. Pure: the caller reads the states.

use crate::interp::Interpreter;
use crate::ir::Program;
use serde::Serialize;
use std::collections::HashMap;
use trp_runtime::agreement::Agreement;
use trp_runtime::{Action, Controller, Decision, State};

/// One fired rule, by its TRP and 1-based index.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub struct Fired {
    pub trp: String,
    pub index: usize,
    pub line: u32,
    pub text: String,
}

/// The chains of rules that decided, old and new, and on how many differing states.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Responsible {
    pub old: Vec<Fired>,
    pub new: Vec<Fired>,
    pub old_action: Action,
    pub new_action: Action,
    pub states: u64,
}

/// One state where the programs differ.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Example {
    /// 0-based index of the state in the input (all files in order).
    pub index: u64,
    /// Where it came from: the caller's label (file and line).
    pub source: String,
    /// The record's time, seconds.
    pub t: f64,
    pub old_action: Action,
    pub new_action: Action,
    pub old: Vec<Fired>,
    pub new: Vec<Fired>,
    #[serde(skip)]
    pub state: State,
}

/// One cell of the old-by-new table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Cell {
    pub old: Action,
    pub new: Action,
    pub states: u64,
}

/// What the comparison found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Behaviour {
    /// The TRP compared, by its old and its new name.
    pub old_trp: String,
    pub new_trp: String,
    pub states: u64,
    pub differ: u64,
    /// Every non-empty cell of the table, old action by new action, in [`Action::ALL`] order.
    pub table: Vec<Cell>,
    /// The responsible chains on differing states, most states first.
    pub responsible: Vec<Responsible>,
    pub examples: Vec<Example>,
    /// Ticks either interpreter abandoned (it then answers `stop`), and the first reason.
    pub old_faults: u64,
    pub new_faults: u64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first_fault: Option<String>,
    #[serde(skip)]
    pub agreement: Agreement,
}

/// The chains that fired, old and new, as (TRP, rule) pairs.
type Chains = (Vec<(u32, u32)>, Vec<(u32, u32)>);

/// Ticks two programs side by side; feed it states, then [`Comparison::finish`].
pub struct Comparison {
    old: Interpreter,
    new: Interpreter,
    od: Decision,
    nd: Decision,
    max_examples: usize,
    states: u64,
    agreement: Agreement,
    responsible: HashMap<Chains, (Action, Action, u64)>,
    examples: Vec<Example>,
    old_faults: u64,
    new_faults: u64,
    first_fault: Option<String>,
}

impl Comparison {
    /// Compare `old`'s TRP and `new`'s TRP (each ticked with the state for every parameter;
    /// see [`Interpreter::new`] for why that can fail), keeping up to `max_examples` states.
    pub fn new(old: Interpreter, new: Interpreter, max_examples: usize) -> Comparison {
        let (od, nd) = (old.new_decision(), new.new_decision());
        Comparison {
            old,
            new,
            od,
            nd,
            max_examples,
            states: 0,
            agreement: Agreement::default(),
            responsible: HashMap::new(),
            examples: Vec::new(),
            old_faults: 0,
            new_faults: 0,
            first_fault: None,
        }
    }

    /// Tick both on one state recorded at `t`; `source` says where it came from (asked for
    /// examples only).
    pub fn observe(&mut self, state: &State, t: f64, source: impl FnOnce() -> String) {
        let index = self.states;
        self.states += 1;
        self.old.tick_into(state, &mut self.od);
        self.new.tick_into(state, &mut self.nd);
        for (interp, faults, side) in [
            (&self.old, &mut self.old_faults, "old"),
            (&self.new, &mut self.new_faults, "new"),
        ] {
            if let Some(f) = interp.fault() {
                *faults += 1;
                self.first_fault
                    .get_or_insert_with(|| format!("{side} program, state {index}: {f}"));
            }
        }
        let (a, b) = (self.od.action, self.nd.action);
        self.agreement.count(a, b);
        if a == b {
            return;
        }
        let key = (
            self.od.chain.iter().map(|f| (f.trp, f.rule)).collect(),
            self.nd.chain.iter().map(|f| (f.trp, f.rule)).collect(),
        );
        self.responsible.entry(key).or_insert((a, b, 0)).2 += 1;
        if self.examples.len() < self.max_examples {
            let old = chain(self.old.program(), &self.od);
            let new = chain(self.new.program(), &self.nd);
            self.examples.push(Example {
                index,
                source: source(),
                t,
                old_action: a,
                new_action: b,
                old,
                new,
                state: state.clone(),
            });
        }
    }

    pub fn finish(self) -> Behaviour {
        let (op, np) = (self.old.program(), self.new.program());
        let name = |p: &Program, i: &Interpreter| {
            p.trp(i.top()).map(|t| t.name.clone()).unwrap_or_default()
        };
        let resolve = |p: &Program, c: &[(u32, u32)]| -> Vec<Fired> {
            c.iter()
                .filter_map(|&(trp, rule)| fired(p, trp_runtime::Firing { trp, rule }))
                .collect()
        };
        let mut responsible: Vec<Responsible> = self
            .responsible
            .iter()
            .map(|((o, n), &(oa, na, states))| Responsible {
                old: resolve(op, o),
                new: resolve(np, n),
                old_action: oa,
                new_action: na,
                states,
            })
            .collect();
        // Most states first; ties by the rules, so the order does not depend on hashing.
        responsible.sort_by(|x, y| {
            y.states
                .cmp(&x.states)
                .then_with(|| x.old.cmp(&y.old))
                .then_with(|| x.new.cmp(&y.new))
        });
        let mut table = Vec::new();
        for o in Action::ALL {
            for n in Action::ALL {
                let states = self.agreement.get(o, n);
                if states > 0 {
                    table.push(Cell {
                        old: o,
                        new: n,
                        states,
                    });
                }
            }
        }
        Behaviour {
            old_trp: name(op, &self.old),
            new_trp: name(np, &self.new),
            states: self.states,
            differ: self.agreement.compared() - self.agreement.agreed(),
            table,
            responsible,
            examples: self.examples,
            old_faults: self.old_faults,
            new_faults: self.new_faults,
            first_fault: self.first_fault,
            agreement: self.agreement,
        }
    }
}

fn fired(p: &Program, f: trp_runtime::Firing) -> Option<Fired> {
    let (trp, rule) = p.fired(f)?;
    Some(Fired {
        trp: trp.name.clone(),
        index: f.rule as usize + 1,
        line: rule.source.line,
        text: rule.source.text.clone(),
    })
}

fn chain(p: &Program, d: &Decision) -> Vec<Fired> {
    d.chain.iter().filter_map(|&f| fired(p, f)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;
    use trp_runtime::{Landmark, LandmarkKind, Pose};

    fn interp(src: &str) -> Interpreter {
        let c = crate::compile_source("t.trp", src);
        assert!(
            !c.has_errors(),
            "{}",
            c.render(false, crate::MessageFormat::Human)
        );
        let p = c.program.expect("program");
        let top = p.trp_by_name("wander").expect("wander");
        Interpreter::new(Arc::new(p), top).expect("interp")
    }

    fn state(dist: f64) -> State {
        State {
            robot: Pose::default(),
            rear: false,
            goal: None,
            landmarks: vec![Landmark {
                dist,
                angle: 0.0,
                attr: 1.0,
                kind: LandmarkKind::Wall,
            }],
        }
    }

    const PROGRAM: &str = "use nav::{State, closest_obst};\n\
        trp wander(S: State) -> Action {\n\
            turn_left :- closest_obst(S, _, D, _), D <= LIMIT m.\n\
            go_fwd.\n\
        }\n";

    #[test]
    fn counts_the_states_between_two_thresholds() {
        let old = interp(&PROGRAM.replace("LIMIT", "0.5"));
        let new = interp(&PROGRAM.replace("LIMIT", "0.8"));
        let mut c = Comparison::new(old, new, 2);
        for d in [0.3, 0.6, 0.7, 0.9, 2.0] {
            c.observe(&state(d), 0.0, || format!("d={d}"));
        }
        let b = c.finish();
        assert_eq!((b.states, b.differ), (5, 2));
        assert_eq!(
            b.table,
            vec![
                Cell {
                    old: Action::GoFwd,
                    new: Action::GoFwd,
                    states: 2
                },
                Cell {
                    old: Action::GoFwd,
                    new: Action::TurnLeft,
                    states: 2
                },
                Cell {
                    old: Action::TurnLeft,
                    new: Action::TurnLeft,
                    states: 1
                },
            ]
        );
        assert_eq!(b.responsible.len(), 1);
        assert_eq!(b.responsible[0].old[0].index, 2);
        assert_eq!(b.responsible[0].new[0].index, 1);
        assert_eq!(b.responsible[0].states, 2);
        let sources: Vec<&str> = b.examples.iter().map(|e| e.source.as_str()).collect();
        assert_eq!(sources, ["d=0.6", "d=0.7"]);
    }
}
