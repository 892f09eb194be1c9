#!/usr/bin/env bash
# Runs one shipped scenario over several seeds and pools the filter's consistency (the check behind the figures in
# docs/evaluation.md): for each seed `liuw sim`, `liuw run` (full system, and w/o UWB with NOUWB=1), `liuw eval`
# (AvgErr at the control points, APE) and `liuw eval --scans` (consistency); then the consistency pooled over the
# seeds. The bag of each seed is deleted after its runs unless KEEP=1 (the default drive is 3.7 GB).
# Usage: bash scripts/eval-seeds.sh SCENARIO OUT_DIR SEED [SEED ...]   (liuw from LIUW=..., default build/apps/liuw)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
LIUW="${LIUW:-$ROOT/build/apps/liuw}"
[ $# -ge 3 ] || { echo "usage: $0 SCENARIO OUT_DIR SEED [SEED ...]" >&2; exit 2; }
scenario="$1" out="$2"
shift 2
mkdir -p "$out"
pool=()
for seed in "$@"; do
  d="$out/$(basename "$scenario" .yaml)_s$seed"
  "$LIUW" sim "$scenario" --seed "$seed" -o "$d/sim" -q 2>&1 | tail -n 1
  runs=(full)
  [ "${NOUWB:-0}" = "1" ] && runs+=(wo_uwb)
  for r in "${runs[@]}"; do
    flags=()
    [ "$r" = "wo_uwb" ] && flags=(--no-uwb)
    "$LIUW" run "$d/sim/data.bag" --out "$d/$r" -q "${flags[@]}" 2>&1 | tail -n 1
    points=()
    [ -s "$d/sim/control_points.csv" ] && points=(--points "$d/sim/control_points.csv")
    "$LIUW" eval "$d/$r/trajectory.tum" --gt "$d/sim/groundtruth.tum" "${points[@]}" --json > "$d/$r/eval.json"
    "$LIUW" eval --gt "$d/sim/groundtruth.tum" --scans "$d/$r/scans.csv" --json > "$d/$r/consistency.json"
    echo "seed $seed $r: $(cat "$d/$r/eval.json")"
  done
  pool+=(--scans "$d/full/scans.csv" --gt "$d/sim/groundtruth.tum")
  [ "${KEEP:-0}" = "1" ] || rm -f "$d/sim/data.bag"
done
echo "== consistency of the full system, pooled over seeds $*"
"$LIUW" eval "${pool[@]}"
