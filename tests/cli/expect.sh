#!/usr/bin/env bash
# Runs a command and checks its exit code and its output (stdout + stderr together).
#
#   expect.sh [--touch FILE] [--absent PATH] RC PATTERN... -- COMMAND [ARG...]
#
# --touch FILE   create FILE (a regular file) first, e.g. to make "-o FILE/sub" unwritable
# --absent PATH  PATH must not exist afterwards (nothing was written)
# RC             the expected exit code
# PATTERN        extended regular expressions (grep -E) that must each match the output
set -u
touch_file="" absent=""
while [[ $# -gt 0 && $1 == --* ]]; do
  case $1 in
    --touch) touch_file=$2; shift 2 ;;
    --absent) absent=$2; shift 2 ;;
    *) echo "expect.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
expected_rc=$1
shift
patterns=()
while [[ $# -gt 0 && $1 != -- ]]; do
  patterns+=("$1")
  shift
done
[[ $# -gt 0 ]] || { echo "expect.sh: missing -- COMMAND" >&2; exit 2; }
shift
if [[ -n $touch_file ]]; then
  rm -rf "$touch_file"
  mkdir -p "$(dirname "$touch_file")"
  : > "$touch_file"
fi
[[ -z $absent ]] || rm -rf "$absent"

output=$("$@" 2>&1)
rc=$?
status=0
if [[ $rc -ne $expected_rc ]]; then
  echo "FAIL: exit code $rc, expected $expected_rc"
  status=1
fi
for p in "${patterns[@]}"; do
  if ! grep -Eq -- "$p" <<<"$output"; then
    echo "FAIL: output does not match: $p"
    status=1
  fi
done
if [[ -n $absent && -e $absent ]]; then
  echo "FAIL: $absent exists"
  status=1
fi
echo "---- command: $*"
echo "---- output:"
echo "$output"
exit $status
