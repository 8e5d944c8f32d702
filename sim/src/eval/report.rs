//! An experiment's results: one [`RunRecord`] per run, the per-task and per-world rows with
//! Wilson 95% intervals, the JSON document `trp eval` writes (its schema is
//! `book/src/reference/eval.schema.json`), the Markdown table, and the merge of shards.
//!
//! A report is a pure function of its experiment and its runs ([`Report::new`]), and a merge
//! of shards rebuilds it from the union of their runs, so four merged shards serialise to
//! exactly the bytes of one whole run.

use crate::episode::Outcome;
use crate::guide::Guidance;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use trp_runtime::{Point, Pose};

/// What was run: the same in every shard of one experiment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Experiment {
    pub task: String,
    /// `trp NAME (FILE)` or `demo SKILL`.
    pub driver: String,
    pub seed: u64,
    /// Runs in the whole experiment (all shards).
    pub runs: u64,
    /// The worlds' names, in the order runs are dealt to them (run `i` to world `i % n`).
    pub worlds: Vec<String>,
    /// The episode length, ticks.
    pub ticks: u64,
    /// goto's route guidance ([`crate::guide`]); absent when the robot is told the goal.
    #[serde(default, skip_serializing_if = "Guidance::is_none")]
    pub guidance: Guidance,
    /// `K/N` in a shard's report; absent in a whole (or merged) one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<String>,
}

/// One run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunRecord {
    pub index: u64,
    /// The run's own seed (from the experiment's seed and the index).
    pub seed: u64,
    pub world: String,
    pub start: Pose,
    pub goal: Option<Point>,
    pub outcome: Outcome,
    pub success: bool,
    pub ticks: u64,
    pub interventions: u32,
    pub collisions: u64,
    /// Metres driven.
    pub distance: f64,
}

/// Successes out of runs, with the Wilson interval.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldRow {
    pub world: String,
    pub runs: u64,
    pub success: u64,
    pub rate: f64,
    pub ci95: [f64; 2],
}

/// One task's row.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskRow {
    pub task: String,
    pub driver: String,
    pub runs: u64,
    pub success: u64,
    pub rate: f64,
    /// Interventions over all runs.
    pub interventions: u64,
    /// Runs that ended in a collision.
    pub collisions: u64,
    pub ci95: [f64; 2],
    /// How the runs ended: outcome name to count.
    pub outcomes: BTreeMap<String, u64>,
    pub worlds: Vec<WorldRow>,
}

/// The whole JSON document.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Report {
    pub experiment: Experiment,
    pub tasks: Vec<TaskRow>,
    pub runs: Vec<RunRecord>,
}

/// Rounded to four decimals (rates and bounds), so the JSON is short and exact to read.
fn r4(v: f64) -> f64 {
    (v * 10_000.0).round() / 10_000.0
}

/// The Wilson score interval for `k` successes in `n` trials at 95% (z = 1.959964), as
/// `[lo, hi]`; `[0, 1]` when there are no trials.
pub fn wilson(k: u64, n: u64) -> [f64; 2] {
    if n == 0 {
        return [0.0, 1.0];
    }
    let z = 1.959_963_984_540_054_f64;
    let (n, p) = (n as f64, k as f64 / n as f64);
    let z2 = z * z;
    let denom = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denom;
    let half = z / denom * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    [r4((centre - half).max(0.0)), r4((centre + half).min(1.0))]
}

fn outcome_name(o: Outcome) -> String {
    serde_json::to_value(o)
        .ok()
        .and_then(|v| v.as_str().map(str::to_owned))
        .unwrap_or_default()
}

impl Report {
    /// The report of `runs` (sorted by index here) of `experiment`.
    pub fn new(experiment: Experiment, mut runs: Vec<RunRecord>) -> Report {
        runs.sort_by_key(|r| r.index);
        let n = runs.len() as u64;
        let success = runs.iter().filter(|r| r.success).count() as u64;
        let mut outcomes = BTreeMap::new();
        for r in &runs {
            *outcomes.entry(outcome_name(r.outcome)).or_insert(0) += 1;
        }
        let worlds = experiment
            .worlds
            .iter()
            .map(|w| {
                let mine: Vec<&RunRecord> = runs.iter().filter(|r| &r.world == w).collect();
                let (k, m) = (
                    mine.iter().filter(|r| r.success).count() as u64,
                    mine.len() as u64,
                );
                WorldRow {
                    world: w.clone(),
                    runs: m,
                    success: k,
                    rate: if m == 0 { 0.0 } else { r4(k as f64 / m as f64) },
                    ci95: wilson(k, m),
                }
            })
            .collect();
        let row = TaskRow {
            task: experiment.task.clone(),
            driver: experiment.driver.clone(),
            runs: n,
            success,
            rate: if n == 0 {
                0.0
            } else {
                r4(success as f64 / n as f64)
            },
            interventions: runs.iter().map(|r| u64::from(r.interventions)).sum(),
            collisions: runs.iter().filter(|r| r.collisions > 0).count() as u64,
            ci95: wilson(success, n),
            outcomes,
            worlds,
        };
        Report {
            experiment,
            tasks: vec![row],
            runs,
        }
    }

