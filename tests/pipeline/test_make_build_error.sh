#!/usr/bin/env bash
# Pipeline test 5c: a failing build stops the DAG. The executables are nodes of the DAG
# (Makefile: `build`), so when `cmake --build` fails, make must fail before any stage runs with
# executables that may be stale. A build folder whose cache is unusable makes cmake --build fail
# for sure (the stage executables are links to those under test).
# Usage: test_make_build_error.sh STAGE_BIN_DIR SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" make_build_error "$@"

FAKE=$TMP/broken-build
mkdir -p "$FAKE/stages"
ln -s "$STAGES/fragsim-pack" "$FAKE/stages/fragsim-pack"
ln -s "$STAGES/fragsim-bond" "$FAKE/stages/fragsim-bond"
echo "this is not a CMake cache" > "$FAKE/CMakeCache.txt"
# shellcheck disable=SC2034  # BUILD is read by make_lib.sh
STAGES=$FAKE/stages BUILD=$FAKE
EXE_STAMP=$(exe_stamp)
source "$(dirname "${BASH_SOURCE[0]}")/make_lib.sh"

rc=0
(cmake --build "$FAKE" > "$TMP/cmake.log" 2>&1) || rc=$?
echo "     cmake --build on it: exit $rc: $(head -1 "$TMP/cmake.log")"
expect "cmake --build fails on this build folder (exit $rc)" [ $rc != 0 ]

rc=0
mk specimens > "$TMP/make.log" 2>&1 || rc=$?
cmds=$(stage_cmds "$TMP/make.log")
echo "     make specimens: exit $rc, stage commands run: '$cmds'"
expect "make specimens fails (exit $rc, want non-zero)" [ $rc != 0 ]
expect "and runs no stage (ran: '$cmds')" [ -z "$cmds" ]
expect "and makes no artifact ($(listing "$W/data" 2> /dev/null || true))" \
  bash -c '! ls "$1"/tiny/*.h5 > /dev/null 2>&1' _ "$W/data"

if [ "$FAILS" -gt 0 ]; then
  cat << 'EOF'
  note: the `build` recipe is `cmake --build ... | grep -v ... || true`: without pipefail the
        pipeline's status is grep's, and `|| true` hides even that, so a failed build goes on
        with whatever executables are there. E.g.
          @cmake --build $(BUILD) -j$(JOBS) > $(BUILD).build.log 2>&1 || { cat $(BUILD).build.log; exit 1; }
        or `set -o pipefail; cmake --build ... | grep -v ...; test $${PIPESTATUS[0]} = 0` (bash).
EOF
fi
finish
