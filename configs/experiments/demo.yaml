# The demo: the built-in procedural motion (configs/sim/builtin.yaml), no fusion, the
# triangulation baseline followed by the paper's ORPSM. scripts/demo.sh also runs it with
# --set fusion.type=orn_cross_view to show the effect of the fusion.
dataset: ../../data/builtin.h5
bone_lengths: dataset
fusion: {type: none}
pipeline:
  - {type: triangulate}
  - {type: orpsm}
outputs: {dir: ../../results/demo}
