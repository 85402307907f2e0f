# Judging a learned model with the measure of issue 12's targets, on a world that no model is
# trained on and no figure is reported on: the validation world scenes/train/val_long.yaml
# (seed 202, the paper world's length, 201 frames a traverse), rendered by the sweep itself.
# The grid is the paper presets' own (grid-similar / grid-different: d 5-100 m, l 1-24, top-20,
# sequences starting at the candidate, seq2single's global term g = 2, GT depth), which
# `janus oracle-bound` does not use; a
# change that gained on oracle-bound's grid gained little on this one and nothing on the unseen
# worlds (docs/learning.md, session 26). Compare models by seq2single's grid mean at 30 m per
# query in results.csv, never by the best cell alone. Run from the repository root:
#   ./janus sweep scenes/sweeps/validate-model.yaml
# and for another model, copy this file and change `model` and `output`.
name: validate-model
world: scenes/train/val_long.yaml
output: out/sweeps/validate-model
reference: {traverse: t0, camera: rear}
queries:
  - {traverse: t1, camera: front}
  - {traverse: t2, camera: front}
  - {traverse: t3, camera: front}
features: {type: learned, learned: {model: models/janus-features-v14.yaml}}
retrieval: learned
top_n: 20
sequence_anchor: start
global_weight: 2
methods: [seq2single, vlad_top1]
depth_sources: [{name: gt, type: gt}]
depth_threshold_m: [5, 10, 15, 20, 25, 30, 35, 40, 45, 50, 55, 60, 65, 70, 75, 80, 85, 90, 95, 100]
seq_len: [1, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24]
radius_m: 30
radii_m: [0, 5, 10, 15, 20, 25, 30, 35, 40, 45, 50, 55, 60]
qualitative: false
