//! Concept learning (Sec. V): a concept's rules learned from labelled snapshots.
//!
//! A labelled snapshot is a high-level record whose `label` names the concept's value in that
//! state, e.g. `{"t": 0.1, "state": {...}, "label": "obstacle"}` (a user labelling states, or
//! a demonstrator labelling them from ground truth: `trp record --demo wander --label
//! front_zone`). It may keep the record's `action` too, so a file of labelled snapshots is
//! also a high-level trace. The learner is the ordered ILP learner
//! ([`crate::ilp`]) with the concept's values as classes, so
//! `learn front_zone { head front_zone(+State) -> #Zone; body closest_obst(...); compare Meters; }`
//! gives e.g. `obstacle :- closest_obst(S, _, D, _), D <= 0.49 m.` then the default value.

use crate::ilp::{emit, Example, Problem, Target};
use crate::trace::{FieldError, JsonlReader, JsonlRecord, TraceError};
use serde::{Deserialize, Serialize};
use std::io::BufRead;
use std::path::Path;
use trp_compiler::ir::Program;
use trp_runtime::{Action, State};

/// One labelled snapshot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LabelledRecord {
    #[serde(default)]
    pub t: Option<f64>,
    pub state: State,
    /// The action taken in this state, when the snapshot comes from a demonstration.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub action: Option<Action>,
    /// The concept's value in this state (an enum value's name).
    pub label: String,
}

impl JsonlRecord for LabelledRecord {
    fn parse_line(line: &str) -> Result<Self, FieldError> {
        let mut de = serde_json::Deserializer::from_str(line);
        let r: LabelledRecord = serde_path_to_error::deserialize(&mut de).map_err(|e| {
            let path = e.path().to_string();
            FieldError {
                field: (path != ".").then_some(path),
                message: e.into_inner().to_string(),
            }
        })?;
        if r.t.is_some_and(|t| !t.is_finite()) {
            return Err(FieldError::new("t", "expected a finite number"));
        }
        crate::trace::check_state(&r.state, "state.")?;
        Ok(r)
    }

    fn other_kind(line: &str) -> Option<String> {
        let v: serde_json::Value = serde_json::from_str(line).ok()?;
        let o = v.as_object()?;
        if o.contains_key("state") && o.contains_key("action") && !o.contains_key("label") {
            Some(
                "this is a high-level trace (records with `action`); a concept learns from \
                 labelled snapshots, records with `state` and `label`"
                    .into(),
            )
        } else if o.contains_key("scan") {
            Some(
                "this is a raw trace; a concept learns from labelled snapshots, records with \
                 `state` and `label`"
                    .into(),
            )
        } else {
            None
        }
    }
}

/// Open labelled snapshots (plain or gzip) for reading.
pub fn read_labelled(
    path: &Path,
) -> Result<JsonlReader<Box<dyn BufRead + Send>, LabelledRecord>, TraceError> {
    let name = path.display().to_string();
    let input = crate::input::open(path, None).map_err(|e| TraceError::Io {
        file: name.clone(),
        message: crate::input::describe_read_error(&e),
    })?;
    Ok(JsonlReader::new(input, name))
}

/// The class index of `label` among the target's values, or a message naming the values.
pub fn class_of(target: &Target, program: &Program, label: &str) -> Result<u32, String> {
    target
        .classes
        .iter()
        .position(|c| emit::value_name(program, c) == label)
        .map(|i| i as u32)
        .ok_or_else(|| {
            let names: Vec<String> = target
                .classes
                .iter()
                .map(|c| format!("`{}`", emit::value_name(program, c)))
                .collect();
            format!(
                "label `{label}` is not a value of `{}` ({})",
                target.name,
                names.join(", ")
            )
        })
}

/// Add a labelled snapshot to a concept problem.
pub fn add(problem: &mut Problem, record: LabelledRecord) -> Result<(), String> {
    let class = class_of(&problem.target, &problem.program, &record.label)?;
    problem.examples.push(Example {
        state: record.state,
        class,
    });
    Ok(())
}
