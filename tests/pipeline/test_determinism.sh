#!/usr/bin/env bash
# Pipeline test 2: determinism. Same parameters and seed -> bit-identical datasets and
# equal content hashes (the creation time differs and is in no hash), with 1 or 2 threads; a
# different seed -> different artifacts.
# Usage: test_determinism.sh STAGE_BIN_DIR SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" determinism "$@"

# Each run writes into its own folder under the same relative names, so that the input path
# a specimen records (part of its content hash) is the same in every folder.
in_dir() { local d=$1; shift; mkdir -p "$d" && (cd "$d" && "$@"); }
A=agglomerate_sphere.h5
S=specimen_sphere.h5

echo "-- tiny sphere: pack and bond in run1/ and, 1 s later, in run2/ (1 thread); run3/ with 2 threads"
check "run1: pack" quiet in_dir "$TMP/run1" run_pack sphere $A
check "run1: bond" quiet in_dir "$TMP/run1" run_bond sphere $A $S
sleep 1.1  # created_utc has a resolution of 1 s
check "run2: pack" quiet in_dir "$TMP/run2" run_pack sphere $A
check "run2: bond" quiet in_dir "$TMP/run2" run_bond sphere $A $S
STAGE_THREADS=2 check "run3: pack --threads 2" quiet in_dir "$TMP/run3" run_pack sphere $A
STAGE_THREADS=2 check "run3: bond --threads 2" quiet in_dir "$TMP/run3" run_bond sphere $A $S
echo "-- run1 vs run2 (same command twice)"
py_check same "$TMP/run1/$A" "$TMP/run2/$A" --created-differs
py_check same "$TMP/run1/$S" "$TMP/run2/$S" --created-differs
echo "-- run1 vs run3 (--threads 1 vs --threads 2)"
py_check same "$TMP/run1/$A" "$TMP/run3/$A"
py_check same "$TMP/run1/$S" "$TMP/run3/$S"

# At tiny scale (250 spheres, ~1300 beams) every OpenMP loop stays serial: the engine splits a
# loop only from kMinParallelLoop = 2048 items (src/fragsim/engine/vec.hpp). This scale has
# 2500 spheres and ~11 000 beams in the agglomerate (~2 800 in the carved sphere), so --threads 2
# really splits the particle, contact and beam loops in pack, in bond's stiffening and rest check.
echo "-- 2500 spheres (above the OpenMP threshold): --threads 1 vs --threads 2"
scale_overlay "$TMP/parallel.toml" packing.gas.steps=50 packing.gas.box_volume_factor=2.5 \
  packing.compaction.min_steps=300 packing.compaction.max_steps=300 packing.sphere.count=2500 \
  bonding.stiffening.ramp_steps=100 bonding.stiffening.relax_steps=100 bonding.rest_check.steps=50 \
  bonding.sphere.diameter_m=5.0e-3
for t in 1 2; do
  export STAGE_SCALE="$TMP/parallel.toml" STAGE_THREADS=$t
  check "parallel scale: pack --threads $t" quiet in_dir "$TMP/par$t" run_pack sphere $A
  check "parallel scale: bond --threads $t" quiet in_dir "$TMP/par$t" run_bond sphere $A $S
  unset STAGE_SCALE STAGE_THREADS
done
py_check same "$TMP/par1/$A" "$TMP/par2/$A"
py_check same "$TMP/par1/$S" "$TMP/par2/$S"

echo "-- a different packing seed (scale file override of packing.sphere.seed = 99)"
sed '/^\[packing\]/a sphere.seed = 99' "$TINY" > "$TMP/seed99.toml"
STAGE_SCALE="$TMP/seed99.toml" check "seed 99: pack" quiet in_dir "$TMP/seed99" run_pack sphere $A
py_check differ "$TMP/run1/$A" "$TMP/seed99/$A"

echo "-- a different threshold seed (bonding.sphere.threshold_seed = 7): same positions, other thresholds"
sed '/^\[bonding\]/a sphere.threshold_seed = 7' "$TINY" > "$TMP/tseed7.toml"
STAGE_SCALE="$TMP/tseed7.toml" check "threshold seed 7: bond" quiet in_dir "$TMP/run1" run_bond sphere $A \
  specimen_tseed7.h5
py_check differ "$TMP/run1/$S" "$TMP/run1/specimen_tseed7.h5" --dataset beams/strain_threshold \
  --same particles/position_m beams/end_i beams/end_j beams/rest_length_m

# Not asserted: the specimen's content hash includes the input path exactly as given (docs:
# everything counts), so the same bond run with an absolute --in path gets another hash.
in_dir "$TMP/run1" run_bond sphere "$TMP/run1/$A" specimen_abs.h5 2> /dev/null || true
h_rel=$("$PY" "$CHECKS" attr "$TMP/run1/$S" provenance content_hash)
h_abs=$("$PY" "$CHECKS" attr "$TMP/run1/specimen_abs.h5" provenance content_hash 2> /dev/null || echo none)
echo "  info: specimen content hash with --in relative ${h_rel:0:12}..., absolute ${h_abs:0:12}..." \
  "($([ "$h_rel" = "$h_abs" ] && echo equal || echo 'differ: the recorded input path is hashed'))"

finish
