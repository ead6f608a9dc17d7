#!/usr/bin/env bash
# demcal, LIGGGHTS 3.8 and LAMMPS (Debian packages) on the same S-Al sphere pile, alternating in
# one run: 845 spheres from one packing per repetition, the same Hertz–Mindlin contact with
# rolling resistance, the same time step and the same protocol (settle 0.8 s, lift the tube 80 mm
# at 20 mm/s, rest 1.0 s: 5.8 s simulated, 98,981 steps in the peers; demcal checks its phase
# ends every sample interval of 27 steps and runs about 0.2 % more), at 1 and 2 threads
# (demcal, OpenMP) or ranks (the peers, MPI). Throughput is per particle-step, so the counts'
# difference does not enter it.
#
#   bench/peer_engines.sh                 soft particles (E/100), 3 repetitions (about 15 min)
#   REPS=1 RANKS=1 bench/peer_engines.sh  one round at one thread/rank (a quick look)
#   VARIANT=full bench/peer_engines.sh    the paper's stiffness (about 10x longer)
#
# Order: for each repetition k (packing k: bench/peer/decks/gen_init.py with seed 20240601+k-1;
# k = 1 is the committed init.data), for each thread/rank count, demcal, LIGGGHTS, LAMMPS in
# turn, so that a slow spell of the machine falls on every engine alike. Rolling laws: demcal
# and LIGGGHTS cdt with the effective radius R* as lever arm; LAMMPS's GRANULAR package has only
# the spring–dashpot–slider law (sds, its coefficients from params.py for the same cdt torque
# limit). Every final pile is measured by `demcal measure` (16 azimuths).
#
# Installs the peers when missing (scripts/setup with DEMCAL_SETUP_BENCH=1: liggghts, lammps,
# openmpi-bin). Builds nothing: uses build/demcal (or $DEMCAL). Output: bench/out/engines/<run>/
# per run, and one JSON summary on stdout (also bench/out/engines/summary.json; the table it
# prints on stderr is the one docs/BENCHMARKS.md quotes).
# env: REPS (3), RANKS ("1 2"), VARIANT (soft|full), DEMCAL, PYTHON (python3 with numpy)
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
DEMCAL=${DEMCAL:-$ROOT/build/demcal}
PY=${PYTHON:-/usr/bin/python3}
PEERS=$ROOT/bench/peer/decks
JOB=$ROOT/examples/paper/S-Al.json
OUT=$ROOT/bench/out/engines
REPS=${REPS:-3}
RANKS=${RANKS:-"1 2"}
VARIANT=${VARIANT:-soft}

log() { echo "[peer_engines $(date +%H:%M:%S)] $*" >&2; }
die() { log "error: $*"; exit 1; }

[ -x "$DEMCAL" ] || die "$DEMCAL not found (build it first: cmake --build build --target demcal)"
if ! command -v liggghts > /dev/null || ! command -v lmp > /dev/null || ! command -v mpirun > /dev/null \
   || [ ! -x /usr/bin/time ]; then
  log "installing the peer engines (scripts/setup, DEMCAL_SETUP_BENCH=1)"
  DEMCAL_SETUP_BENCH=1 "$ROOT/scripts/setup" >&2
fi
case "$VARIANT" in soft) SCALE=0.01 ;; full) SCALE=1.0 ;; *) die "VARIANT must be soft or full" ;; esac
deck_dt() { awk '$1=="variable" && $2=="dt" && $3=="equal" {print $4}' "$1"; }  # a params deck's time step
DT=$(deck_dt "$PEERS/params_$VARIANT.lig")
DT_LMP=$(deck_dt "$PEERS/params_$VARIANT.lmp")
[ "$DT" = "$DT_LMP" ] || die "params_$VARIANT.lig and .lmp give different time steps ($DT, $DT_LMP)"
MPI=(mpirun --oversubscribe --bind-to none)
[ "$(id -u)" -ne 0 ] || MPI+=(--allow-run-as-root)

mkdir -p "$OUT"
rm -rf "${OUT:?}"/demcal_* "${OUT:?}"/liggghts_* "${OUT:?}"/lammps_*
[ -f "$OUT/tube.stl" ] || "$PY" "$PEERS/gen_tube_stl.py" "$OUT/tube.stl" >&2
for k in $(seq 1 "$REPS"); do
  if [ "$k" = 1 ]; then cp "$PEERS/init.data" "$OUT/init_1.data"
  else "$PY" "$PEERS/gen_init.py" "$OUT/init_$k.data" $((20240601 + k - 1)) > /dev/null; fi
done

# run ENGINE RANKS K: one simulation into $OUT/<engine>_r<ranks>_<k>/, timed by GNU time.
run() {
  local engine=$1 n=$2 k=$3 d=$OUT/$1_r$2_$3 cmd
  mkdir -p "$d"
  cp "$OUT/init_$k.data" "$d/init.data"
  case "$engine" in
    demcal)
      cmd=("$DEMCAL" simulate "$JOB" --out "$d" --threads "$n" --quiet
           --set "time.stiffness_scale=$SCALE" --set "time.dt_s=$DT"
           --set time.settle_min_s=0.8 --set time.settle_max_s=0.8
           --set container.lift_end_mm=80 --set time.rest_time_s=1.0
           --set interactions.lever_arm=effective_radius
           --set "initial_state={\"lammps_data\":\"$d/init.data\",\"species\":\"S\"}") ;;
    liggghts)
      cp "$PEERS/in.repose.lig" "$PEERS/params_$VARIANT.lig" "$OUT/tube.stl" "$d/"
      cmd=("${MPI[@]}" -np "$n" liggghts -in in.repose.lig -var variant "$VARIANT" -var tag run
           -var rolling cdt -log log.run -echo none) ;;
    lammps)
      cp "$PEERS/in.repose.lmp" "$PEERS/params_$VARIANT.lmp" "$d/"
      cmd=("${MPI[@]}" -np "$n" lmp -in in.repose.lmp -var variant "$VARIANT" -var tag run
           -log log.run -echo none) ;;
  esac
  log "$engine, $n thread(s)/rank(s), packing $k  [load $(cut -d' ' -f1-3 /proc/loadavg)]"
  ( cd "$d" && OMP_NUM_THREADS=1 /usr/bin/time -f "%e %U %S %M" -o time.txt "${cmd[@]}" > screen.txt 2>&1 ) \
    || die "$engine failed (see $d/screen.txt)"
  if [ "$engine" != demcal ]; then "$DEMCAL" measure "$d/final_run.dump" > "$d/result.json"; fi
  echo "${cmd[*]}" > "$d/command.txt"
  log "  wall $(cut -d' ' -f1 "$d/time.txt") s"
}

for k in $(seq 1 "$REPS"); do
  for n in $RANKS; do
    for engine in demcal liggghts lammps; do run "$engine" "$n" "$k"; done
  done
done
"$PY" "$ROOT/bench/peer_engines_summary.py" "$OUT" "$VARIANT" | tee "$OUT/summary.json"
