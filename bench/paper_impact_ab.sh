#!/bin/bash
# The paper impact timed with two builds of the impact stage, side by side in one script: a ratio
# on one machine in one hour (docs/benchmarks.md). Needs the paper specimen and a calibration
# (make SCALE=paper calibration).
#   bench/paper_impact_ab.sh BASE_IMPACT_BIN NEW_IMPACT_BIN [max_time_s=40.0e-6] [rounds=2] [threads=2]
# Prints each run's wall time and cost record (phase times), and the ratio of the mean walls.
# BASE_ARGS / NEW_ARGS: extra stage options for one side, e.g. the parameters the base code had:
#   BASE_ARGS="--set impact.scene.neighbor_skin_diameters=0.2"
set -euo pipefail
base=${1:?usage: $0 BASE_IMPACT_BIN NEW_IMPACT_BIN [max_time_s] [rounds] [threads]}
new=${2:?usage: $0 BASE_IMPACT_BIN NEW_IMPACT_BIN [max_time_s] [rounds] [threads]}
max_time=${3:-40.0e-6}
rounds=${4:-2}
threads=${5:-2}
root=$(cd "$(dirname "$0")/.." && pwd)
data=${DATA:-$root/data/paper}
calibration=${CALIBRATION:-$data/calibration.h5}
for f in "$data/specimen_sphere.h5" "$calibration"; do
  [ -f "$f" ] || { echo "$0: $f is missing (make SCALE=paper calibration)" >&2; exit 1; }
done
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
export OMP_WAIT_POLICY=passive
declare -A total=([base]=0 [new]=0)
for round in $(seq 1 "$rounds"); do
  for which in base new; do
    bin=$base; extra=${BASE_ARGS:-}
    [ "$which" = new ] && bin=$new && extra=${NEW_ARGS:-}
    start=$(date +%s.%N)
    "$bin" --params "$root/params/particles.toml" --params "$root/params/impact.toml" \
      --scale "$root/params/scale/paper.toml" --threads "$threads" --specimen "$data/specimen_sphere.h5" \
      --calibration "$calibration" --speed 120 --realization 0 --weibull-shape 3 \
      --set "impact.scene.max_time_s=$max_time" $extra -o "$out/$which.h5" > "$out/$which.log" 2>&1
    wall=$(echo "$(date +%s.%N) - $start" | bc)
    total[$which]=$(echo "${total[$which]} + $wall" | bc)
    echo "$which round $round: wall $wall s; $(grep -h 'beams broken' "$out/$which.log" | head -1)"
    grep -h "cpu_s\|phase_" "$out/$which.h5.cost" | tr '\n' ' '; echo
  done
  same=yes  # the two codes' results, every group but /provenance
  for g in $(h5ls "$out/base.h5" | awk '$1 != "provenance" {print $1}'); do
    h5diff -q "$out/base.h5" "$out/new.h5" "/$g" "/$g" > /dev/null 2>&1 || same="no: /$g differs"
  done
  echo "round $round: results bit-identical outside /provenance: $same"
  rm -f "$out"/*.h5*
done
echo "ratio new/base of the mean wall: $(echo "scale=3; ${total[new]} / ${total[base]}" | bc)"
