//! `lab2car-sim`: the closed-loop evaluation (the README's main job).
//!
//! ```text
//! lab2car-sim [run] [--scenarios N] [--seed S] [--out DIR] [--threads T]
//!                   [--duration SECONDS] [--shard I/N] [--commonroad DIR]
//!                   [--prediction-noise M_PER_S] [--families F,G,...]
//! lab2car-sim merge --out DIR SHARD_RUNS.csv...
//! lab2car-sim record --family F --seed S --planner P --mode M --time T --out FILE
//! lab2car-sim replay FILE
//! ```
//!
//! Without `--shard`, a run inside a Slurm job array or a Kubernetes
//! Indexed Job takes its shard from the engine's variables
//! (`eval::shard_from_env`; the batch script and manifest are in deploy/).

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use lab2car_sim::closed_loop::{run, RunOptions};
use lab2car_sim::commonroad::{read_dir, read_file, DirRead, ReadOptions, Skipped};
use lab2car_sim::eval::{jobs, planner_seed, run_jobs, shard, shard_from_env, Entry};
use lab2car_sim::planners::{make, PlannerKind};
use lab2car_sim::record::{parse_record, replay, write_record};
use lab2car_sim::report::tables::{
    csv_field, family_from_name, mode_from_label, planner_from_name,
};
use lab2car_sim::report::{
    frame_svg, parse_runs_csv, report_html, rows_csv, runs_csv, table1_markdown, table2_markdown,
    ReportMeta,
};
use lab2car_sim::results::{aggregate, RunResult};
use lab2car_sim::scenarios::{generate, suite_seeds, GOAL_FAMILIES, STRUCTURED_FAMILIES};
use lab2car_sim::world::{Family, SCENARIO_DURATION};

/// Default number of scenarios: sized so the default run (every planner and
/// configuration) finishes within about 10 minutes on 2 cores.
const DEFAULT_SCENARIOS: usize = 40;
/// The paper's split: 1602 lane follow / ACC of 2015 scenarios, 413 unstructured.
const PAPER_STRUCTURED: usize = 1602;
/// The paper's total.
const PAPER_TOTAL: usize = 2015;

/// Command-line options of `run`.
struct RunArgs {
    scenarios: usize,
    seed: u64,
    out: PathBuf,
    threads: usize,
    duration: Option<f64>,
    shard: Option<(usize, usize)>,
    commonroad: Vec<PathBuf>,
    prediction_noise: f64,
    families: Vec<Family>,
}

fn usage() -> &'static str {
    "usage: lab2car-sim [run] [--scenarios N] [--seed S] [--out DIR] [--threads T] \
     [--duration SECONDS] [--shard I/N] [--commonroad DIR_OR_FILE]... [--prediction-noise M_PER_S] \
     [--families F,G,...]\n       \
     lab2car-sim merge --out DIR SHARD_RUNS.csv...\n       \
     lab2car-sim record --family F --seed S --planner P --mode M --time T --out FILE\n       \
     lab2car-sim replay FILE"
}

/// The value after a flag.
fn value<'a>(args: &'a [String], i: &mut usize, flag: &str) -> Result<&'a str, String> {
    *i += 1;
    args.get(*i)
        .map(|s| s.as_str())
        .ok_or(format!("{flag} needs a value"))
}

fn parse_run(args: &[String]) -> Result<RunArgs, String> {
    let mut a = RunArgs {
        scenarios: DEFAULT_SCENARIOS,
        seed: 1,
        out: PathBuf::from("sim-report"),
        threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
        duration: None,
        shard: None,
        commonroad: Vec::new(),
        prediction_noise: 0.0,
        families: Vec::new(),
    };
    let mut i = 0;
    while i < args.len() {
        let flag = args[i].as_str();
        match flag {
            "--scenarios" => {
                a.scenarios = value(args, &mut i, flag)?
                    .parse()
                    .map_err(|_| "--scenarios: a count")?
            }
            "--seed" => {
                a.seed = value(args, &mut i, flag)?
                    .parse()
                    .map_err(|_| "--seed: an integer")?
            }
            "--out" => a.out = PathBuf::from(value(args, &mut i, flag)?),
            "--threads" => {
                a.threads = value(args, &mut i, flag)?
                    .parse()
                    .map_err(|_| "--threads: a count")?
            }
            "--duration" => {
                let d: f64 = value(args, &mut i, flag)?
                    .parse()
                    .map_err(|_| "--duration: seconds")?;
                if !(d > 3.0 && d <= 30.0) {
                    return Err("--duration: in (3, 30] seconds".into());
                }
                a.duration = Some(d);
            }
            "--shard" => {
                let v = value(args, &mut i, flag)?;
                let (x, n) = v.split_once('/').ok_or("--shard: I/N")?;
                let x: usize = x.parse().map_err(|_| "--shard: I/N")?;
                let n: usize = n.parse().map_err(|_| "--shard: I/N")?;
                if n == 0 || x >= n {
                    return Err("--shard: I/N with 0 <= I < N".into());
                }
                a.shard = Some((x, n));
            }
            "--families" => {
                for name in value(args, &mut i, flag)?.split(',') {
                    a.families.push(
                        family_from_name(name.trim())
                            .filter(|f| *f != Family::CommonRoad)
                            .ok_or(format!("--families: unknown family {name:?}"))?,
                    );
                }
            }
            "--commonroad" => a.commonroad.push(PathBuf::from(value(args, &mut i, flag)?)),
            "--prediction-noise" => {
                let v: f64 = value(args, &mut i, flag)?
                    .parse()
                    .map_err(|_| "--prediction-noise: m/s")?;
                if !(0.0..=5.0).contains(&v) {
                    return Err("--prediction-noise: in [0, 5] m/s".into());
                }
                a.prediction_noise = v;
            }
            _ => return Err(format!("unknown option {flag:?}\n{}", usage())),
        }
        i += 1;
    }
    Ok(a)
}

