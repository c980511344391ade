#!/usr/bin/env bash
# Pipeline test: `make SCALE=tiny fit` from clean in a scratch DATA_ROOT runs pack, bond,
# calibrate, impact, label and fit. Checks: the fragments artifact against its impact (the
# labelling recomputed here from the impact's intact beams; particle counts add to N, masses to
# M_tot; per-fragment sums; summary and M2/M1 of SPEC §5.8), units, content hash and sidecar; its
# /cracks group (SPEC §5.4) recomputed from the impact's breaks (exclusions, times, exact pair
# counts by angular separation, g, mode powers, the spacing rule); its /run_length group (the
# fragments counting only the beams broken by each cut-off, recomputed from the impact's break
# events; the run-length table of pipeline/report/runlength.py on a scan); the fit artifact (inputs,
# regimes, F(m) a probability density, statuses, the crack spacing over realizations); the macro
# file (pipeline/report/results.py) parses and holds every macro docs/artifacts.md lists; --prefix prefixes every name
# (and LaTeX loads both files side by side, when pdflatex is there), a bad prefix is refused; a
# second make runs nothing; touching params/analysis.toml reruns exactly label and fit; a removed
# results.tex reruns only results.py; `make figures paper` then makes figures 2-11 and the report (after
# the verify step), and a second one runs nothing.
# Usage: test_label_fit.sh STAGE_BIN_DIR SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" label_fit "$@"
source "$(dirname "${BASH_SOURCE[0]}")/make_lib.sh"

for exe in fragsim-label fragsim-fit fragsim-impact fragsim-calibrate; do
  [ -x "$STAGES/$exe" ] || { echo "FAIL: $TEST_NAME: no executable $STAGES/$exe"; exit 1; }
done
# the analysis stages run, sorted: "fit,label" (one label per impact of the tiny design)
analysis_cmds() { sed -nE 's/.*fragsim-(label|fit) --params.*/\1/p' "$1" | sort | tr '\n' ',' | sed 's/,$//'; }
all_cmds() { grep -cE 'fragsim-(pack|bond|calibrate|impact|label|fit) --params' "$1" || true; }

make_from_clean fit "$TMP/make1.log"
expect "it ran label and fit ($(analysis_cmds "$TMP/make1.log"))" [ "$(analysis_cmds "$TMP/make1.log")" = "fit,label" ]

echo "-- the artifacts"
# checks/label_fit_checks.py; /cracks of a fragments artifact recomputed from its impact by
# checks/cracks_ref.py (docs/artifacts.md, fragsim.fragments)
if "$PY" "$SRC/tests/pipeline/checks/label_fit_checks.py" "$CHECKS" "$DATA" > "$TMP/checks.log" 2>&1; then
  echo "  ok: fragments, fit and macro file ($(grep -c 'ok:' "$TMP/checks.log") checks)"
else
  sed 's/^/  /' "$TMP/checks.log" | grep -v '  ok:'
  echo "  FAIL: fragments, fit and macro file"
  FAILS=$((FAILS + 1))
fi
[ "${VERBOSE:-0}" = 1 ] && cat "$TMP/checks.log"

echo "-- make fit again: nothing to do"
rc=0
mk fit > "$TMP/make2.log" 2>&1 || rc=$?
expect "exits 0 (got $rc) and runs no stage ($(all_cmds "$TMP/make2.log") commands)" [ $rc = 0 -a "$(all_cmds "$TMP/make2.log")" = 0 ]

cp -p "$W/params/analysis.toml" "$TMP/analysis.toml.orig"
echo "-- touch params/analysis.toml (contents unchanged): nothing reruns"
bump "$W/params/analysis.toml"
rc=0
mk fit > "$TMP/make3.log" 2>&1 || rc=$?
expect "exits 0 (got $rc), ran $(all_cmds "$TMP/make3.log") commands" [ $rc = 0 -a "$(all_cmds "$TMP/make3.log")" = 0 ]

