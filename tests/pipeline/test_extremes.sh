#!/usr/bin/env bash
# Pipeline test: the knobs at their extremes, on the tiny scale. Every case ends
# in a correct result (checked) or in a clear refusal (exit 1, the key named, no output file); none
# may hang, crash or write NaN. The README's table "Extremes" lists the cases and their outcomes.
# Usage: test_extremes.sh STAGE_BIN_DIR SOURCE_DIR
# shellcheck disable=SC2046  # $(impact_args ...) splits into words on purpose (see lib.sh)
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" extremes "${1:-}" "${2:-}"

impact_args() { echo --params "$P/particles.toml" --params "$P/impact.toml" --scale "$P/scale/tiny.toml" \
  --threads 1 --specimen "$TMP/sphere.h5" --calibration "$TMP/cal.h5" --realization 0 "$@"; }

# ran DESC OUT STAGE ARGS...: the stage must exit 0 and write OUT; its stderr is kept in OUT.log.
ran() {
  local desc=$1 out=$2 stage=$3 rc=0
  shift 3
  timeout 300 "$STAGES/fragsim-$stage" "$@" -o "$out" 2> "$out.log" || rc=$?
  echo "-- $desc"
  { grep -v '%' "$out.log" || true; } | { grep -E 'impact: (quiet|max_time)|calibrate: (converged|rate)' || true; } |
    sed 's/^/     /'
  expect "exit status $rc (want 0), wrote $(basename "$out")" [ "$rc" = 0 ] && [ -f "$out" ]
}
# impact_holds OUT CONDITION: every float dataset of the impact artifact is finite, and CONDITION
# (Python on its root attributes a, its series s and the Hertz contact time tc) holds.
impact_holds() {
  local file=$1 cond=$2
  "$PY" "$SRC/tests/pipeline/checks/impact_holds.py" "$file" "$cond"
}

good_tiny_artifacts
# The critical steps the stage reports for each integrator (printed with 6 digits).
critical() {
  local integrator=$1
  fresh_params; set_value "$P/impact.toml" scene integrator "\"$integrator\""
  set_value "$P/impact.toml" scene max_wall_time_s 1e-9  # stops after the probe: only the header is wanted
  # shellcheck disable=SC2046  # $(impact_args ...) splits into words on purpose
  critical_step "$STAGES/fragsim-impact" $(impact_args --speed 120) -o "$TMP/crit.h5"
}

echo "---- impact speed v_i"
fresh_params
refused "v_i = 1e-3 m/s: the contact outlasts the tiny scale's 60 us" 1 "tiny.toml|impact.scene.max_time_s|mid-contact" \
  impact $(impact_args --speed 1e-3)
fresh_params; scale_value scene.max_time_s 300.0e-6
ran "v_i = 1e-3 m/s with max_time_s = 300 us: runs until the sphere has left the plate" "$TMP/v0.001.h5" impact \
  $(impact_args --speed 1e-3)
check "  ends quiet after the Hertz contact time, nothing broken, off the plate" impact_holds "$TMP/v0.001.h5" \
  'a["end_reason"] == "quiet" and a["end_time_s"] > 0.9 * tc and int(a["n_broken"]) == 0'
fresh_params
ran "v_i = 1 m/s" "$TMP/v1.h5" impact $(impact_args --speed 1)
check "  ends quiet after the Hertz contact time, nothing broken" impact_holds "$TMP/v1.h5" \
  'a["end_reason"] == "quiet" and a["end_time_s"] > 0.9 * tc and int(a["n_broken"]) == 0'
ran "v_i = 400 m/s: the sphere shatters, fragments fly off (no domain: the neighbour grid grows)" "$TMP/v400.h5" \
  impact $(impact_args --speed 400)
check "  finite, most beams broken" impact_holds "$TMP/v400.h5" 'int(a["n_broken"]) > 0.5 * int(a["n_beams"])'
refused "v_i = 5000 m/s: Hertz overlap above a sphere's radius" 1 "--speed|5000|overlap" impact $(impact_args --speed 5000)

