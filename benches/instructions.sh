#!/usr/bin/env bash
# Deterministic instruction counts (callgrind) for the foundation workload:
# instructions per baseline fit (64 waypoints, 64 control points) and per
# projection, and per maneuver extraction of the reference problem and of
# the full-capacity input (benches/reference_scene.rs). Repeatable for the
# same binary and inputs, unlike wall time.
# Usage: bash benches/instructions.sh
# `bash benches/instructions.sh --update-doc` runs the same and writes the
# output into docs/performance.md (between its `instructions` markers), with
# the commit and compiler it measured.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${1:-}" = "--update-doc" ]; then
    out=$(mktemp)
    bash "$0" | tee "$out"
    commit=$(git rev-parse --short HEAD)
    git diff --quiet HEAD -- src benches examples || commit="$commit with local changes"
    block=$(mktemp)
    {
        echo "measured at commit $commit ($(rustc --version), $(uname -m) host, release build):"
        echo
        echo '```text'
        cat "$out"
        echo '```'
    } > "$block"
    awk -v blockfile="$block" '
        /<!-- BEGIN instructions/ { print; while ((getline line < blockfile) > 0) print line; skip = 1; next }
        /<!-- END instructions -->/ { skip = 0 }
        !skip { print }
    ' docs/performance.md > docs/performance.md.new
    mv docs/performance.md.new docs/performance.md
    rm -f "$out" "$block"
    exit 0
fi
command -v valgrind >/dev/null || { apt-get update -qq && apt-get install -y -qq valgrind; }
cargo build --release --example profile_fit --example profile_maneuver -q
bin=target/release/examples/profile_fit
count() {
    valgrind --tool=callgrind --callgrind-out-file=/dev/null "$@" 2>&1 |
        sed -n 's/.*Collected : \([0-9]*\).*/\1/p'
}
fit10=$(FIT_ONLY=1 count "$bin" 10)
fit20=$(FIT_ONLY=1 count "$bin" 20)
all10=$(count "$bin" 10)
per_fit=$(( (fit20 - fit10) / 10 ))
per_projection=$(( (all10 - fit10) / (10 * 1000) ))
echo "instructions per fit_baseline (64 waypoints, N = 64): $per_fit"
echo "instructions per project (1000 points within 10 m):   $per_projection"
man=target/release/examples/profile_maneuver
man10=$(count "$man" 10)
man20=$(count "$man" 20)
echo "instructions per extract_maneuver (reference problem): $(( (man20 - man10) / 10 ))"
# The full-capacity input (benches/reference_scene.rs, full_capacity): 64
# obstacles x 41 steps x 8 hull points, all lateral, 30 m long (the most
# samples per hull), 124 control points, 128 knots, 1024 ray stations.
full1=$(PROFILE_SCENE=full count "$man" 1)
full2=$(PROFILE_SCENE=full count "$man" 2)
echo "instructions per extract_maneuver (full capacity, worst case): $(( full2 - full1 ))"

# Whole plan on the reference problem: default settings (early exits) and
# fixed_iterations (every cap in full: the worst case, constant time), with
# each QP solver (PLAN_QP_SOLVER).
cargo build --release --example profile_plan -q
pbin=target/release/examples/profile_plan
plan1=$(PLAN_QP_SOLVER=ipm count "$pbin" 1)
plan2=$(PLAN_QP_SOLVER=ipm count "$pbin" 2)
fixed1=$(PLAN_QP_SOLVER=ipm PLAN_FIXED=1 count "$pbin" 1)
fixed2=$(PLAN_QP_SOLVER=ipm PLAN_FIXED=1 count "$pbin" 2)
echo "instructions per plan, IPM (reference problem, cold):       $(( plan2 - plan1 ))"
echo "instructions per plan, IPM, fixed_iterations (worst case):  $(( fixed2 - fixed1 ))"
aplan1=$(PLAN_QP_SOLVER=admm count "$pbin" 1)
aplan2=$(PLAN_QP_SOLVER=admm count "$pbin" 2)
afixed1=$(PLAN_QP_SOLVER=admm PLAN_FIXED=1 count "$pbin" 1)
afixed2=$(PLAN_QP_SOLVER=admm PLAN_FIXED=1 count "$pbin" 2)
echo "  with the ADMM: per plan $(( aplan2 - aplan1 )), fixed_iterations $(( afixed2 - afixed1 ))"

