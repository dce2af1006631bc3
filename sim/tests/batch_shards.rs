//! The sharded evaluation on the batch engines (deploy/): the shards run as
//! separate processes that learn their shard only from the engine's
//! variables (a Slurm job array's `SLURM_ARRAY_TASK_*`, through
//! deploy/slurm/shards.sbatch itself; a Kubernetes Indexed Job's
//! `JOB_COMPLETION_INDEX` with the manifest's `L2C_SHARDS`), are merged,
//! and the merged tables must equal the unsharded run's.

use std::path::{Path, PathBuf};
use std::process::Command;

const SIM: &str = env!("CARGO_BIN_EXE_lab2car-sim");
const ARGS: [&str; 6] = [
    "--scenarios",
    "1",
    "--families",
    "acc_brake",
    "--duration",
    "4",
];
/// Variables a batch engine sets; cleared so that the test's own
/// environment (a CI job inside Slurm, say) does not shard the runs.
const ENGINE_VARS: [&str; 7] = [
    "SLURM_ARRAY_TASK_ID",
    "SLURM_ARRAY_TASK_MIN",
    "SLURM_ARRAY_TASK_MAX",
    "SLURM_ARRAY_TASK_STEP",
    "SLURM_ARRAY_TASK_COUNT",
    "JOB_COMPLETION_INDEX",
    "L2C_SHARDS",
];

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn clean(mut c: Command) -> Command {
    for v in ENGINE_VARS {
        c.env_remove(v);
    }
    c
}

fn run(mut c: Command, what: &str) {
    let out = c.output().expect("spawn");
    assert!(
        out.status.success(),
        "{what}: {}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
}

fn tables(dir: &Path) -> String {
    std::fs::read_to_string(dir.join("tables.csv")).expect("tables.csv")
}

#[test]
fn shards_through_the_engines_variables_merge_to_the_unsharded_tables() {
    let base = Path::new(env!("CARGO_TARGET_TMPDIR")).join("batch-shards");
    let _ = std::fs::remove_dir_all(&base);
    std::fs::create_dir_all(&base).expect("mkdir");

    // The whole run, no engine.
    let whole = base.join("whole");
    let mut c = clean(Command::new(SIM));
    c.args(ARGS).args(["--threads", "1", "--out"]).arg(&whole);
    run(c, "unsharded run");

    // Slurm: the batch scripts themselves, an array 4-5 (SLURM_ARRAY_TASK_MIN 4).
    let slurm = base.join("slurm");
    for id in ["4", "5"] {
        let mut c = clean(Command::new("bash"));
        c.arg(repo().join("deploy/slurm/shards.sbatch"))
            .env("L2C_SIM", SIM)
            .env("L2C_OUT", &slurm)
            .env("L2C_SIM_ARGS", ARGS.join(" "))
            .env("SLURM_ARRAY_TASK_ID", id)
            .env("SLURM_ARRAY_TASK_MIN", "4")
            .env("SLURM_ARRAY_TASK_MAX", "5")
            .env("SLURM_ARRAY_TASK_STEP", "1")
            .env("SLURM_ARRAY_TASK_COUNT", "2");
        run(c, "Slurm array task");
    }
    assert!(slurm.join("runs-shard-0-of-2.csv").exists());
    assert!(slurm.join("runs-shard-1-of-2.csv").exists());
    let mut c = clean(Command::new("bash"));
    c.arg(repo().join("deploy/slurm/merge.sbatch"))
        .env("L2C_SIM", SIM)
        .env("L2C_OUT", &slurm);
    run(c, "Slurm merge");
    assert_eq!(tables(&slurm.join("merged")), tables(&whole));

    // Kubernetes: an Indexed Job of 3 completions (the manifest's L2C_SHARDS).
    let manifest =
        std::fs::read_to_string(repo().join("deploy/k8s/lab2car-sim-job.yaml")).expect("manifest");
    assert!(manifest.contains("completionMode: Indexed"));
    let completions = manifest
        .lines()
        .find_map(|l| l.trim().strip_prefix("completions: "))
        .expect("completions");
    assert!(
        manifest.contains(&format!("value: \"{completions}\"")),
        "L2C_SHARDS must equal completions"
    );
    let k8s = base.join("k8s");
    let mut shards = Vec::new();
    for index in 0..3 {
        let mut c = clean(Command::new(SIM));
        c.args(ARGS)
            .args(["--threads", "1", "--out"])
            .arg(&k8s)
            .env("JOB_COMPLETION_INDEX", index.to_string())
            .env("L2C_SHARDS", "3");
        run(c, "Indexed Job pod");
        shards.push(k8s.join(format!("runs-shard-{index}-of-3.csv")));
    }
    let mut c = clean(Command::new(SIM));
    c.arg("merge")
        .arg("--out")
        .arg(k8s.join("merged"))
        .args(&shards);
    run(c, "Kubernetes merge");
    assert_eq!(tables(&k8s.join("merged")), tables(&whole));

    // A pod without the count is refused, not run whole.
    let mut c = clean(Command::new(SIM));
    c.args(ARGS)
        .args(["--out"])
        .arg(base.join("bad"))
        .env("JOB_COMPLETION_INDEX", "0");
    assert!(!c.output().expect("spawn").status.success());
}
