#!/usr/bin/env bash
# Where a team's step goes, thread by thread: the S-Al peer pile (bench/peer_engines.sh's second
# packing, its soft model, time step and run) at THREADS threads, from a build with the
# DEMCAL_PHASE_TIMES option, which times each phase of a team's step on each thread
# (docs/BENCHMARKS.md §19). Prints, per thread, its bodies and listed pairs at the last cut and
# the ns per step of its kick and drift, its wait at the skin barrier (and any rebuild), its pairs,
# its walls (and their barrier) and its sum and half kick, averaged over the run's steps.
#
#   bench/team_phases.sh              two threads (about 4 minutes with the build)
#   THREADS=3 bench/team_phases.sh
#
# Needs what scripts/setup installs. Builds build-phases/ (the demcal target, tests off).
# Output: the lines on stdout, the run under bench/out/team_phases/.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
THREADS=${THREADS:-2}
PY=${PYTHON:-/usr/bin/python3}
PEERS=$ROOT/bench/peer/decks
OUT=$ROOT/bench/out/team_phases
BUILD=$ROOT/build-phases
log() { echo "[team_phases $(date +%H:%M:%S)] $*" >&2; }

mkdir -p "$OUT"
log "building $BUILD (DEMCAL_PHASE_TIMES=ON; log in $OUT/build.log)"
{ cmake -S "$ROOT" -B "$BUILD" -DDEMCAL_PHASE_TIMES=ON -DDEMCAL_BUILD_TESTS=OFF \
    && cmake --build "$BUILD" --target demcal -j"$(nproc)"; } > "$OUT/build.log" 2>&1 \
  || { tail -20 "$OUT/build.log" >&2; exit 1; }
[ -f "$OUT/init.data" ] || "$PY" "$PEERS/gen_init.py" "$OUT/init.data" 20240602 > /dev/null  # packing 2
DT=$(awk '$1=="variable" && $2=="dt" && $3=="equal" {print $4}' "$PEERS/params_soft.lig")
log "S-Al peer pile, $THREADS threads, dt $DT s  [load $(cut -d' ' -f1-3 /proc/loadavg)]"
rm -rf "$OUT/run"
"$BUILD/demcal" simulate "$ROOT/examples/paper/S-Al.json" --out "$OUT/run" --threads "$THREADS" --quiet \
  --set time.stiffness_scale=0.01 --set "time.dt_s=$DT" \
  --set time.settle_min_s=0.8 --set time.settle_max_s=0.8 \
  --set container.lift_end_mm=80 --set time.rest_time_s=1.0 \
  --set interactions.lever_arm=effective_radius \
  --set "initial_state={\"lammps_data\":\"$OUT/init.data\",\"species\":\"S\"}" > /dev/null 2> "$OUT/stderr.txt"
grep "team phases" "$OUT/stderr.txt" | tail -n "$THREADS" | sort
"$PY" -c "import json, sys; r = json.load(open(sys.argv[1])); print(f\"wall {r['wall_s']:.2f} s, {r['steps']} steps, state hash {r['state_hash']}\")" "$OUT/run/result.json"
