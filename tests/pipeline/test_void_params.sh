#!/usr/bin/env bash
# Pipeline test: values that would void a result, or that used to be refused
# for the wrong cause. Each is refused at the tiny scale with exit 1, a message naming the file and
# the key, and no output file (no target, sidecar, checkpoint or temporary); the legitimate
# neighbours of some (a strong but resolvable damping) run. Also: a killed run's temporaries are
# removed by the next run of the same target, and the impact design is read by the validated reader.
# Usage: test_void_params.sh STAGE_BIN_DIR SOURCE_DIR
# shellcheck disable=SC2046,SC2034  # $(pack_args ...) splits into words on purpose (see pack_args);
# the case arrays are read by name (refused_cases)
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" void_params "${1:-}" "${2:-}"

impact_args() { echo --params "$P/particles.toml" --params "$P/impact.toml" --scale "$P/scale/tiny.toml" \
  --threads 1 --specimen "$TMP/sphere.h5" --calibration "$TMP/cal.h5" --speed 120 --realization 0 "$@"; }

# Good tiny artifacts to run the later stages on.
good_tiny_artifacts

echo "---- pack"
fresh_params; scale_value compaction.min_steps 9000
refused "compaction.min_steps above max_steps" 1 "tiny.toml|compaction.min_steps|max_steps = 8000" pack $(pack_args sphere)
# Each case: FILE SECTION KEY VALUE DESC NEEDLES (refused_cases), refused with exit status 1.
pack_values=(
  "$P/packing.toml" gas box_volume_factor 2.0001
  "gas.box_volume_factor 2.0001: the initial lattice overlaps" "packing.toml|gas.box_volume_factor|overlapping"
  "$P/packing.toml" gas speed_m_s 1e30
  "gas.speed_m_s 1e30: Hertz overlap above the radius" "packing.toml|gas.speed_m_s|Hertz"
  "$P/packing.toml" compaction acceleration_m_s2 1e30
  "compaction.acceleration_m_s2 1e30" "packing.toml|compaction.acceleration_m_s2|Hertz"
  "$P/packing.toml" compaction drag_rate_1_s 1e30
  "compaction.drag_rate_1_s 1e30: the drag the step cannot resolve" "packing.toml|compaction.drag_rate_1_s|drag"
)
refused_cases refused_with_value pack_values pack $(pack_args sphere)

echo "---- bond"
fresh_params; scale_value sphere.diameter_m 1.0
refused "a 1 m sphere carved from a 4 mm agglomerate" 1 "tiny.toml|bonding.sphere.diameter_m|farthest sphere" \
  bond $(bond_args sphere "$TMP/agg_sphere.h5")
fresh_params; scale_value sphere.diameter_m 1e-6
refused "a 1 um sphere carves nothing" 1 "tiny.toml|bonding.sphere.diameter_m|carves 0 spheres" \
  bond $(bond_args sphere "$TMP/agg_sphere.h5")
fresh_params; scale_value bar.size_m "[1.0, 1.5e-3, 3.0e-3]"
refused "a 1 m bar" 1 "tiny.toml|bonding.bar.size_m" bond $(bond_args bar "$TMP/agg_bar.h5")
refused_with_value "$P/bonding.toml" delaunay max_length_factor 0.1 \
  "max_length_factor 0.1 (no beam)" 1 "bonding.toml|delaunay.max_length_factor|>= 1" \
  bond $(bond_args sphere "$TMP/agg_sphere.h5")

echo "---- calibrate"
calibrate_values=(
  "$P/calibrate.toml" test mass_scale 1e-30
  "mass_scale 1e-30: a test without end" "calibrate.toml|test.mass_scale|steps"
  "$P/calibrate.toml" test dt_fraction 1e-12
  "dt_fraction 1e-12: a test without end" "calibrate.toml|test.dt_fraction|steps"
  "$P/calibrate.toml" test max_strain 1e-9
  "max_strain 1e-9: no record to fit" "calibrate.toml|test.max_strain|records"
  "$P/beams.toml" elastic diameter_m 1.0
  "a 1 m beam diameter on 0.5 mm beams" "beams.toml|elastic.diameter_m|mean beam length"
  "$P/particles.toml" spheres density_kg_m3 2000.0
  "a density the bar's spheres were not built with" "particles.toml|spheres.density_kg_m3|rebuild the specimen"
  "$P/calibrate.toml" targets youngs_modulus_Pa -1.0
  "a macroscopic E target <= 0" "calibrate.toml|targets.youngs_modulus_Pa"
  "$P/calibrate.toml" targets poisson_ratio 1.5
  "a macroscopic nu target 1.5" "calibrate.toml|targets.poisson_ratio"
)
refused_cases refused_with_value calibrate_values calibrate $(cal_args)

