#!/usr/bin/env bash
# End-to-end run: `unisph run` must exit 0, check_run.py must accept the output directory, and
# the resolved case must reload: `unisph check OUT/case.resolved.toml` exits 0 and prints
# exactly the resolved text.
#
#   run_case.sh UNISPH PYTHON OUT_DIR [CHECK_RUN_OPTION...] -- RUN_ARGUMENT...
set -u
unisph=$1 python=$2 out=$3
shift 3
check_args=()
while [[ $# -gt 0 && $1 != -- ]]; do
  check_args+=("$1")
  shift
done
shift
here=$(dirname "${BASH_SOURCE[0]}")
rm -rf "$out"

echo "---- unisph run $* -o $out"
"$unisph" run "$@" -o "$out"
rc=$?
[[ $rc -eq 0 ]] || { echo "FAIL: unisph run exited with $rc, expected 0"; exit 1; }

"$python" "$here/check_run.py" "$out" "${check_args[@]}" || exit 1

resolved=$("$unisph" check "$out/case.resolved.toml")
rc=$?
[[ $rc -eq 0 ]] || { echo "FAIL: unisph check of the resolved case exited with $rc"; exit 1; }
if [[ "$resolved" != "$(cat "$out/case.resolved.toml")" ]]; then
  echo "FAIL: unisph check $out/case.resolved.toml prints another text:"
  diff <(echo "$resolved") "$out/case.resolved.toml"
  exit 1
fi
grep -q "info: completed: " "$out/log.txt" || { echo "FAIL: log.txt has no completion line"; exit 1; }
echo "OK: run, outputs and the resolved case"
