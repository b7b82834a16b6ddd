#!/usr/bin/env bash
# Runs the validation cases at their full resolutions (cases/<case>.toml, not the _ci
# variants) for every formulation, with the checks of tests/validation asserting the gates of
# the specification (--level full), and writes the table of measured errors per case and
# method into docs/validation.md (between the validation:full markers).
#
#   scripts/validate-full.sh [-j THREADS] [-b BUILD_DIR] [-o RESULTS_DIR] [-m METHODS] [CASE...]
#
#   -j  OpenMP threads per run (default 1: the runs go one after the other; use the core
#       count on an otherwise idle machine)
#   -b  build tree with bin/unisph (default build/release; built with the release preset
#       when missing)
#   -o  where the runs and their result.json go (default build/validation-full); results of
#       earlier runs there stay in the table, so a subset can be rerun
#   -m  comma-separated methods (default iisph,dfsph,iisph-ric)
#   CASE: hydrostatic_2d hydrostatic_3d dam_break_2d dam_break_onset_2d taylor_green_2d taylor_green_stokes
#         poiseuille_2d lid_driven_cavity_2d elliptic_drop_2d lobovsky_2d lobovsky_3d (default: all)
#
# A missed gate does not stop the script; its exit code is 1 when any gate was missed or a
# run failed. Wall times on one core of the 2-core CI machine: docs/validation.md.
set -uo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
root=$(pwd)

threads=1
build=build/release
results=build/validation-full
methods=iisph,dfsph,iisph-ric
while getopts "j:b:o:m:h" opt; do
  case $opt in
    j) threads=$OPTARG ;;
    b) build=$OPTARG ;;
    o) results=$OPTARG ;;
    m) methods=$OPTARG ;;
    h) sed -n '2,22p' "$0"; exit 0 ;;
    *) exit 2 ;;
  esac
done
shift $((OPTIND - 1))

python=/usr/bin/python3
[[ -x $python ]] || python=python3
unisph="$root/$build/bin/unisph"
if [[ ! -x $unisph ]]; then
  cmake --preset release && cmake --build --preset release -j2 || exit 3
fi

# name | check | case file | extra check arguments
all_cases=(
  "hydrostatic_2d|hydrostatic|hydrostatic_2d.toml|"
  "hydrostatic_3d|hydrostatic|hydrostatic_3d.toml|"
  "dam_break_2d|dam_break|dam_break_2d.toml|"
  "dam_break_onset_2d|dam_break_onset|dam_break_onset_2d.toml|"
  "taylor_green_2d|taylor_green|taylor_green_2d.toml|"
  "taylor_green_stokes|taylor_green|taylor_green_2d.toml|--set block[0].taylor_green.amplitude=0.01"
  "poiseuille_2d|poiseuille|poiseuille_2d.toml|"
  "lid_driven_cavity_2d|cavity|lid_driven_cavity_2d.toml|"
  "elliptic_drop_2d|elliptic_drop|elliptic_drop_2d.toml|"
  "lobovsky_2d|lobovsky|lobovsky_2d.toml|"
  "lobovsky_3d|lobovsky|lobovsky_3d.toml|"
)
want=("$@")
mkdir -p "$results"
status=0
for entry in "${all_cases[@]}"; do
  IFS='|' read -r name check case extra <<<"$entry"
  if ((${#want[@]})) && [[ ! " ${want[*]} " == *" $name "* ]]; then continue; fi
  for method in ${methods//,/ }; do
    out="$results/$name.$method"
    echo "=== $name [$method] ($case, $threads thread(s))"
    rm -f "$out/result.json"
    # shellcheck disable=SC2086
    "$python" "tests/validation/check_$check.py" --unisph "$unisph" --case "cases/$case" --method "$method" \
      --out "$out" --json "$out/result.json" --threads "$threads" --level full $extra \
      >"$results/$name.$method.log" 2>&1
    rc=$?
    if [[ ! -f $out/result.json ]]; then  # the check itself broke: record that, not an old result
      mkdir -p "$out"
      printf '{"check": "%s", "method": "%s", "gates": [], "info": {"unisph_exit": "check crashed, see %s"}, "failed": true}\n' \
        "$check" "$method" "$results/$name.$method.log" >"$out/result.json"
    fi
    grep -E '^\[|^run: [0-9]|: [0-9]+ gates' "$results/$name.$method.log"
    ((rc == 0)) || status=1
  done
done

"$python" tests/validation/report.py --results "$results" --doc docs/validation.md --marker full \
  --note "Full resolutions (cases/<case>.toml), $threads OpenMP thread(s) per run; run [s] is the wall time of the simulation." \
  || status=3
exit "$status"
