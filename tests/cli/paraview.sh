#!/usr/bin/env bash
# "Opens in ParaView": run a case with both frame formats, then ParaView's own readers
# (tests/io/check_paraview.py under pvpython) must read the .pvd and the .xmf with the
# fluid particle count and the arrays. Without pvpython this test FAILS (never skips).
#
#   paraview.sh UNISPH PYTHON pvpython=PVPYTHON CHECK_PARAVIEW OUT_DIR ARRAYS RUN_ARGUMENT...
# (pvpython= is never an empty argument, which CMake would drop, when pvpython is missing.)
# OUT_DIR must be absolute (ParaView's XDMF readers crash on relative paths). Positions are the
# points of the frames, not an array: check_paraview.py checks them (finite, equal across readers).
set -u
unisph=$1 python=$2 pvpython=${3#pvpython=} check=$4 out=$5 arrays=$6
shift 6
if [[ -z $pvpython || ! -x $pvpython ]]; then
  echo "FAIL: pvpython not found (UNISPH_PVPYTHON='$pvpython'): install python3-paraview." \
       "This test does not pass without ParaView."
  exit 1
fi
[[ $out == /* ]] || { echo "FAIL: OUT_DIR must be absolute"; exit 1; }
rm -rf "$out"
"$unisph" run "$@" --set 'output.formats=["vtk","hdf5"]' -o "$out" -q
rc=$?
[[ $rc -eq 0 ]] || { echo "FAIL: unisph run exited with $rc"; exit 1; }
n=$("$python" -c 'import json, sys; print(json.load(open(sys.argv[1]))["particles"]["fluid"])' "$out/summary.json")
"$pvpython" "$check" "$out/frames.pvd" "$out/frames.xmf" "$n" "$arrays"