/// The generated scenarios of a run: the paper's split between the
/// structured families and the goal-directed ones, spread evenly over each set.
fn scenarios_for(count: usize, seed: u64) -> Vec<Entry> {
    let structured = (count * PAPER_STRUCTURED + PAPER_TOTAL / 2) / PAPER_TOTAL;
    let goal = count - structured;
    let mut out = Vec::new();
    for (families, total) in [
        (&STRUCTURED_FAMILIES[..], structured),
        (&GOAL_FAMILIES[..], goal),
    ] {
        for (i, f) in families.iter().enumerate() {
            let n = total / families.len() + usize::from(i < total % families.len());
            out.extend(
                suite_seeds(&[*f], n, seed)
                    .into_iter()
                    .map(|(f, s)| Entry::generated(f, s)),
            );
        }
    }
    out
}

/// The family label of each planner's table section.
fn meta(seed: u64, scenarios: usize, wall: Option<f64>) -> ReportMeta {
    ReportMeta {
        seed,
        scenario_count: scenarios,
        title: "lab2car closed-loop evaluation".into(),
        family_label: vec![
            (PlannerKind::StandIn, "lane follow".into()),
            (PlannerKind::Idm, "lane follow".into()),
            (PlannerKind::ConstantVelocity, "lane follow".into()),
            (PlannerKind::AStar, "unstructured".into()),
        ],
        wall_time_s: wall,
    }
}

fn write(path: &Path, text: &str) -> Result<(), String> {
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))
}

/// Tables, CSV and the HTML report of a set of runs.
fn write_report(
    out: &Path,
    runs: &[RunResult],
    plots: &[(String, String)],
    m: &ReportMeta,
) -> Result<(), String> {
    let rows = aggregate(runs);
    let t1 = table1_markdown(&rows, m);
    let t2 = table2_markdown(&rows, m);
    write(&out.join("runs.csv"), &runs_csv(runs))?;
    write(&out.join("tables.csv"), &rows_csv(&rows))?;
    write(&out.join("table1.md"), &t1)?;
    write(&out.join("table2.md"), &t2)?;
    write(
        &out.join("report.html"),
        &report_html(&t1, &t2, &rows, m, plots),
    )?;
    println!("{t1}\n{t2}");
    Ok(())
}

/// Reads the CommonRoad files and directories given (directories: every
/// `*.xml` file, sorted); files that cannot be used are skipped with their reason.
fn read_files(paths: &[PathBuf], options: &ReadOptions) -> Result<DirRead, String> {
    let mut all = DirRead {
        loaded: Vec::new(),
        skipped: Vec::new(),
    };
    for p in paths {
        if p.is_dir() {
            let d = read_dir(p, options)?;
            all.loaded.extend(d.loaded);
            all.skipped.extend(d.skipped);
        } else {
            let file = p
                .file_name()
                .map(|f| f.to_string_lossy().into_owned())
                .unwrap_or_default();
            match read_file(p, options) {
                Ok(l) => all.loaded.push((file, l)),
                Err(reason) => all.skipped.push(Skipped { file, reason }),
            }
        }
    }
    Ok(all)
}

