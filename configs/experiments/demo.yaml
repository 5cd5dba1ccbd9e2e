# The demo: the built-in procedural motion (configs/sim/builtin.yaml), no fusion, the
# triangulation baseline. scripts/demo.sh also runs it with --set fusion.type=orn_cross_view.
dataset: data/builtin.h5
bone_lengths: dataset
fusion: {type: none}
pipeline:
  - {type: triangulate}
outputs: {dir: results/demo}
