#!/usr/bin/env bash
# How noisy one simulated angle is: the paper's single-shape experiments and MIX-Al with the
# paper's coefficients (examples/paper/*.json, rolling law cdt, lever to the centre of mass) at
# the calibration stiffness (G/100), SEEDS packings each; every pile measured from 16 azimuths.
# Prints the table of docs/measurement.md, "How noisy one pile is" (bench/measurement_noise.py).
#
# usage: bench/measurement_noise.sh [OUT] [SEEDS] [PARALLEL]
#   OUT       results folder (default out/rolling-laws: the cdt-com runs of bench/rolling_laws.sh
#             are the same runs and are reused); one run in OUT/<experiment>/cdt-com/seed<k>/
#   SEEDS     packings per experiment (default 8: seeds 1..SEEDS)
#   PARALLEL  simulations at once (default: the number of cores)
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
OUT=${1:-$ROOT/out/rolling-laws}
SEEDS=${2:-8}
PARALLEL=${3:-$(nproc)}
BIN=${DEMCAL_BIN:-$ROOT/build/demcal}
[[ -x $BIN ]] || { echo "build first: cmake --build build (or set DEMCAL_BIN)" >&2; exit 2; }
tasks=()
for exp in HT-Al SC-Al S-Al MIX-Al; do
  for ((k = 1; k <= SEEDS; k++)); do
    dir=$OUT/$exp/cdt-com/seed$k
    [[ -f $dir/final.dump ]] && continue
    tasks+=("$exp $k $dir")
  done
done
echo "measurement_noise: ${#tasks[@]} simulations to run, $PARALLEL at a time, into $OUT" >&2
run_one() {
  read -r exp k dir <<< "$1"
  mkdir -p "$dir"
  "$BIN" simulate "$ROOT/examples/paper/$exp.json" --out "$dir" --quiet \
    --set time.stiffness_scale=0.01 --set seed="$k" \
    --set interactions.rolling_model=cdt --set interactions.lever_arm=centre_of_mass \
    > "$dir/stdout.json" 2> "$dir/stderr.txt" || echo "failed: $1" >&2
}
export -f run_one
export BIN ROOT
if ((${#tasks[@]} > 0)); then
  printf '%s\n' "${tasks[@]}" | xargs -P "$PARALLEL" -I{} bash -c 'run_one "{}"'
fi
python3 "$ROOT/bench/measurement_noise.py" "$OUT" "$SEEDS" "$BIN"