# fit_case WHAT SED_EXPR EXPECTED_ANALYSIS_COMMANDS: edit analysis.toml, make fit, compare (nothing upstream).
fit_case() {
  echo "-- $1"
  edit "$W/params/analysis.toml" "$2"
  local rc=0 want_count
  want_count=$(echo "$3" | tr ',' '\n' | grep -c .)
  mk fit > "$TMP/make3.log" 2>&1 || rc=$?
  expect "exits 0 (got $rc), ran '$(analysis_cmds "$TMP/make3.log")' of $(all_cmds "$TMP/make3.log") commands" \
    [ $rc = 0 -a "$(analysis_cmds "$TMP/make3.log")" = "$3" -a "$(all_cmds "$TMP/make3.log")" = "$want_count" ]
}
fit_case "edit analysis.bootstrap.resamples (fit reads it, label does not): fit reruns alone" \
  's/^resamples = 1000/resamples = 900/' fit
fit_case "edit analysis.cracks.theta_bins (label's section): label and fit rerun, nothing upstream" \
  's/^theta_bins = 36 /theta_bins = 30 /' fit,label
fit_case "edit analysis.run_length.times_contact_times (label's section): label and fit rerun, nothing upstream" \
  's/^times_contact_times = \[0.5, 1.0, 2.0, 4.0\]/times_contact_times = [0.5, 1.0, 3.0]/' fit,label

echo "-- a second realization in the design (the tiny scale's [impact] design.realizations 1 -> 2):"
echo "   make impacts runs the new impact only"
impact_r0="$(stat -c '%i %.9Y' "$DATA/impact/v120/r0.h5")"
edit "$W/params/scale/tiny.toml" 's/^design.realizations = 1/design.realizations = 2/'
rc=0
mk impacts > "$TMP/make_design.log" 2>&1 || rc=$?
ran=$(grep -oE 'fragsim-(pack|bond|calibrate|impact|label|fit) --params.*--realization [0-9]+' "$TMP/make_design.log" |
  sed -E 's/^fragsim-([a-z]+) .*--speed ([0-9.]+) --realization ([0-9]+)/\1 v\2 r\3/' | tr '\n' ',' | sed 's/,$//')
expect "exits 0 (got $rc) after one impact, realization 1 (ran: '$ran')" [ $rc = 0 -a "$ran" = "impact v120 r1" ]
expect "the realization-0 impact was not rewritten" [ "$(stat -c '%i %.9Y' "$DATA/impact/v120/r0.h5")" = "$impact_r0" ]
expect "the new impact exists" [ -s "$DATA/impact/v120/r1.h5" ]
edit "$W/params/scale/tiny.toml" 's/^design.realizations = 2/design.realizations = 1/'
rm -f "$DATA/impact/v120/r1.h5" "$DATA/impact/v120/r1.h5.cost"
cp "$TMP/analysis.toml.orig" "$W/params/analysis.toml"  # back to the original values, and
mk fit > /dev/null 2>&1 || true                          # their fit, for the checks below

echo "-- remove results.tex: results.py remakes it alone (no stage)"
rm -f "$DATA/results.tex"
rc=0
mk fit > "$TMP/make4.log" 2>&1 || rc=$?
expect "exits 0 (got $rc), ran '$(analysis_cmds "$TMP/make4.log")', results.tex back" \
  [ $rc = 0 -a "$(analysis_cmds "$TMP/make4.log")" = "" -a -s "$DATA/results.tex" ]
expect "no temporary files left ($(cd "$DATA" && find . -name '*.tmp.*' | tr '\n' ' '))" \
  [ -z "$(find "$DATA" -name '*.tmp.*')" ]

echo "-- a scan by hand: speeds 10 (no fragmentation), 160, 240 m/s, 2 realizations each"
# The tiny design has one impact, too few fragments for any fit: here label and fit also meet
# several speeds and realizations (bootstrap, v_th, a speed left whole), with the fit's data
# thresholds (and the crack thresholds, so that the tiny sphere's few breaks give some defined
# crack spacings) lowered for the tiny sphere in a params copy.
S=$TMP/scan
mkdir -p "$S"
P=$W/params
sed -e 's/^min_fragments = .*/min_fragments = 5/' -e 's/^max_mass = .*/max_mass = 0.3/' \
  -e 's/^resamples = .*/resamples = 200/' -e 's/^min_realizations = .*/min_realizations = 2/' \
  -e 's/^min_breaks = .*/min_breaks = 20/' -e 's/^peak_prominence = .*/peak_prominence = 2.0/' \
  "$P/analysis.toml" > "$S/analysis.toml"