    /// The JSON document, pretty-printed, with a final newline.
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).unwrap_or_default();
        s.push('\n');
        s
    }

    /// The Markdown tables: the task row, then one row per world.
    pub fn markdown(&self) -> String {
        let mut out = String::new();
        out.push_str(
            "| task | driver | runs | success | rate | 95% CI | interventions | collisions |\n",
        );
        out.push_str("|---|---|---:|---:|---:|---|---:|---:|\n");
        for t in &self.tasks {
            out.push_str(&format!(
                "| {} | {} | {} | {} | {:.1}% | {:.1}–{:.1}% | {} | {} |\n",
                t.task,
                t.driver.replace('|', "\\|"),
                t.runs,
                t.success,
                100.0 * t.rate,
                100.0 * t.ci95[0],
                100.0 * t.ci95[1],
                t.interventions,
                t.collisions
            ));
        }
        out.push('\n');
        out.push_str("| world | runs | success | rate | 95% CI |\n|---|---:|---:|---:|---|\n");
        for t in &self.tasks {
            for w in &t.worlds {
                out.push_str(&format!(
                    "| {} | {} | {} | {:.1}% | {:.1}–{:.1}% |\n",
                    w.world,
                    w.runs,
                    w.success,
                    100.0 * w.rate,
                    100.0 * w.ci95[0],
                    100.0 * w.ci95[1]
                ));
            }
        }
        out.push('\n');
        for t in &self.tasks {
            let ends: Vec<String> = t.outcomes.iter().map(|(k, v)| format!("{k} {v}")).collect();
            out.push_str(&format!("Outcomes: {}.\n", ends.join(", ")));
        }
        out
    }

    /// Merge the reports of shards of one experiment into the report one whole run gives.
    /// `names` name the inputs in errors. The shards must be of the same experiment, cover
    /// every run exactly once, and not contradict their own rows.
    pub fn merge(parts: &[(String, Report)]) -> Result<Report, String> {
        let Some((first_name, first)) = parts.first() else {
            return Err("nothing to merge: give the JSON of each shard".into());
        };
        let whole = Experiment {
            shard: None,
            ..first.experiment.clone()
        };
        let mut runs: BTreeMap<u64, (RunRecord, &str)> = BTreeMap::new();
        for (name, part) in parts {
            let this = Experiment {
                shard: None,
                ..part.experiment.clone()
            };
            if this != whole {
                return Err(format!(
                    "{name}: not a shard of the same experiment as {first_name} (task, driver, seed, runs, worlds, ticks and guidance must agree)"
                ));
            }
            if *part != Report::new(part.experiment.clone(), part.runs.clone()) {
                return Err(format!(
                    "{name}: its `tasks` rows do not agree with its `runs` (edited by hand?)"
                ));
            }
            for r in &part.runs {
                if r.index >= whole.runs {
                    return Err(format!(
                        "{name}: run {} is beyond the experiment's {} runs",
                        r.index, whole.runs
                    ));
                }
                let dealt = &whole.worlds[(r.index % whole.worlds.len().max(1) as u64) as usize];
                if &r.world != dealt {
                    return Err(format!(
                        "{name}: run {} is in world `{}`, but the experiment deals it to `{dealt}`",
                        r.index, r.world
                    ));
                }
                if let Some((_, other)) = runs.insert(r.index, (r.clone(), name)) {
                    return Err(format!(
                        "{name}: run {} is also in {other} (the same shard given twice?)",
                        r.index
                    ));
                }
            }
        }
        let missing: Vec<u64> = (0..whole.runs).filter(|i| !runs.contains_key(i)).collect();
        if let Some(&m) = missing.first() {
            return Err(format!(
                "{} of {} runs are missing (first: run {m}): give every shard",
                missing.len(),
                whole.runs
            ));
        }
        Ok(Report::new(
            whole,
            runs.into_values().map(|(r, _)| r).collect(),
        ))
    }
}