# One interior-point iteration on the plan's last QP: the difference of a
# 30- and a 10-iteration fixed_iterations solve, / 20.
ipm10=$(PLAN_IPM_ITERS=10 count "$pbin" 1)
ipm30=$(PLAN_IPM_ITERS=30 count "$pbin" 1)
echo "instructions per IPM iteration (reference QP):              $(( (ipm30 - ipm10) / 20 ))"


# One ADMM iteration on the plan's last QP (reference problem): the
# difference of a 300- and a 100-iteration fixed_iterations solve, / 200.
qp100=$(PLAN_QP_ITERS=100 count "$pbin" 1)
qp300=$(PLAN_QP_ITERS=300 count "$pbin" 1)
echo "instructions per ADMM iteration (reference QP):             $(( (qp300 - qp100) / 200 ))"

# The plan benchmark's closed loops (benches/closed_loop.rs) through the
# whole plan: mean instructions per warm-started cycle (cycles 10..30, the
# difference of a 30- and a 10-cycle run / 20), with the default settings
# and with fixed_iterations (every cap of a warm-started cycle in full).
cargo build --release --example plan_loop -q
lbin=target/release/examples/plan_loop
for scene in reference lead; do
    arg=$([ "$scene" = lead ] && echo lead || true)
    l10=$(PLAN_QP_SOLVER=ipm count "$lbin" 10 $arg)
    l30=$(PLAN_QP_SOLVER=ipm count "$lbin" 30 $arg)
    f10=$(PLAN_QP_SOLVER=ipm PLAN_FIXED=1 count "$lbin" 10 $arg)
    f30=$(PLAN_QP_SOLVER=ipm PLAN_FIXED=1 count "$lbin" 30 $arg)
    echo "closed loop ($scene), IPM, mean instructions per warm cycle: $(( (l30 - l10) / 20 )) (fixed_iterations: $(( (f30 - f10) / 20 )))"
    a10=$(PLAN_QP_SOLVER=admm count "$lbin" 10 $arg)
    a30=$(PLAN_QP_SOLVER=admm count "$lbin" 30 $arg)
    echo "  with the ADMM:                                          $(( (a30 - a10) / 20 ))"
done

# Worst-case model of a plan (the statement in l2c_mpc_params' header
# documentation): with fixed_iterations a cold plan runs S = 3 x
# sqp_max_iterations SQP iterations (L2C_COLD_START_SQP_FACTOR) of Q QP
# iterations each; its cost is about E + S (L + Q C). Fitted from four
# fixed_iterations cold plans per solver (S = 3, 6; two Q), and L's growth
# per RK4 substep from one more.
wc() {
    local one two
    one=$(env "$@" valgrind --tool=callgrind --callgrind-out-file=/dev/null "$pbin" 1 2>&1 | sed -n 's/.*Collected : \([0-9]*\).*/\1/p')
    two=$(env "$@" valgrind --tool=callgrind --callgrind-out-file=/dev/null "$pbin" 2 2>&1 | sed -n 's/.*Collected : \([0-9]*\).*/\1/p')
    echo $(( two - one ))
}
for solver in ipm admm; do
    if [ "$solver" = ipm ]; then capvar=PLAN_IPM_CAP; per=1; else capvar=PLAN_ADMM_CAP; per=8; fi
    w1=$(wc PLAN_QP_SOLVER=$solver PLAN_FIXED=1 PLAN_SQP_CAP=1 $capvar=10)
    w2=$(wc PLAN_QP_SOLVER=$solver PLAN_FIXED=1 PLAN_SQP_CAP=1 $capvar=20)
    w3=$(wc PLAN_QP_SOLVER=$solver PLAN_FIXED=1 PLAN_SQP_CAP=2 $capvar=10)
    w4=$(wc PLAN_QP_SOLVER=$solver PLAN_FIXED=1 PLAN_SQP_CAP=1 $capvar=10 PLAN_RK4=16)
    q=$(( 10 * per ))
    c=$(( (w2 - w1) / (3 * q) ))
    l=$(( (w3 - w1) / 3 - q * c ))
    e=$(( w1 - 3 * (l + q * c) ))
    r=$(( (w4 - w1) / (3 * 14) ))
    echo "worst-case model, $solver: E $e + S (L $l + $r per RK4 substep above 2 + Q x C $c) instructions (S SQP iterations, Q QP iterations each)"
done