ins=()
for v in 10 160 240; do
  for r in 0 1; do
    quiet timeout 300 "$STAGES/fragsim-impact" --params "$P/particles.toml" --params "$P/impact.toml" \
      --scale "$P/scale/tiny.toml" --threads 1 --specimen "$DATA/specimen_sphere.h5" \
      --calibration "$DATA/calibration.h5" --speed $v --realization $r -o "$S/impact_v${v}_r$r.h5" &&
      quiet "$STAGES/fragsim-label" --params "$S/analysis.toml" --in "$S/impact_v${v}_r$r.h5" \
        -o "$S/frag_v${v}_r$r.h5" ||
      fail_scan=1
    ins+=(--in "$S/frag_v${v}_r$r.h5")
  done
done
expect "six impacts labelled" [ -z "${fail_scan:-}" ]
# (no --scale: a scale file's sections must have base files beside the --params ones)
FIT=("$STAGES/fragsim-fit" --params "$S/analysis.toml")
RESULTS=("$PY" "$SRC/pipeline/report/results.py")  # the macro file from a fit artifact
expect "fit on the scan" quiet "${FIT[@]}" "${ins[@]}" -o "$S/fit.h5"
expect "its macros" quiet "${RESULTS[@]}" --out "$S/results.tex" "$S/fit.h5"
# the same inputs in reverse order
rev=()
for ((k = ${#ins[@]} - 1; k >= 1; k -= 2)); do rev+=(--in "${ins[$k]}"); done
expect "fit on the reversed inputs" quiet "${FIT[@]}" "${rev[@]}" -o "$S/fit_rev.h5"
expect "its macros" quiet "${RESULTS[@]}" --out "$S/results_rev.tex" "$S/fit_rev.h5"
expect "results.py --prefix Wk" quiet "${RESULTS[@]}" --prefix Wk --out "$S/results_Wk.tex" "$S/fit.h5"
if PYTHONPATH="$(dirname "$CHECKS")" "$PY" "$SRC/tests/pipeline/checks/label_fit_scan.py" "$S" > "$TMP/scan.log" 2>&1; then
  sed 's/^/  /' "$TMP/scan.log"
else
  sed 's/^/  /' "$TMP/scan.log"
  echo "  FAIL: the scan's fit"
  FAILS=$((FAILS + 1))
fi

echo "-- the run-length table (pipeline/report/runlength.py) on the scan"
RL=("$PY" -B "$W/pipeline/report/runlength.py")
scan_frags=()
for v in 10 160 240; do for r in 0 1; do scan_frags+=("$S/frag_v${v}_r$r.h5"); done; done
expect "runlength.py on the six fragments artifacts" quiet "${RL[@]}" --out "$S/runlength.tex" --markdown "$S/runlength.md" \
  "${scan_frags[@]}"
if PYTHONPATH="$(dirname "$CHECKS")" "$PY" "$SRC/tests/pipeline/checks/runlength_check.py" "$S" "$W/pipeline/report" > "$TMP/runlength.log" 2>&1; then
  sed 's/^/  /' "$TMP/runlength.log"
else
  sed 's/^/  /' "$TMP/runlength.log"
  echo "  FAIL: the run-length table"
  FAILS=$((FAILS + 1))
fi
mkdir -p "$S/other_cutoffs"
sed 's/^times_contact_times = \[0.5, 1.0, 2.0, 4.0\]/times_contact_times = [1.0]/' "$S/analysis.toml" > "$S/other_cutoffs/analysis.toml"
expect "label with other [run_length] cut-offs ([1.0])" quiet "$STAGES/fragsim-label" \
  --params "$S/other_cutoffs/analysis.toml" --in "$S/impact_v160_r0.h5" -o "$S/frag_cutoffs.h5"
rc=0
"${RL[@]}" --out "$S/bad_rl.tex" "$S/frag_v160_r1.h5" "$S/frag_cutoffs.h5" > "$TMP/rl_bad.log" 2>&1 || rc=$?
expect "runlength.py refuses fragments labelled with other cut-offs (exit $rc: $(grep -m1 error "$TMP/rl_bad.log" | cut -c1-120))" \
  bash -c "[ $rc != 0 ] && [ ! -e '$S/bad_rl.tex' ] && grep -q 'same parameters' '$TMP/rl_bad.log'"

# LaTeX takes both macro files side by side (no clash), and their values print.
if command -v pdflatex > /dev/null; then
  cat > "$S/both.tex" << 'TEXEOF'
\documentclass{article}
\input{results.tex}
\input{results_Wk.tex}
\begin{document}
\fsScale{} \Wkfsv{crackSpacingPM}{160} \fsv{crackSpacingPM}{160} \vth{} \Wkvth{} \Wkfsv{largestPM}{near}
\end{document}
TEXEOF
  rc=0
  (cd "$S" && timeout 120 pdflatex -interaction=nonstopmode -halt-on-error both.tex) > "$TMP/latex.log" 2>&1 || rc=$?
  # (a name defined by both files would stop it: "Command ... already defined")
  expect "pdflatex loads results.tex and results_Wk.tex together (exit $rc, $(grep -m1 '^!' "$TMP/latex.log" || echo 'no error'))" \
    [ $rc = 0 ]
else
  echo "  (no pdflatex: the two macro files are not loaded by LaTeX here)"
fi

echo "-- refusals: wrong artifacts, bad parameters"
# refused DESC OUT CMD...: CMD exits 1, leaves no OUT, and its message names what is wrong ($PATTERN)
refused() {
  local desc=$1 out=$2 pattern=$3 rc=0
  shift 3
  local ok=0
  "$@" > "$TMP/refused.log" 2>&1 || rc=$?
  [ $rc = 1 ] && [ ! -e "$out" ] && grep -q -- "$pattern" "$TMP/refused.log" && ok=1
  expect "$desc: exit $rc, no output, message: $(grep -m1 error "$TMP/refused.log" | cut -c1-160)" [ $ok = 1 ]
}
refused "label given a fragments artifact" "$S/bad.h5" "fragsim.fragments" \
  "$STAGES/fragsim-label" --params "$S/analysis.toml" --in "$S/frag_v160_r0.h5" -o "$S/bad.h5"
refused "fit given an impact artifact" "$S/bad.h5" "fragsim.impact" \
  "${FIT[@]}" --in "$S/impact_v160_r0.h5" -o "$S/bad.h5"
mkdir -p "$S/bad_bins" "$S/bad_start" "$S/bad_rule"  # (a file's section is its name)
sed 's/^per_decade = .*/per_decade = 0/' "$S/analysis.toml" > "$S/bad_bins/analysis.toml"
refused "fit with bins.per_decade = 0" "$S/bad.h5" "per_decade" \
  "$STAGES/fragsim-fit" --params "$S/bad_bins/analysis.toml" --in "$S/frag_v160_r0.h5" -o "$S/bad.h5"
sed 's/^m_o_start = .*/m_o_start = 100.0/' "$S/analysis.toml" > "$S/bad_start/analysis.toml"
refused "fit with m_o_start outside m_o_limits" "$S/bad.h5" "m_o_limits" \
  "$STAGES/fragsim-fit" --params "$S/bad_start/analysis.toml" --in "$S/frag_v160_r0.h5" -o "$S/bad.h5"
sed 's/^vth_rule = .*/vth_rule = "median"/' "$S/analysis.toml" > "$S/bad_rule/analysis.toml"
refused "fit with an unknown vth_rule" "$S/bad.h5" "vth_rule" \
  "$STAGES/fragsim-fit" --params "$S/bad_rule/analysis.toml" --in "$S/frag_v160_r0.h5" -o "$S/bad.h5"
# the study's definitions: range-checked, the file and key named; a two-part speed not in the scan
for bad in 's/^onset_level = .*/onset_level = 1.0/:regimes.onset_level' 's/^split_mass = .*/split_mass = 0.0/:two_part.split_mass' \
           's/^large_size_range = .*/large_size_range = [0.5, 0.3]/:q3.large_size_range'; do
  mkdir -p "$S/bad_${bad##*:}"
  sed "${bad%%:*}" "$S/analysis.toml" > "$S/bad_${bad##*:}/analysis.toml"
  refused "fit with ${bad##*:} out of range" "$S/bad.h5" "bad_${bad##*:}/analysis.toml.*${bad##*:}" \
    "$STAGES/fragsim-fit" --params "$S/bad_${bad##*:}/analysis.toml" --in "$S/frag_v160_r0.h5" -o "$S/bad.h5"
done
refused "fit with --two-part-speed 170, not a speed of the scan" "$S/bad.h5" "two-part-speed 170" \
  "${FIT[@]}" --in "$S/frag_v160_r0.h5" --two-part-speed 170 -o "$S/bad.h5"
for prefix in k3 a_b "W k"; do
  refused "results.py with --prefix '$prefix'" "$S/bad.tex" "prefix" \
    "${RESULTS[@]}" --prefix "$prefix" --out "$S/bad.tex" "$S/fit.h5"
done
mkdir -p "$S/bad_smoothing" "$S/other_cracks"
sed 's/^peak_smoothing_deg = .*/peak_smoothing_deg = 0.0/' "$S/analysis.toml" > "$S/bad_smoothing/analysis.toml"
refused "label with cracks.peak_smoothing_deg = 0" "$S/bad.h5" "peak_smoothing_deg" \
  "$STAGES/fragsim-label" --params "$S/bad_smoothing/analysis.toml" --in "$S/impact_v160_r0.h5" -o "$S/bad.h5"
mkdir -p "$S/bad_cutoffs"
sed 's/^times_contact_times = \[0.5, 1.0, 2.0, 4.0\]/times_contact_times = [2.0, 1.0]/' "$S/analysis.toml" > "$S/bad_cutoffs/analysis.toml"
refused "label with run_length.times_contact_times = [2.0, 1.0]" "$S/bad.h5" "run_length.times_contact_times" \
  "$STAGES/fragsim-label" --params "$S/bad_cutoffs/analysis.toml" --in "$S/impact_v160_r0.h5" -o "$S/bad.h5"
sed 's/^theta_bins = .*/theta_bins = 18/' "$S/analysis.toml" > "$S/other_cracks/analysis.toml"
expect "label with other [cracks] (theta_bins = 18)" quiet "$STAGES/fragsim-label" --params "$S/other_cracks/analysis.toml" \
  --in "$S/impact_v160_r0.h5" -o "$S/frag_other.h5"
refused "fit given fragments labelled with other [cracks]" "$S/bad.h5" "other \[cracks\]" \
  "${FIT[@]}" --in "$S/frag_v160_r0.h5" --in "$S/frag_other.h5" -o "$S/bad.h5"


echo "-- make figures paper: every figure of SPEC §5 and the report, from the same DATA_ROOT"
rc=0
mk figures paper > "$TMP/make5.log" 2>&1 || rc=$?
expect "make figures paper exits 0 (got $rc)" [ $rc = 0 ]
[ $rc = 0 ] || tail -30 "$TMP/make5.log" | sed 's/^/     /'
missing=""
for fig in fig02_stress_strain fig03_wave_energy fig04_early_damage fig05_meridional_cracks fig06_cone \
           fig07_secondary_cracks fig08_crack_patterns fig09_regimes fig10_mass_size fig11_disorder; do
  [ "$(head -c 5 "$DATA/figures/$fig.pdf" 2> /dev/null)" = "%PDF-" ] || missing="$missing $fig.pdf"
  head -c 8 "$DATA/figures/$fig.png" 2> /dev/null | od -An -tx1 | grep -q "89 50 4e 47" || missing="$missing $fig.png"
done
expect "figures 2-11, each a PDF and a PNG (missing:${missing:- none})" [ -z "$missing" ]
expect "the provenance chain was verified before the report" grep -q "^verify: ok" "$TMP/make5.log"
expect "the report is a PDF" [ "$(head -c 5 "$DATA/report/fragsim_report.pdf" 2> /dev/null)" = "%PDF-" ]
expect "no undefined reference or citation in the report's log" \
  bash -c "! grep -qiE 'undefined (reference|citation)|There were undefined' '$DATA/report/fragsim_report.log'"
rc=0
mk figures paper > "$TMP/make6.log" 2>&1 || rc=$?
ran=$(grep -cE 'pipeline/(figures|report)/|latexmk|fragsim-(verify|pack|bond|calibrate|impact|label|fit) ' "$TMP/make6.log" || true)
expect "make figures paper again exits 0 (got $rc) and runs nothing ($ran commands)" [ $rc = 0 -a "$ran" = 0 ]

finish
