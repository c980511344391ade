#!/usr/bin/env bash
# Pipeline test 1: pack -> bond at the tiny scale for the sphere and the bar, then the
# artifacts' contents, figures, units, provenance and XDMF sidecars (artifact_checks.py).
# Usage: test_smoke.sh STAGE_BIN_DIR SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" smoke "$@"

D=$TMP/tiny
mkdir -p "$D"
for shape in sphere bar; do
  echo "-- $shape: pack"
  t=$(date +%s%N)
  check "pack $shape exits 0" run_pack "$shape" "$D/agglomerate_$shape.h5" 2> "$TMP/pack_$shape.log"
  grep -v '%' "$TMP/pack_$shape.log" | sed 's/^/     /'
  echo "     (pack $shape: $((($(date +%s%N) - t) / 1000000)) ms)"
  echo "-- $shape: bond"
  t=$(date +%s%N)
  check "bond $shape exits 0" run_bond "$shape" "$D/agglomerate_$shape.h5" "$D/specimen_$shape.h5" \
    2> "$TMP/bond_$shape.log"
  grep -v '%' "$TMP/bond_$shape.log" | sed 's/^/     /'
  echo "     (bond $shape: $((($(date +%s%N) - t) / 1000000)) ms)"
done

echo "-- artifacts: $(listing "$D")"
expect "exactly the four artifacts, their sidecars and cost records, nothing else (no *.tmp.*)" \
  [ "$(listing "$D")" = "agglomerate_bar.h5 agglomerate_bar.h5.cost agglomerate_bar.xmf agglomerate_sphere.h5 agglomerate_sphere.h5.cost agglomerate_sphere.xmf specimen_bar.h5 specimen_bar.h5.cost specimen_bar.xmf specimen_sphere.h5 specimen_sphere.h5.cost specimen_sphere.xmf " ]
for a in agglomerate_sphere agglomerate_bar specimen_sphere specimen_bar; do
  stage=pack; case $a in specimen_*) stage=bond ;; esac
  expect "$a.h5.cost: stage \"$stage\", wall and CPU seconds >= 0, threads >= 1, the CPU model, peak memory > 0, phase times >= 0, with them the neighbour-list builds" \
    "$PY" -c 'import sys, tomllib; d = tomllib.load(open(sys.argv[1], "rb"))
required = {"stage", "wall_s", "cpu_s", "threads", "cpu_model", "peak_memory_MiB"}
phases = {k for k in d if k.startswith("phase_") and k.endswith("_s")}
builds = {"neighbor_builds"} if phases else set()
sys.exit(not (set(d) - phases - builds == required and all(d[k] >= 1 for k in builds) and d["stage"] == sys.argv[2] and min([d[k] for k in phases], default=0) >= 0
        and d["wall_s"] >= 0 and d["cpu_s"] >= 0 and d["threads"] >= 1 and d["cpu_model"] and d["peak_memory_MiB"] > 0))' "$D/$a.h5.cost" "$stage"
done

for shape in sphere bar; do
  echo "-- checks: agglomerate_$shape.h5"
  py_check agglomerate "$D/agglomerate_$shape.h5" --shape "$shape" --src "$SRC" --scale "$TINY"
  echo "-- checks: specimen_$shape.h5"
  py_check specimen "$D/specimen_$shape.h5" --agglomerate "$D/agglomerate_$shape.h5" --shape "$shape" \
    --src "$SRC" --scale "$TINY"
done

finish