echo "---- time step, both integrators"
for integrator in verlet gear_pc6; do
  crit=$(critical $integrator)
  expect "$integrator: critical step read from the stage ($crit s)" [ -n "$crit" ]
  [ -n "$crit" ] || continue
  fresh_params; set_value "$P/impact.toml" scene integrator "\"$integrator\""
  set_value "$P/impact.toml" scene dt_s "$("$PY" -c "print(0.99 * $crit)")"
  ran "$integrator, dt = 0.99 x critical" "$TMP/dt099_$integrator.h5" impact $(impact_args --speed 120)
  # (a balance above max_energy_balance_error would have been refused: the run's success says it)
  # the step used is 0.99 of the critical step the artifact records (to the 6 digits read above)
  check "  finite, run at dt = 0.99 of its recorded critical step" impact_holds "$TMP/dt099_$integrator.h5" \
    'abs(a["dt_s"] / a["dt_critical_s"] - 0.99) < 1e-5'
  set_value "$P/impact.toml" scene dt_s "$("$PY" -c "print(1.01 * $crit)")"
  refused "$integrator, dt = 1.01 x critical" 1 "impact.toml|scene.dt_s|critical" impact $(impact_args --speed 120)
  set_value "$P/impact.toml" scene dt_s 1e-15
  refused "$integrator, dt = 1e-15 s: a run without end" 1 "impact.toml|scene.dt_s|steps" \
    impact $(impact_args --speed 120)
done
refused_with_value "$P/impact.toml" scene max_wall_time_s 1e-3 \
  "an estimated wall time above impact.scene.max_wall_time_s stops at once" 1 \
  "impact.toml|scene.max_wall_time_s|would take about|timed over the first 100" impact $(impact_args --speed 120)

echo "---- Weibull shape k (P6)"
fresh_params
refused "k = 1e-3: thresholds spanning hundreds of decades" 1 "--weibull-shape|0.001|0.1" \
  impact $(impact_args --speed 120 --weibull-shape 1e-3)
for k in 1 100 1e6; do
  ran "k = $k" "$TMP/k$k.h5" impact $(impact_args --speed 120 --weibull-shape $k)
  check "  finite, some beams broken" impact_holds "$TMP/k$k.h5" 'int(a["n_broken"]) > 0'
done

echo "---- plate modulus"
refused_with_value "$P/particles.toml" plate youngs_modulus_Pa 1.0 \
  "a 1 Pa plate: Hertz cannot hold any impact" 1 "particles.toml|plate.youngs_modulus_Pa|overlap" \
  impact $(impact_args --speed 120)
fresh_params; set_value "$P/particles.toml" plate youngs_modulus_Pa 1e13
ran "a 1e13 Pa plate" "$TMP/plate1e13.h5" impact $(impact_args --speed 120)
# E* = 1 / ((1 - nu^2)/E + (1 - nu_w^2)/E_w): a stiffer plate shortens the Hertz contact of the
# calibrated sphere against the default 70 GPa plate (the k = 1 run above, same speed and sphere)
tc_default=$("$PY" -c "import h5py; print(repr(float(h5py.File('$TMP/k1.h5', 'r').attrs['hertz_contact_time_closed_form_s'])))")
check "  finite, a shorter Hertz contact than on the 70 GPa plate ($tc_default s)" impact_holds "$TMP/plate1e13.h5" \
  "tc < $tc_default"
refused_with_value "$P/particles.toml" plate youngs_modulus_Pa 1e14 \
  "a 1e14 Pa plate (outside the range)" 1 "particles.toml|plate.youngs_modulus_Pa|1e+13" \
  impact $(impact_args --speed 120)

echo "---- mass scaling of the tensile test"
refused_with_value "$P/calibrate.toml" test mass_scale 1e-30 \
  "mass_scale 1e-30: a test without end" 1 "calibrate.toml|test.mass_scale|steps" calibrate $(cal_args)
refused_with_value "$P/calibrate.toml" test mass_scale 1e4 \
  "mass_scale 1e4: a dynamic test (waves 100 x slower), the loop cannot reach the targets" 1 \
  "calibration did not converge|missed|closest" calibrate $(cal_args)
fresh_params; set_value "$P/calibrate.toml" test mass_scale 10
ran "mass_scale 10" "$TMP/cal_ms10.h5" calibrate $(cal_args)
check "  its rate check recorded, E and nu within the targets" "$PY" -c "
import h5py, sys
f = h5py.File('$TMP/cal_ms10.h5', 'r'); m = f['macroscopic'].attrs
print('     E', m['youngs_modulus_Pa'], 'nu', m['poisson_ratio'], 'quasi-static', f['rate_check'].attrs['quasi_static'])
sys.exit(0 if abs(m['youngs_modulus_Pa'] - 7.4e9) <= 0.5e9 and abs(m['poisson_ratio'] - 0.2) <= 0.03 else 1)"

finish