echo "---- impact"
fresh_params; set_value "$P/particles.toml" contacts damping_law '"tsuji"'; set_value "$P/particles.toml" contacts tsuji_normal 1e6
refused "Tsuji gamma_n 1e6: the damping sets the step" 1 "particles.toml|contacts.tsuji_normal|damping ratio" impact $(impact_args)
fresh_params; set_value "$P/particles.toml" contacts damping_law '"tsuji"'
set_value "$P/particles.toml" contacts tsuji_tangential 1e6
refused "Tsuji gamma_t 1e6" 1 "particles.toml|contacts.tsuji_tangential|tangential contact damping" impact $(impact_args)
impact_values=(
  "$P/particles.toml" contacts viscous_normal_1_s 1e9
  "viscous gamma_n 1e9 1/s (zeta 19 at dt 1e-8 s)" "particles.toml|contacts.viscous_normal_1_s"
  "$P/particles.toml" spheres density_kg_m3 1e308
  "density 1e308 against the specimen's masses" "particles.toml|spheres.density_kg_m3"
  "$P/impact.toml" recording series_interval_steps 1000000000
  "series_interval_steps 1e9: no series" "impact.toml|recording.series_interval_steps|rows"
  "$P/impact.toml" scene dt_s 1e-15
  "dt_s 1e-15: a run without end" "impact.toml|scene.dt_s|steps"
  "$P/impact.toml" scene dt_s 1e-6
  "dt_s 1e-6: unstable" "impact.toml|scene.dt_s|unstable time step"
  "$P/particles.toml" plate youngs_modulus_Pa 1e-300
  "plate E 1e-300: the overlap, not the beams" "particles.toml|plate.youngs_modulus_Pa|Hertz"
  "$P/impact.toml" scene max_energy_balance_error 1e-6
  "an energy balance above the limit voids the run (no artifact, no checkpoint)"
  "impact.toml|scene.max_energy_balance_error|no artifact"
)
refused_cases refused_with_value impact_values impact $(impact_args)
# The legitimate neighbour: gamma_n = 1e6 1/s is zeta 0.02 at dt = 1e-8 s, which the step resolves.
fresh_params; set_value "$P/particles.toml" contacts viscous_normal_1_s 1e6
check "viscous gamma_n 1e6 1/s runs (the step resolves it)" quiet "$STAGES/fragsim-impact" $(impact_args) -o "$TMP/strong.h5"

echo "---- a killed run's temporaries"
fresh_params
mkdir -p "$TMP/tmps"
dead=999999  # above the default pid_max, so no live process
for f in x.h5.tmp.$dead x.h5.ckpt.tmp.$dead x.xmf.tmp.$dead x.h5.cost.tmp; do : > "$TMP/tmps/$f"; done
: > "$TMP/tmps/x.h5.tmp.$$"         # a live process's (this shell's): kept
: > "$TMP/tmps/other.h5.tmp.$dead"  # another target's: kept
check "pack of the same target runs" quiet "$STAGES/fragsim-pack" $(pack_args sphere) -o "$TMP/tmps/x.h5"
expect "it removed the four stale temporaries and kept the others ($(listing "$TMP/tmps"))" \
  [ "$(cd "$TMP/tmps" && ls | sort | tr '\n' ' ')" = "other.h5.tmp.$dead x.h5 x.h5.cost x.h5.tmp.$$ x.xmf " ]

echo "---- the design (fragsim-params --design)"
design() {  # DESC RC NEEDLES: runs the design reader on $P/impact.toml
  local desc=$1 want_rc=$2 needles=$3 rc=0
  "$STAGES/fragsim-params" --design --params "$P/impact.toml" -o "$TMP/design.mk" 2> "$TMP/design.err" || rc=$?
  echo "-- $desc"
  head -2 "$TMP/design.err" | sed 's/^/     stderr: /'
  expect "exit status $rc (want $want_rc)" [ "$rc" = "$want_rc" ]
  local needle
  IFS='|' read -r -a list <<< "$needles"
  for needle in "${list[@]}"; do expect "stderr names '$needle'" grep -qF -- "$needle" "$TMP/design.err"; done
  if [ "$want_rc" != 0 ]; then expect "no design.mk written" [ ! -e "$TMP/design.mk" ]; fi
}
fresh_params; set_value "$P/impact.toml" design realizations true
design "realizations = true" 1 "impact.toml|design.realizations|boolean"
fresh_params; set_value "$P/impact.toml" design speeds_m_s "[100.0, nan]"
design "a nan speed" 1 "impact.toml|design.speeds_m_s[1]|finite"
fresh_params; set_value "$P/impact.toml" design speeds_m_s "[100.0, 100.0]"
design "a duplicated speed" 1 "impact.toml|design.speeds_m_s|distinct"
fresh_params; sed -i '/^\[design\]/a speed_m_s = 3.0' "$P/impact.toml"
design "an unknown key in [design]" 1 "impact.toml|unknown key 'design.speed_m_s'|speeds_m_s"
fresh_params; printf '\x00\x01\x02 garbage' > "$P/impact.toml"
design "a garbage file" 1 "impact.toml|TOML"
expect "no Python traceback" bash -c "! grep -q Traceback '$TMP/design.err'"
fresh_params; set_value "$P/impact.toml" design speeds_m_s "[100.0, 100.0001, 1234567.8]"
set_value "$P/impact.toml" design weibull_shapes "[3.0, 3.0000001]"
design "close but distinct values" 0 "two_part_speed_m_s"
expect "speeds as distinct make words ($(grep SPEEDS "$TMP/design.mk"))" grep -qx 'SPEEDS := 100 100.0001 1234567.8' "$TMP/design.mk"
expect "shapes as distinct make words ($(grep SHAPES "$TMP/design.mk"))" grep -qx 'SHAPES := 3 3.0000001' "$TMP/design.mk"
expect "no two-part speed (120 is not a speed)" grep -qx 'TWO_PART_SPEED := ' "$TMP/design.mk"

finish