/// Prints what was read (time-step corrections as warnings, skipped files
/// with their reasons) and writes `files.csv` (every file: format, declared,
/// implied and used time step, network and raster extent, read or skipped
/// and why) and `skipped.csv` (file, reason).
fn report_files(out: &Path, read: &DirRead) -> Result<(), String> {
    let mut files = String::from(
        "file,version,format_2018,declared_dt,implied_dt,step_pairs,used_dt,\
network_x,network_y,raster_x,raster_y,status,reason\n",
    );
    let mut skipped = String::from("file,reason\n");
    for (file, l) in &read.loaded {
        let i = &l.info;
        if i.corrected() {
            eprintln!(
                "warning: {file}: timeStepSize {} s disagrees with the recorded motion \
                 (positions / velocities imply {:.4} s over {} state pairs); using {} s",
                i.declared_dt,
                i.implied_dt.unwrap_or(f64::NAN),
                i.step_pairs,
                i.used_dt
            );
        }
        files.push_str(&format!(
            "{},{},{},{},{},{},{},{:.1},{:.1},{:.1},{:.1},read,\n",
            csv_field(file),
            csv_field(&i.version),
            i.format_2018,
            i.declared_dt,
            i.implied_dt.map_or(String::new(), |d| format!("{d:.4}")),
            i.step_pairs,
            i.used_dt,
            i.network_span[0],
            i.network_span[1],
            i.raster_span[0],
            i.raster_span[1],
        ));
    }
    for sk in &read.skipped {
        println!("skipped {}: {}", sk.file, sk.reason);
        files.push_str(&format!(
            "{},,,,,,,,,,,skipped,{}\n",
            csv_field(&sk.file),
            csv_field(&sk.reason)
        ));
        skipped.push_str(&format!(
            "{},{}\n",
            csv_field(&sk.file),
            csv_field(&sk.reason)
        ));
    }
    println!(
        "{} files read, {} skipped (list: {})",
        read.loaded.len(),
        read.skipped.len(),
        out.join("skipped.csv").display()
    );
    write(&out.join("files.csv"), &files)?;
    write(&out.join("skipped.csv"), &skipped)
}

fn cmd_run(args: &[String]) -> Result<(), String> {
    let mut a = parse_run(args)?;
    if a.shard.is_none() {
        // A Slurm job array or a Kubernetes Indexed Job (deploy/).
        if let Some((i, n, source)) = shard_from_env(|k| std::env::var(k).ok())? {
            eprintln!("shard {i}/{n} from {source}");
            a.shard = Some((i, n));
        }
    }
    std::fs::create_dir_all(&a.out).map_err(|e| format!("{}: {e}", a.out.display()))?;
    let mut scenarios = if !a.families.is_empty() {
        // The count spread evenly over the families named.
        let n = a.families.len();
        let mut out = Vec::new();
        for (i, f) in a.families.iter().enumerate() {
            let k = a.scenarios / n + usize::from(i < a.scenarios % n);
            out.extend(
                suite_seeds(&[*f], k, a.seed)
                    .into_iter()
                    .map(|(f, s)| Entry::generated(f, s)),
            );
        }
        out
    } else if a.commonroad.is_empty() {
        scenarios_for(a.scenarios, a.seed)
    } else {
        let options = ReadOptions {
            duration: a.duration.unwrap_or(SCENARIO_DURATION),
        };
        let read = read_files(&a.commonroad, &options)?;
        report_files(&a.out, &read)?;
        read.loaded
            .into_iter()
            .map(|(_, l)| Entry::from_file(l))
            .collect()
    };
    if scenarios.is_empty() {
        return Err("no scenario to run".into());
    }
    if let Some(d) = a.duration {
        for e in &mut scenarios {
            e.duration = Some(d);
        }
    }
    let planners = [
        PlannerKind::StandIn,
        PlannerKind::Idm,
        PlannerKind::ConstantVelocity,
        PlannerKind::AStar,
    ];
    let mut all = jobs(&scenarios, &planners);
    if let Some((i, n)) = a.shard {
        all = shard(all, i, n);
    }
    eprintln!(
        "{} scenarios, {} runs on {} threads (seed {})",
        scenarios.len(),
        all.len(),
        a.threads,
        a.seed
    );
    let start = Instant::now();
    let batch = run_jobs(&scenarios, &all, &make, a.prediction_noise, a.threads, true);
    let wall = start.elapsed().as_secs_f64();
    if let Some((i, n)) = a.shard {
        let path = a.out.join(format!("runs-shard-{i}-of-{n}.csv"));
        write(&path, &runs_csv(&batch.runs))?;
        eprintln!("shard written to {} ({wall:.0} s)", path.display());
        return Ok(());
    }
    let mut plots = Vec::new();
    for (k, f) in batch.frames.iter().enumerate() {
        let Some(e) = scenarios.iter().find(|s| s.name == f.scenario) else {
            continue;
        };
        let file = format!("frame-{k:02}.svg");
        write(&a.out.join(&file), &frame_svg(f, &e.scenario()))?;
        plots.push((
            format!(
                "{} / {} / {} at {:.1} s",
                f.planner, f.mode, f.scenario, f.time
            ),
            file,
        ));
    }
    write_report(
        &a.out,
        &batch.runs,
        &plots,
        &meta(a.seed, scenarios.len(), Some(wall)),
    )?;
    eprintln!(
        "{} runs in {wall:.0} s; report: {}",
        batch.runs.len(),
        a.out.join("report.html").display()
    );
    Ok(())
}

