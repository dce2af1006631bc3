#!/bin/bash
# The paper's scale on Slurm: one array task per shard of the closed-loop
# evaluation. lab2car-sim reads its shard from SLURM_ARRAY_TASK_ID (minus
# SLURM_ARRAY_TASK_MIN) of SLURM_ARRAY_TASK_COUNT when no --shard is given,
# and writes $L2C_OUT/runs-shard-I-of-N.csv. Submit with the merge step:
#
#   jid=$(sbatch --parsable deploy/slurm/shards.sbatch)
#   sbatch --dependency=afterok:"$jid" deploy/slurm/merge.sbatch
#
# L2C_SIM (the lab2car-sim binary, built with `cargo build --release -p
# lab2car-sim`), L2C_OUT (a directory every node can write) and
# L2C_SIM_ARGS (the run's options) may be set in the environment that
# submits; the array must stay contiguous (--array=0-N-1, no step).
#SBATCH --job-name=lab2car-sim
#SBATCH --array=0-7
#SBATCH --cpus-per-task=8
#SBATCH --time=04:00:00
#SBATCH --output=lab2car-sim-%A_%a.log
set -euo pipefail
SIM=${L2C_SIM:-./target/release/lab2car-sim}
OUT=${L2C_OUT:-sim-report-shards}
# shellcheck disable=SC2086 # the options are a list
exec "$SIM" ${L2C_SIM_ARGS:---scenarios 2015} --threads "${SLURM_CPUS_PER_TASK:-1}" --out "$OUT"
