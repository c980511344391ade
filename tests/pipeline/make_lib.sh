# Shared by the make-driven pipeline tests (sourced after lib.sh).
#
# The tests run the project's own Makefile and pipeline/*.mk, copied byte for byte (cp -p) with
# params/ and paper/ into a scratch work tree, so that touching a parameter file there changes no mtime in
# the source tree (touching the real params/ would make every existing data/<scale>/ artifact,
# e.g. a running paper-scale reproduction, out of date for make). BUILD is the existing build
# folder of the stage executables under test (the Makefile's BIN is $(BUILD)/stages), so the
# Makefile's `build` node runs `cmake --build` on it, which is a no-op when it is up to date.

W=$TMP/work
mkdir -p "$W"
cp -p "$SRC/Makefile" "$W/"
cp -rp "$SRC/pipeline" "$SRC/params" "$SRC/paper" "$W/"
DATA=$W/data/tiny
ARTIFACTS=(agglomerate_sphere specimen_sphere agglomerate_bar specimen_bar)

if [ "$(basename "$STAGES")" != stages ]; then
  echo "FAIL: $TEST_NAME: the stage folder $STAGES is not <build>/stages, as the Makefile's BIN needs"
  exit 1
fi

# rebase_exe_stamp: after a make whose `build` node may legitimately rebuild the executables,
# take them as the ones under test.
rebase_exe_stamp() { EXE_STAMP=$(exe_stamp); }

# warm_up_build: `make build` once, untimed and unchecked, so that a build folder that is behind
# its sources (the `build` node runs cmake --build on every target: tests and benchmarks too) is
# brought up to date before the checks, whose makes then find it up to date.
warm_up_build() {
  local t0=$SECONDS rc=0
  timeout 1500 make -C "$W" --no-print-directory BUILD="$BUILD" SCALE=tiny DATA_ROOT="$W/data" JOBS=1 build \
    > "$TMP/warm_up.log" 2>&1 || rc=$?
  echo "-- make build (warm-up of $BUILD, not a check): exit $rc, $((SECONDS - t0)) s"
  rebase_exe_stamp
}

# mk [make args...]: make in the work tree at the tiny scale, 1 build job, 1 thread per stage.
mk() {
  timeout 600 make -C "$W" --no-print-directory BUILD="$BUILD" SCALE=tiny DATA_ROOT="$W/data" JOBS=1 THREADS=1 "$@"
}

# make_from_clean TARGET LOG: after the warm-up build, `make TARGET` in the fresh work tree with its
# output in LOG, checked to exit 0 (LOG's tail shown when not); the executables are then the ones
# under test.
make_from_clean() {
  local target=$1 log=$2 rc=0
  warm_up_build
  echo "-- make $target (from clean)"
  mk "$target" > "$log" 2>&1 || rc=$?
  expect "make $target exits 0 (got $rc)" [ $rc = 0 ]
  [ $rc = 0 ] || tail -30 "$log" | sed 's/^/     /'
  rebase_exe_stamp
}

# stage_cmds LOG: the stage commands make ran (or, with -n, would run), one "pack sphere" per
# line, sorted. The `build` node's own `test -x .../fragsim-pack` is no stage command.
stage_cmds() {
  sed -nE 's/.*fragsim-(pack|bond) --params.* --specimen (sphere|bar)( .*|$)/\1 \2/p' "$1" | sort | tr '\n' ',' |
    sed 's/,$//'
}

# snapshot: "name inode mtime" per artifact ("name missing" when absent); an artifact that was
# rebuilt has a new inode (the writer renames a new file onto it).
snapshot() {
  local a
  for a in "${ARTIFACTS[@]}"; do
    if [ -e "$DATA/$a.h5" ]; then echo "$a $(stat -c '%i %.9Y' "$DATA/$a.h5")"; else echo "$a missing"; fi
  done
}
# rebuilt BEFORE AFTER: the artifacts whose line changed, comma-separated, in ARTIFACTS order.
rebuilt() {
  { diff <(echo "$1") <(echo "$2") || true; } | sed -n 's/^> \([a-z_]*\) .*/\1/p' | tr '\n' ',' | sed 's/,$//'
}

# bump FILE...: a new mtime (contents unchanged), strictly later than any artifact's.
bump() {
  sleep 0.01
  touch "$@"
}
