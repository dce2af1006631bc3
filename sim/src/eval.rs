//! The batch evaluation: which planner runs on which scenarios in which
//! modes (as in the paper, each planner on its own families), the job list,
//! parallel execution over all cores with a progress bar, and shards.
//!
//! Results are independent of the thread count and of the order jobs
//! finish in: each job's result goes to its own slot, and every seed is
//! derived from the job's identity, not from a shared generator.

use std::io::Write;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use crate::closed_loop::{run, RunOptions};
use crate::frame::Frame;
use crate::planners::{Planner, PlannerKind};
use crate::results::{Mode, RunResult, TimeStep};
use crate::world::{Family, Scenario, WARMUP};

/// Makes a planner of a kind from a seed.
pub type PlannerFactory = dyn Fn(PlannerKind, u64) -> Box<dyn Planner> + Sync;

/// The modes each planner is evaluated in: every configuration that applies
/// to its sketch format (a path has no timestamps: no tracking, no
/// stay-ahead), plus Sketch only.
pub fn modes_for(kind: PlannerKind) -> Vec<Mode> {
    match kind {
        PlannerKind::AStar => vec![
            Mode::SketchOnly,
            Mode::Baseline,
            Mode::Map,
            Mode::StayBehind,
        ],
        _ => Mode::ALL.to_vec(),
    }
}

/// Whether a planner runs on a scenario: the trajectory planners on the
/// lane follow / ACC / cut-in families, A* on the goal-directed ones;
/// CommonRoad scenarios go to every planner (A* only when a goal is given).
pub fn applies(kind: PlannerKind, entry: &Entry) -> bool {
    match (kind, entry.family) {
        (PlannerKind::AStar, Family::CommonRoad) => entry.has_goal,
        (_, Family::CommonRoad) => true,
        (PlannerKind::AStar, f) => crate::scenarios::GOAL_FAMILIES.contains(&f),
        (_, f) => crate::scenarios::STRUCTURED_FAMILIES.contains(&f),
    }
}

/// Where a scenario comes from: generated on demand from its family and
/// seed (so that a large suite never sits in memory), or already loaded
/// (a CommonRoad file).
#[derive(Clone, Debug)]
pub enum Source {
    /// `scenarios::generate(family, seed)`.
    Generated(Family, u64),
    /// A scenario read from a file.
    Loaded(Box<Scenario>),
}

/// A scenario of the evaluation: what the job list needs to know of it,
/// and how to make it.
#[derive(Clone, Debug)]
pub struct Entry {
    /// Scenario name.
    pub name: String,
    /// Family.
    pub family: Family,
    /// Whether it has a goal (A* needs one).
    pub has_goal: bool,
    /// Whether it has actors (plots are made of scenes with actors).
    pub has_actors: bool,
    /// How many actors it has (the heavier scenarios are started first).
    pub actor_count: usize,
    /// How to make it.
    pub source: Source,
    /// A shorter scenario length [s] than its own (quick runs), if any.
    pub duration: Option<f64>,
    /// The file's declared and used time step (scenarios read from files).
    pub time_step: Option<TimeStep>,
}

impl Entry {
    /// An entry for a loaded scenario.
    pub fn loaded(s: Scenario) -> Entry {
        Entry {
            name: s.name.clone(),
            family: s.family,
            has_goal: s.goal.is_some(),
            has_actors: !s.actors.is_empty(),
            actor_count: s.actors.len(),
            source: Source::Loaded(Box::new(s)),
            duration: None,
            time_step: None,
        }
    }

    /// An entry for a scenario read from a file, with the file's time step.
    pub fn from_file(l: crate::commonroad::Loaded) -> Entry {
        let time_step = Some(TimeStep {
            declared: l.info.declared_dt,
            used: l.info.used_dt,
        });
        Entry {
            time_step,
            ..Entry::loaded(l.scenario)
        }
    }

    /// An entry for a generated scenario (generated once here to learn its facts).
    pub fn generated(family: Family, seed: u64) -> Entry {
        let s = crate::scenarios::generate(family, seed);
        Entry {
            name: s.name.clone(),
            family,
            has_goal: s.goal.is_some(),
            has_actors: !s.actors.is_empty(),
            actor_count: s.actors.len(),
            source: Source::Generated(family, seed),
            duration: None,
            time_step: None,
        }
    }

    /// The scenario itself (with `duration` applied).
    pub fn scenario(&self) -> std::borrow::Cow<'_, Scenario> {
        use std::borrow::Cow;
        let mut s = match &self.source {
            Source::Generated(f, seed) => Cow::Owned(crate::scenarios::generate(*f, *seed)),
            Source::Loaded(s) => Cow::Borrowed(s.as_ref()),
        };
        if let Some(d) = self.duration {
            s.to_mut().duration = d;
        }
        s
    }
}