/// Parse `K/N` (1 <= K <= N).
pub fn parse_shard(s: &str) -> Result<(u64, u64), String> {
    let (k, n) = s
        .split_once('/')
        .ok_or_else(|| format!("expected K/N (e.g. 2/4), got `{s}`"))?;
    let k: u64 = k
        .trim()
        .parse()
        .map_err(|_| format!("`{k}` in `{s}` is not a whole number"))?;
    let n: u64 = n
        .trim()
        .parse()
        .map_err(|_| format!("`{n}` in `{s}` is not a whole number"))?;
    if n == 0 || k == 0 || k > n {
        return Err(format!("shard `{s}`: need 1 <= K <= N"));
    }
    Ok((k, n))
}

/// The run indices of shard `k` of `n` (1-based): every `n`-th run from `k - 1`.
pub fn shard_indices(runs: u64, (k, n): (u64, u64)) -> impl Iterator<Item = u64> {
    (k - 1..runs).step_by(n as usize)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_published_values() {
        // 95% Wilson for 8/10: [0.4902, 0.9433]; 0/10: [0, 0.2775]; 10/10: [0.7225, 1].
        assert_eq!(wilson(8, 10), [0.4902, 0.9433]);
        assert_eq!(wilson(0, 10), [0.0, 0.2775]);
        assert_eq!(wilson(10, 10), [0.7225, 1.0]);
        assert_eq!(wilson(0, 0), [0.0, 1.0]);
    }

    fn record(index: u64, world: &str, success: bool) -> RunRecord {
        RunRecord {
            index,
            seed: index * 7,
            world: world.into(),
            start: Pose::default(),
            goal: None,
            outcome: if success {
                Outcome::Completed
            } else {
                Outcome::Collision
            },
            success,
            ticks: 10,
            interventions: u32::from(!success),
            collisions: u64::from(!success),
            distance: 1.0,
        }
    }

    fn experiment(runs: u64) -> Experiment {
        Experiment {
            task: "wander".into(),
            driver: "demo wander".into(),
            seed: 1,
            runs,
            worlds: vec!["a".into(), "b".into()],
            ticks: 10,
            guidance: Guidance::None,
            shard: None,
        }
    }

    #[test]
    fn shards_merge_to_the_whole_and_bad_merges_say_why() {
        let all: Vec<RunRecord> = (0..9)
            .map(|i| record(i, if i % 2 == 0 { "a" } else { "b" }, i % 3 != 0))
            .collect();
        let whole = Report::new(experiment(9), all.clone());
        let parts: Vec<(String, Report)> = (1..=4)
            .map(|k| {
                let idx: Vec<u64> = shard_indices(9, (k, 4)).collect();
                let runs = all
                    .iter()
                    .filter(|r| idx.contains(&r.index))
                    .cloned()
                    .collect();
                let e = Experiment {
                    shard: Some(format!("{k}/4")),
                    ..experiment(9)
                };
                (format!("s{k}.json"), Report::new(e, runs))
            })
            .collect();
        let merged = Report::merge(&parts).unwrap();
        assert_eq!(merged.to_json(), whole.to_json());
        let e = Report::merge(&parts[..3]).unwrap_err();
        assert!(e.contains("missing"), "{e}");
        let mut twice = parts.clone();
        twice.push(parts[0].clone());
        assert!(Report::merge(&twice).unwrap_err().contains("also in"));
        let mut other = parts.clone();
        other[1].1.experiment.seed = 2;
        assert!(Report::merge(&other)
            .unwrap_err()
            .contains("same experiment"));
        let mut edited = parts.clone();
        edited[2].1.tasks[0].success += 1;
        assert!(Report::merge(&edited).unwrap_err().contains("do not agree"));
    }

    #[test]
    fn shards_parse_and_cover_every_run_once() {
        assert_eq!(parse_shard("2/4"), Ok((2, 4)));
        for bad in ["0/4", "5/4", "1/0", "x/2", "3"] {
            assert!(parse_shard(bad).is_err(), "{bad}");
        }
        let mut seen: Vec<u64> = (1..=3).flat_map(|k| shard_indices(10, (k, 3))).collect();
        seen.sort_unstable();
        assert_eq!(seen, (0..10).collect::<Vec<_>>());
    }
}
