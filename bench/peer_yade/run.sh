#!/usr/bin/env bash
# Side by side: the SC-Al clump pile (845 spherical-cone seeds, 3 sub-spheres each, aluminium
# cylinder ID 54 mm lifted at 20 mm/s, G/100) in demcal and in Yade (bench/peer_yade/sc_pile.py).
# demcal runs first (1 thread); Yade then runs with demcal's time step (SC_DT) on 1 thread (-j1).
# Both final states are measured by `demcal measure` (one rule for both piles).
# Outputs: bench/out/yade/{demcal_sc,yade_sc}/, one JSON line on stdout (also summary.json).
#   env: DEMCAL (default build-dev/demcal), YADE (default yade), NICE (default 15),
#        REUSE=1 (skip both runs, only measure and summarise the outputs already there)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$ROOT"
DEMCAL=${DEMCAL:-$ROOT/build-dev/demcal}
YADE=${YADE:-yade}
NICE=${NICE:-15}
OUT=$ROOT/bench/out/yade
SHP=$OUT/shapes
log() { echo "[peer_yade $(date +%H:%M:%S)] $*" >&2; }
mkdir -p "$OUT"
"$DEMCAL" shapes --out "$SHP" >/dev/null

if [ "${REUSE:-0}" != 1 ]; then
log "demcal: SC-Al, stiffness_scale 0.01, 1 thread"
/usr/bin/time -f '%e' -o "$OUT/demcal_time.txt" nice -n "$NICE" "$DEMCAL" simulate examples/paper/SC-Al.json \
  --out "$OUT/demcal_sc" --set time.stiffness_scale=0.01 --threads 1 --quiet > "$OUT/demcal_sc.log"
DT=$(python3 -c "import json;print(repr(json.load(open('$OUT/demcal_sc/result.json'))['dt_s']))")

log "yade: same set-up, dt $DT s, 1 thread"
SC_OUT=$OUT/yade_sc SC_TEMPLATE=$SHP/spherical_cone.vtu SC_DT=$DT \
  /usr/bin/time -f '%e' -o "$OUT/yade_time.txt" nice -n "$NICE" "$YADE" -j1 -n -x bench/peer_yade/sc_pile.py \
  > "$OUT/yade_sc.log" 2>&1 || { tail -20 "$OUT/yade_sc.log" >&2; exit 1; }
fi

"$DEMCAL" measure "$OUT/demcal_sc/final.dump" > "$OUT/demcal_sc/measure.json"
"$DEMCAL" measure "$OUT/yade_sc/yade.dump" > "$OUT/yade_sc/measure.json"

python3 - "$OUT" <<'PY'
import json, sys
out = sys.argv[1]
keys = ['angle_deg', 'angle_x_deg', 'angle_y_deg', 'cone_angle_deg', 'pile_height_mm', 'pile_diameter_mm']
def run(meas, res, proc, extra):
    m = json.load(open(meas)); r = json.load(open(res))
    d = {k: round(m[k], 3) for k in keys if k in m}
    d.update({'dt_s': r['dt_s'], 'steps': r['steps'], 'simulated_s': round(r['simulated_s'], 4),
              'wall_s': round(r['wall_s'], 2), 'process_wall_s': float(open(proc).read().split()[-1]),
              'n_sub_spheres': r['n_sub_spheres'], 'sub_sphere_steps_per_s': round(r['sub_sphere_steps_per_s'])})
    d.update({k: r[k] for k in extra if k in r})
    return d
dem = run(f'{out}/demcal_sc/measure.json', f'{out}/demcal_sc/result.json', f'{out}/demcal_time.txt', ['settled'])
yad = run(f'{out}/yade_sc/measure.json', f'{out}/yade_sc/yade_result.json', f'{out}/yade_time.txt', ['end', 'v_max_end_mm_s', 'dt_over_T_R'])
s = {'case': 'SC-Al G/100', 'demcal': dem, 'yade': yad,
     'throughput_ratio_demcal_over_yade': round(dem['sub_sphere_steps_per_s'] / yad['sub_sphere_steps_per_s'], 3),
     'loadavg': open('/proc/loadavg').read().split()[:3]}
line = json.dumps(s)
open(f'{out}/summary.json', 'w').write(line + '\n')
print(line)
PY