/// One closed-loop run to do.
#[derive(Clone, Debug, PartialEq)]
pub struct Job {
    /// Index into the scenario list.
    pub scenario: usize,
    /// Planner.
    pub planner: PlannerKind,
    /// Mode.
    pub mode: Mode,
    /// Scenario times at which to keep frames for plots (usually empty).
    pub frame_times: Vec<f64>,
}

/// Families in the order they are preferred for plots.
const PLOT_PREFERENCE: [Family; 10] = [
    Family::CutIn,
    Family::Overtakers,
    Family::DenseHighway,
    Family::AccBrake,
    Family::StopAndGo,
    Family::AccCruise,
    Family::Lot,
    Family::YieldOvertake,
    Family::ParkedCar,
    Family::NarrowGap,
];

/// All jobs: every applicable planner x mode on every scenario, in a fixed
/// order. Frames are kept for one scenario with actors per planner (the
/// first of the most telling family, `PLOT_PREFERENCE`), in Sketch only and
/// in its most complete configuration, 5 s after the warm-up.
pub fn jobs(scenarios: &[Entry], planners: &[PlannerKind]) -> Vec<Job> {
    let mut out = Vec::new();
    for &kind in planners {
        // The most telling family first (an interaction in the ego's lane).
        let rank = |f: Family| {
            PLOT_PREFERENCE
                .iter()
                .position(|&p| p == f)
                .unwrap_or(usize::MAX)
        };
        let plotted = scenarios
            .iter()
            .enumerate()
            .filter(|(_, s)| applies(kind, s) && s.has_actors)
            .min_by_key(|(i, s)| (rank(s.family), *i))
            .map(|(i, _)| i);
        let full = *modes_for(kind).last().unwrap_or(&Mode::SketchOnly);
        let full = if full == Mode::StayAheadNoTracking {
            Mode::StayAhead
        } else {
            full
        };
        for (i, s) in scenarios.iter().enumerate() {
            if !applies(kind, s) {
                continue;
            }
            for mode in modes_for(kind) {
                let plot = plotted == Some(i) && (mode == Mode::SketchOnly || mode == full);
                out.push(Job {
                    scenario: i,
                    planner: kind,
                    mode,
                    frame_times: if plot { vec![WARMUP + 5.0] } else { Vec::new() },
                });
            }
        }
    }
    out
}

