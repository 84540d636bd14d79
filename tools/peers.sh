#!/usr/bin/env bash
# The paper's comparison on the same scenes, one table: ours (RGB + poses through the trained network),
# the RGB-only peer (NeuralRecon + sequential RANSAC: RANSAC on our own predicted finest-level occupied
# voxels) and the depth oracle (TSDF of the GT depth + sequential RANSAC), each scored by `uniplane eval`
# against the scenes' own planes_mesh.ply.
#   usage: tools/peers.sh UNIPLANE WEIGHTS SCENES_ROOT OUT
# SCENES_ROOT holds scene folders with depth and planes_mesh.ply (e.g. a training run's val_scenes/).
set -euo pipefail
if [ $# -ne 4 ]; then
  echo "usage: $0 UNIPLANE WEIGHTS SCENES_ROOT OUT" >&2
  exit 2
fi
uniplane=$1 weights=$2 scenes=$3 out=$4
mkdir -p "$out/ours" "$out/neuralrecon_ransac" "$out/depth_oracle"
for dir in "$scenes"/*/; do
  name=$(basename "$dir")
  [ -f "$dir/planes_mesh.ply" ] || continue
  echo "== $name" >&2
  "$uniplane" detect "$dir" -o "$out/ours/$name" --weights "$weights" > "$out/ours/$name.log"
  "$uniplane" baseline neuralrecon-ransac "$dir" -o "$out/neuralrecon_ransac/$name" --weights "$weights" \
    > "$out/neuralrecon_ransac/$name.log"
  "$uniplane" baseline ransac "$dir" --out "$out/depth_oracle/$name" > "$out/depth_oracle/$name.log"
done
for method in ours neuralrecon_ransac depth_oracle; do
  echo "## $method"
  "$uniplane" eval --pred-root "$out/$method" --gt-root "$scenes" --json "$out/$method.json"
done | tee "$out/table.txt"
