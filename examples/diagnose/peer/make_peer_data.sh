#!/usr/bin/env bash
# A measured data set made by another engine: the sphere experiments of a synth job
# (default examples/diagnose/synth-wall.json) piled in LIGGGHTS-PUBLIC 3.8 with the job's
# hidden effect switched on, each final pile measured by `demcal measure`.
#
#   examples/diagnose/peer/make_peer_data.sh [SYNTH_JOB]      (about 2 minutes on 2 cores)
#
# writes examples/diagnose/data-peer.json (the data set; nothing in it names the effect) and
# examples/diagnose/peer/hidden.json (what was hidden, its value, and every run's numbers);
# with a SYNTH_JOB named, DATA= and HIDDEN= must say where to write instead.
# One pile at a time, each with nice -n 10; the runs' folders are kept under WORK
# (default: a temporary folder, removed at the end unless KEEP=1).
#
# env: DEMCAL (default build/demcal), LIGGGHTS (default liggghts), PYTHON (default python3),
#      WORK, KEEP=1, DATA (default examples/diagnose/data-peer.json),
#      HIDDEN (default examples/diagnose/peer/hidden.json)
# needs: liggghts (Debian package `liggghts`), GNU date, awk, python3 (standard library only).
# README.md in this folder lists every difference from demcal's own runs.
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/../../.." && pwd)"
JOB=${1:-$ROOT/examples/diagnose/synth-wall.json}
if [ $# -gt 0 ] && { [ -z "${DATA:-}" ] || [ -z "${HIDDEN:-}" ]; }; then
  echo "make_peer_data.sh: with a synth job of your own, set DATA= and HIDDEN= (the defaults are the committed files)" >&2
  exit 2
fi
DEMCAL=${DEMCAL:-$ROOT/build/demcal}
LIGGGHTS=${LIGGGHTS:-liggghts}
PY=${PYTHON:-python3}
DATA=${DATA:-$ROOT/examples/diagnose/data-peer.json}
HIDDEN=${HIDDEN:-$HERE/hidden.json}

since() { awk -v a="$1" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }'; }
log() { echo "[make_peer_data $(date +%H:%M:%S)] $*" >&2; }
die() { log "error: $*"; exit 1; }

[ -x "$DEMCAL" ] || die "$DEMCAL not found (build it: cmake --build build --target demcal)"
command -v "$LIGGGHTS" >/dev/null || die "$LIGGGHTS not on PATH (apt-get install liggghts)"
[ -f "$JOB" ] || die "no synth job $JOB"

if [ -n "${WORK:-}" ]; then
  mkdir -p "$WORK"
else
  WORK=$(mktemp -d)
  [ "${KEEP:-0}" = 1 ] || trap 'rm -rf "$WORK"' EXIT
fi
log "synth job $JOB; runs in $WORK"

# The tube of the data set's cylinders (54 mm inside, 300 mm high): the peer decks' mesh.
"$PY" "$ROOT/bench/peer/decks/gen_tube_stl.py" "$WORK/tube.stl" >&2

mapfile -t RUNS < <("$PY" "$HERE/peer_data.py" plan "$JOB" "$WORK")
start=$(date +%s.%N)
for d in "${RUNS[@]}"; do
  t0=$(date +%s.%N)
  ( cd "$d" && nice -n 10 "$LIGGGHTS" -in "$HERE/in.pile.lig" -var tube "$WORK/tube.stl" \
      -log log.lammps -echo none > screen.txt 2>&1 ) || die "LIGGGHTS failed in $d (see screen.txt)"
  grep '^RESULT ' "$d/log.lammps" | tail -1 > "$d/result.txt"
  [ -s "$d/result.txt" ] && [ -f "$d/final.dump" ] || die "no RESULT line or final dump in $d"
  nice -n 10 "$DEMCAL" measure "$d/final.dump" > "$d/measure.json" || die "demcal measure failed in $d"
  log "$(basename "$d"): $(cut -d' ' -f2- "$d/result.txt"); wall $(since "$t0") s"
done
"$PY" "$HERE/peer_data.py" collect "$JOB" "$WORK" "$DATA" "$HIDDEN"
log "wrote $DATA and $HIDDEN (${#RUNS[@]} piles, $(since "$start") s)"
