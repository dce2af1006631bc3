#!/bin/bash
# Merges the shards of deploy/slurm/shards.sbatch (submit it with
# --dependency=afterok:<the array's job id>): Tables I and II of the whole run
# in $L2C_OUT/merged (runs.csv, tables.csv, table1.md, table2.md, report.html).
#SBATCH --job-name=lab2car-sim-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:20:00
#SBATCH --output=lab2car-sim-merge-%j.log
set -euo pipefail
SIM=${L2C_SIM:-./target/release/lab2car-sim}
OUT=${L2C_OUT:-sim-report-shards}
exec "$SIM" merge --out "$OUT/merged" "$OUT"/runs-shard-*-of-*.csv