fn cmd_merge(args: &[String]) -> Result<(), String> {
    let mut out = PathBuf::from("sim-report");
    let mut files = Vec::new();
    let mut i = 0;
    while i < args.len() {
        if args[i] == "--out" {
            out = PathBuf::from(value(args, &mut i, "--out")?);
        } else {
            files.push(PathBuf::from(&args[i]));
        }
        i += 1;
    }
    if files.is_empty() {
        return Err(format!("merge: no shard files\n{}", usage()));
    }
    let mut runs = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).map_err(|e| format!("{}: {e}", f.display()))?;
        runs.extend(parse_runs_csv(&text).map_err(|e| format!("{}: {e}", f.display()))?);
    }
    // Job order is shard-independent: sort by scenario, planner, mode.
    runs.sort_by(|a, b| {
        (a.scenario.as_str(), a.planner, a.mode).cmp(&(b.scenario.as_str(), b.planner, b.mode))
    });
    let mut names: Vec<&str> = runs.iter().map(|r| r.scenario.as_str()).collect();
    names.dedup();
    let count = names.len();
    std::fs::create_dir_all(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    write_report(&out, &runs, &[], &meta(0, count, None))?;
    eprintln!(
        "merged {} runs; report: {}",
        runs.len(),
        out.join("report.html").display()
    );
    Ok(())
}

fn cmd_record(args: &[String]) -> Result<(), String> {
    let (mut family, mut seed, mut planner, mut mode, mut time, mut out) = (
        None,
        1u64,
        PlannerKind::Idm,
        None,
        10.0,
        PathBuf::from("cycle.l2c"),
    );
    let mut i = 0;
    while i < args.len() {
        let flag = args[i].as_str();
        let v = value(args, &mut i, flag)?;
        match flag {
            "--family" => family = Some(family_from_name(v).ok_or("--family: unknown")?),
            "--seed" => seed = v.parse().map_err(|_| "--seed: an integer")?,
            "--planner" => planner = planner_from_name(v).ok_or("--planner: unknown")?,
            "--mode" => mode = Some(mode_from_label(v).ok_or("--mode: unknown")?),
            "--time" => time = v.parse().map_err(|_| "--time: seconds")?,
            "--out" => out = PathBuf::from(v),
            _ => return Err(format!("unknown option {flag:?}\n{}", usage())),
        }
        i += 1;
    }
    let family = family.ok_or("record: --family is required")?;
    let mode = mode.ok_or("record: --mode is required (e.g. Stay-behind)")?;
    let s = generate(family, seed);
    let mut p = make(planner, planner_seed(&s.name, planner));
    let options = RunOptions {
        record_time: Some(time),
        ..RunOptions::default()
    };
    let r = run(&s, planner, p.as_mut(), mode, &options);
    let rec = r
        .record
        .ok_or("no lab2car cycle at that time (Sketch only, or before a sketch)")?;
    write(&out, &write_record(&rec))?;
    eprintln!(
        "cycle at {time} s of {} written to {} ({:?})",
        s.name,
        out.display(),
        rec.status
    );
    Ok(())
}

fn cmd_replay(args: &[String]) -> Result<(), String> {
    let file = args.first().ok_or(format!("replay: a file\n{}", usage()))?;
    let text = std::fs::read_to_string(file).map_err(|e| format!("{file}: {e}"))?;
    let rec = parse_record(&text)?;
    let (status, out, same) = replay(&rec)?;
    println!(
        "status {status:?}, {} points, outcome {}: {}",
        out.count,
        out.outcome,
        if same {
            "identical to the recording, bit for bit"
        } else {
            "DIFFERS from the recording"
        }
    );
    if same {
        Ok(())
    } else {
        Err("replay differs".into())
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(|s| s.as_str()) {
        Some("merge") => cmd_merge(&args[1..]),
        Some("record") => cmd_record(&args[1..]),
        Some("replay") => cmd_replay(&args[1..]),
        Some("run") => cmd_run(&args[1..]),
        Some("--help") | Some("-h") => {
            println!("{}", usage());
            Ok(())
        }
        _ => cmd_run(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("lab2car-sim: {e}");
            ExitCode::FAILURE
        }
    }
}
