# janus-features-v10: v7's weights (janus-features-v7.pt) and training record with three inference-time keys,
# cell_context_weight (v8's, session 27), cell_half_mean_weight (v9's) and global_half_mean_weight
# (2026-12-24, session 28; docs/learning.md "The committed model").
format: janus-learned-features
format_version: 1
architecture: janus-fcn-v1
weights: janus-features-v7.pt
weights_id: 3934334:990f0cfdbb712576
input_width: 320
input_height: 240
mean: [0.48499999999999999, 0.45600000000000002, 0.40600000000000003]
std: [0.22900000000000001, 0.224, 0.22500000000000001]
widths: [16, 32, 96, 192]
channels: 256
stride: 16
global_dims: 384
global_head: facade_colour
global_tensor_weight: 0.5
colour_min_luminance: 0.23000000000000001
cell_context_weight: 0.050000000000000003
cell_half_mean_weight: 0.45000000000000001
global_half_mean_weight: 0.80000000000000004
global_widths: [16, 32, 64, 128]
training:
  janus_version: 0.1.0 (commit 4d3b38aade97+dirty)
  command: janus train features /work/data/train_a_s4 /work/data/train_b_s4 /work/data/train_c_s4 /work/data/train_d_s4 -o /work/scratch/s24/v7/v7.yaml --world scenes/train/train_a_s4.yaml --world scenes/train/train_b_s4.yaml --world scenes/train/train_c_s4.yaml --world scenes/train/train_d_s4.yaml --init-from models/janus-features-v5.yaml --init-from /work/scratch/s24/v7/kf8s4na.yaml --global-head facade_colour --global-dims 384 --global-tensor-weight 0.5 --colour-min-luminance 0.23 --global-only --global-weight 0 --attention-weight 1 --pairs 16 --min-correspondences 60 --steps 1 --lr 1e-12 --seed 31 --threads 2 --validate-every 0
  worlds: [scenes/train/train_a_s4.yaml, scenes/train/train_b_s4.yaml, scenes/train/train_c_s4.yaml, scenes/train/train_d_s4.yaml]
  steps: 1
  seconds: 2.5087383769999998
  seed: 31
  created: 2026-12-24T02:25:43Z
