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
  echo "Frames written under $root/$out_dir/ (run log: $out_dir/log.txt, totals: $out_dir/summary.json)"
  pvd=$out_dir/frames.pvd
  if [[ -f $pvd ]]; then
    echo "Open them in ParaView, from $root:"
    echo "  paraview $pvd"
    echo "or start ParaView, File > Open, choose $root/$pvd, press Apply, then Play (the green"
    echo "arrow) to step through time; colour by 'velocity' or 'pressure', and the 'Point Gaussian'"
    echo "representation draws the particles as discs."
    if ! command -v paraview >/dev/null 2>&1; then
      echo "(ParaView is not installed here: sudo apt-get install paraview)"
    fi
  fi
  if [[ -f $out_dir/frames.xmf ]]; then
    echo "HDF5 frames: paraview $out_dir/frames.xmf  (XDMF reader)"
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
