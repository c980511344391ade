#!/usr/bin/env bash
# Pipeline test 5b: `make -n` tells what a make would run. With everything up to date it
# lists no stage command, nor after touching every parameter file; after an edited value it lists
# exactly the stages that read it and everything downstream (the phony `build` node's and the
# parameter stamps' own lines are left out by the filter); and a dry run rewrites no artifact.
# Usage: test_make_dryrun.sh STAGE_BIN_DIR SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" make_dryrun "$@"
source "$(dirname "${BASH_SOURCE[0]}")/make_lib.sh"

make_from_clean specimens "$TMP/make.log"
expect "four stage commands ($(stage_cmds "$TMP/make.log"))" \
  [ "$(stage_cmds "$TMP/make.log")" = "bond bar,bond sphere,pack bar,pack sphere" ]

# dry CASE EXPECTED: make -n specimens; the stage commands it lists must be EXPECTED.
dry() {
  local want=$2 rc=0 before after
  before=$(snapshot)
  mk -n specimens > "$TMP/dry.log" 2>&1 || rc=$?
  after=$(snapshot)
  local cmds
  cmds=$(stage_cmds "$TMP/dry.log")
  echo "-- $1: make -n specimens"
  expect "exits 0 (got $rc)" [ $rc = 0 ]
  expect "lists exactly '$want' (lists: '$cmds')" [ "$cmds" = "$want" ]
  expect "rewrites no artifact (rewrote: '$(rebuilt "$before" "$after")')" [ "$before" = "$after" ]
}
dry "everything up to date" ""
bump "$W"/params/*.toml "$W/params/scale/tiny.toml"
dry "after touching every parameter file (contents unchanged)" ""
edit "$W/params/bonding.toml" 's/^max_length_factor = 1.4 /max_length_factor = 1.45 /'
dry "after editing a value in params/bonding.toml" "bond bar,bond sphere"
mk specimens > /dev/null 2>&1 || true
edit "$W/params/beams.toml" 's/^strain_scale = 0.02 /strain_scale = 0.021 /'
dry "after editing a value in params/beams.toml (pack does not read it)" "bond bar,bond sphere"
mk specimens > /dev/null 2>&1 || true
edit "$W/params/packing.toml" 's/^acceleration_m_s2 = 2.0e4/acceleration_m_s2 = 2.1e4/'
dry "after editing a value in params/packing.toml" "bond bar,bond sphere,pack bar,pack sphere"

if [ "$FAILS" -gt 0 ]; then
  cat << 'EOF'
  note: GNU make -n/-q takes a target whose recipe "would run" as updated (NEW_MTIME) without
        running it. Every $(BIN)/fragsim-% depends on the phony `build`, so its `@:` recipe
        "would run" under -n and every artifact below it looks out of date. A `+` on that recipe
        (`+@:`, and on the `build` recipe, so that -n brings the executables up to date first)
        makes make run it under -n/-q too and re-stat the executable. The parameter stamps'
        recipes carry the same `+` (Makefile, param_stamp).
EOF
fi
finish
