#!/usr/bin/env bash
# Builds the release preset and runs the 2D dam break, then says how to open the frames in
# ParaView. Until the CLI and the case exist, it runs the neighbour-search benchmark instead.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
root=$(pwd)

./scripts/install-deps.sh
cmake --preset release
cmake --build --preset release

cli=build/release/bin/unisph
case_file=cases/dam_break_2d.toml
out_dir=out/dam_break_2d
if [[ -x $cli && -f $case_file ]]; then
  "$cli" run "$case_file" -o "$out_dir"
  echo
  echo "Frames written under $root/$out_dir/"
  pvd=$out_dir/frames.pvd
  if [[ ! -f $pvd ]]; then
    pvd=$(find "$out_dir" -name '*.pvd' -print -quit 2>/dev/null || true)
  fi
  if [[ -n $pvd && -f $pvd ]]; then
    echo "Open them in ParaView:  paraview \"$root/$pvd\""
    echo "  (File > Open, choose $(basename "$pvd"), Apply, then press Play to step through time)"
  fi
  xmf=$(find "$out_dir" -name '*.xmf' -print -quit 2>/dev/null || true)
  if [[ -n $xmf ]]; then
    echo "HDF5 frames:            paraview \"$root/$xmf\"  (XDMF reader)"
  fi
  exit 0
fi

bench=build/release/bin/bench_neighbors
if [[ -x $bench ]]; then
  echo "run-example.sh: $cli or $case_file is not there yet; running the neighbour-search benchmark."
  exec "$bench"
fi
echo "run-example.sh: neither the CLI with $case_file nor $bench exists yet; nothing to run." >&2
exit 1