/// The planner seed of a run: a hash (FNV-1a) of the scenario name and the
/// planner, so that every mode of a scenario sees the same planner.
pub fn planner_seed(scenario: &str, kind: PlannerKind) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in scenario.bytes().chain(kind.name().bytes()) {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// Environment variable giving the shard count to a Kubernetes Indexed Job
/// (whose pods know only their `JOB_COMPLETION_INDEX`); it also overrides
/// `SLURM_ARRAY_TASK_COUNT`.
pub const SHARDS_VAR: &str = "L2C_SHARDS";

/// The shard `(index, count)` a batch engine assigns through the environment
/// (`var` reads one variable), for a run given no `--shard`:
///
/// * a Kubernetes Indexed Job: `JOB_COMPLETION_INDEX`, with the count in
///   [`SHARDS_VAR`] (the Job's `completions`; the manifest sets it);
/// * a Slurm job array: `SLURM_ARRAY_TASK_ID` minus `SLURM_ARRAY_TASK_MIN`
///   (0 when unset), with the count in [`SHARDS_VAR`] or else
///   `SLURM_ARRAY_TASK_COUNT` (a contiguous array, `--array=0-7`: a stepped
///   one's ids would leave shards out, and is refused);
/// * neither: `None` (the whole run).
///
/// Returns `Err` naming the variable when one is set but unusable.
pub fn shard_from_env(
    var: impl Fn(&str) -> Option<String>,
) -> Result<Option<(usize, usize, &'static str)>, String> {
    let number = |name: &str| -> Result<Option<usize>, String> {
        match var(name) {
            None => Ok(None),
            Some(v) => v
                .trim()
                .parse()
                .map(Some)
                .map_err(|_| format!("{name}={v:?}: not a non-negative integer")),
        }
    };
    let (index, count, source) = if let Some(i) = number("JOB_COMPLETION_INDEX")? {
        let n = number(SHARDS_VAR)?.ok_or(format!(
            "JOB_COMPLETION_INDEX is set but {SHARDS_VAR} (the Job's completions) is not"
        ))?;
        (i, n, "JOB_COMPLETION_INDEX")
    } else if let Some(id) = number("SLURM_ARRAY_TASK_ID")? {
        let min = number("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
        let n = match number(SHARDS_VAR)? {
            Some(n) => n,
            None => number("SLURM_ARRAY_TASK_COUNT")?.ok_or(format!(
                "SLURM_ARRAY_TASK_ID is set but neither {SHARDS_VAR} nor SLURM_ARRAY_TASK_COUNT"
            ))?,
        };
        if let (Some(max), Some(step)) = (
            number("SLURM_ARRAY_TASK_MAX")?,
            number("SLURM_ARRAY_TASK_STEP")?,
        ) {
            if step != 1 || max + 1 != min + n {
                return Err(format!(
                    "the Slurm array {min}-{max}:{step} is not the contiguous {min}-{} of {n} shards",
                    min + n - 1
                ));
            }
        }
        let i = id
            .checked_sub(min)
            .ok_or("SLURM_ARRAY_TASK_ID below SLURM_ARRAY_TASK_MIN")?;
        (i, n, "SLURM_ARRAY_TASK_ID")
    } else {
        return Ok(None);
    };
    if count == 0 || index >= count {
        return Err(format!(
            "{source}: shard {index} of {count} (needs 0 <= index < count)"
        ));
    }
    Ok(Some((index, count, source)))
}

/// Keeps the jobs of shard `index` of `count` (every count-th job).
pub fn shard(jobs: Vec<Job>, index: usize, count: usize) -> Vec<Job> {
    jobs.into_iter()
        .enumerate()
        .filter(|(i, _)| count == 0 || i % count == index)
        .map(|(_, j)| j)
        .collect()
}

/// Results of a batch.
pub struct Batch {
    /// One result per job, in job order.
    pub runs: Vec<RunResult>,
    /// Frames of the jobs that asked for them, in job order.
    pub frames: Vec<Frame>,
}

/// A finished job's result and frames.
type JobOutput = (RunResult, Vec<Frame>);

/// Runs `jobs` on `threads` worker threads (>= 1): each worker takes the
/// next scenario that has jobs, makes it once and runs all its jobs; draws
/// a progress bar on stderr when `progress`. `prediction_noise` [m/s] is
/// `RunOptions::prediction_noise` (0: exact futures), seeded per run.
pub fn run_jobs(
    scenarios: &[Entry],
    jobs: &[Job],
    make_planner: &PlannerFactory,
    prediction_noise: f64,
    threads: usize,
    progress: bool,
) -> Batch {
    // Job indices per scenario, in job order.
    let mut groups: Vec<Vec<usize>> = vec![Vec::new(); scenarios.len()];
    for (i, j) in jobs.iter().enumerate() {
        if let Some(g) = groups.get_mut(j.scenario) {
            g.push(i);
        }
    }
    groups.retain(|g| !g.is_empty());
    // The heaviest groups first (runs x actors, the cost of a cycle grows with
    // the obstacles), so that no long group is left to run alone at the end.
    // Results do not depend on the order: each job has its own slot.
    groups.sort_by_key(|g| {
        let actors = g
            .first()
            .and_then(|&i| scenarios.get(jobs[i].scenario))
            .map_or(0, |e| e.actor_count.min(64));
        std::cmp::Reverse(g.len() * (actors + 4))
    });
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let slots: Vec<Mutex<Option<JobOutput>>> = jobs.iter().map(|_| Mutex::new(None)).collect();
    let start = Instant::now();
    let bar = Mutex::new(());
    std::thread::scope(|scope| {
        for _ in 0..threads.max(1) {
            scope.spawn(|| loop {
                let g = next.fetch_add(1, Ordering::Relaxed);
                let Some(group) = groups.get(g) else {
                    break;
                };
                let Some(entry) = group.first().and_then(|&i| scenarios.get(jobs[i].scenario))
                else {
                    continue;
                };
                let scenario = entry.scenario();
                for &i in group {
                    let job = &jobs[i];
                    let seed = planner_seed(&scenario.name, job.planner);
                    let mut planner = make_planner(job.planner, seed);
                    let options = RunOptions {
                        frame_times: job.frame_times.clone(),
                        prediction_noise,
                        noise_seed: seed ^ 0x005e_ed0f_ca11,
                        ..RunOptions::default()
                    };
                    let mut out = run(&scenario, job.planner, planner.as_mut(), job.mode, &options);
                    out.result.time_step = entry.time_step;
                    if let Ok(mut slot) = slots[i].lock() {
                        *slot = Some((out.result, out.frames));
                    }
                    let finished = done.fetch_add(1, Ordering::Relaxed) + 1;
                    if progress {
                        if let Ok(_guard) = bar.lock() {
                            draw_progress(finished, jobs.len(), start.elapsed().as_secs_f64());
                        }
                    }
                }
            });
        }
    });
    if progress {
        eprintln!();
    }
    let mut runs = Vec::with_capacity(jobs.len());
    let mut frames = Vec::new();
    for slot in slots {
        if let Some((r, f)) = slot.into_inner().ok().flatten() {
            runs.push(r);
            frames.extend(f);
        }
    }
    Batch { runs, frames }
}

/// One progress line: bar, count, elapsed and estimated remaining time.
/// Redrawn in place on a terminal; elsewhere (CI logs) one line per tenth.
fn draw_progress(done: usize, total: usize, elapsed: f64) {
    use std::io::IsTerminal;
    let width = 40;
    let filled = (done * width)
        .checked_div(total)
        .unwrap_or(width)
        .min(width);
    let eta = if done == 0 {
        0.0
    } else {
        elapsed * (total - done) as f64 / done as f64
    };
    let mut err = std::io::stderr();
    let line = format!(
        "[{}{}] {done}/{total} runs  {:.0} s elapsed, ~{:.0} s left ",
        "#".repeat(filled),
        ".".repeat(width - filled),
        elapsed,
        eta
    );
    if err.is_terminal() {
        let _ = write!(err, "\r{line}");
    } else {
        let tenth = |n: usize| (n * 10).checked_div(total).unwrap_or(10);
        if done == total || tenth(done) != tenth(done - 1) {
            let _ = writeln!(err, "{line}");
        }
    }
    let _ = err.flush();
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env<'a>(pairs: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |k| {
            pairs
                .iter()
                .find(|(n, _)| *n == k)
                .map(|(_, v)| v.to_string())
        }
    }

    #[test]
    fn shard_from_the_batch_engines_variables() {
        assert_eq!(shard_from_env(env(&[])), Ok(None));
        assert_eq!(
            shard_from_env(env(&[("JOB_COMPLETION_INDEX", "2"), ("L2C_SHARDS", "3")])),
            Ok(Some((2, 3, "JOB_COMPLETION_INDEX")))
        );
        assert!(shard_from_env(env(&[("JOB_COMPLETION_INDEX", "2")])).is_err());
        assert!(
            shard_from_env(env(&[("JOB_COMPLETION_INDEX", "3"), ("L2C_SHARDS", "3")])).is_err()
        );
        assert_eq!(
            shard_from_env(env(&[
                ("SLURM_ARRAY_TASK_ID", "5"),
                ("SLURM_ARRAY_TASK_MIN", "4"),
                ("SLURM_ARRAY_TASK_MAX", "7"),
                ("SLURM_ARRAY_TASK_STEP", "1"),
                ("SLURM_ARRAY_TASK_COUNT", "4"),
            ])),
            Ok(Some((1, 4, "SLURM_ARRAY_TASK_ID")))
        );
        // A stepped array would leave shards out.
        assert!(shard_from_env(env(&[
            ("SLURM_ARRAY_TASK_ID", "2"),
            ("SLURM_ARRAY_TASK_MIN", "0"),
            ("SLURM_ARRAY_TASK_MAX", "6"),
            ("SLURM_ARRAY_TASK_STEP", "2"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ]))
        .is_err());
        assert!(shard_from_env(env(&[("SLURM_ARRAY_TASK_ID", "x"), ("L2C_SHARDS", "2")])).is_err());
    }
    use crate::scenarios::generate;

    #[test]
    fn every_planner_gets_its_own_families_and_modes() {
        let scenarios = vec![
            Entry::generated(Family::AccBrake, 1),
            Entry::loaded(generate(Family::Lot, 2)),
        ];
        let all = jobs(&scenarios, &[PlannerKind::Idm, PlannerKind::AStar]);
        // IDM: 7 modes on the ACC scenario only; A*: 4 modes on the lot only.
        assert_eq!(all.len(), 11);
        assert!(all
            .iter()
            .all(|j| (j.planner == PlannerKind::Idm) == (j.scenario == 0)));
        // Frames: Sketch only and the most complete mode of each planner.
        let plotted: Vec<(PlannerKind, Mode)> = all
            .iter()
            .filter(|j| !j.frame_times.is_empty())
            .map(|j| (j.planner, j.mode))
            .collect();
        assert_eq!(
            plotted,
            vec![
                (PlannerKind::Idm, Mode::SketchOnly),
                (PlannerKind::Idm, Mode::StayAhead),
                (PlannerKind::AStar, Mode::SketchOnly),
                (PlannerKind::AStar, Mode::StayBehind)
            ]
        );
        // Shards partition the jobs.
        let a = shard(all.clone(), 0, 3);
        let b = shard(all.clone(), 1, 3);
        let c = shard(all.clone(), 2, 3);
        assert_eq!(a.len() + b.len() + c.len(), all.len());
        for (i, j) in all.iter().enumerate() {
            assert_eq!(&[&a, &b, &c][i % 3][i / 3], j);
        }
    }
}
