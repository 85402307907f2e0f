# janus-features-v12: v10 (v7's weights, janus-features-v7.pt, and its three inference-time keys) with a cell VLAD
# of each image half (cell_vlad: 16 centres fitted by `janus train vlad` on scenes/train/fit_301-316 in 28 s;
# 2026-12-24, session 32). Dark images rank with it (cell_vlad_dark_scale 0.5), bright ones hardly (0.1).
# docs/learning.md "The committed model" says where every part comes from.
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
cell_vlad: janus-features-v12.vlad.bin
cell_vlad_id: 16384:dbeee5327dad5a8f
cell_vlad_clusters: 16
cell_vlad_temperature: 30
cell_vlad_scale: 0.10000000000000001
cell_vlad_dark_scale: 0.5
training:
  janus_version: 0.1.0 (commit 4d3b38aade97+dirty)
  command: janus train features /work/data/train_a_s4 /work/data/train_b_s4 /work/data/train_c_s4 /work/data/train_d_s4 -o /work/scratch/s24/v7/v7.yaml --world scenes/train/train_a_s4.yaml --world scenes/train/train_b_s4.yaml --world scenes/train/train_c_s4.yaml --world scenes/train/train_d_s4.yaml --init-from models/janus-features-v5.yaml --init-from /work/scratch/s24/v7/kf8s4na.yaml --global-head facade_colour --global-dims 384 --global-tensor-weight 0.5 --colour-min-luminance 0.23 --global-only --global-weight 0 --attention-weight 1 --pairs 16 --min-correspondences 60 --steps 1 --lr 1e-12 --seed 31 --threads 2 --validate-every 0
  worlds: [scenes/train/train_a_s4.yaml, scenes/train/train_b_s4.yaml, scenes/train/train_c_s4.yaml, scenes/train/train_d_s4.yaml]
  steps: 1
  seconds: 2.5087383769999998
  seed: 31
  created: 2026-12-24T02:25:43Z
vlad_training:
  janus_version: 0.1.0 (commit d6486d4dea5a+dirty)
  command: janus train vlad /work/data/fit_301 /work/data/fit_302 /work/data/fit_303 /work/data/fit_304 /work/data/fit_305 /work/data/fit_306 /work/data/fit_307 /work/data/fit_308 /work/data/fit_309 /work/data/fit_310 /work/data/fit_311 /work/data/fit_312 /work/data/fit_313 /work/data/fit_314 /work/data/fit_315 /work/data/fit_316 --model models/janus-features-v10.yaml -o models/janus-features-v12.yaml --world scenes/train/fit_301.yaml --world scenes/train/fit_302.yaml --world scenes/train/fit_303.yaml --world scenes/train/fit_304.yaml --world scenes/train/fit_305.yaml --world scenes/train/fit_306.yaml --world scenes/train/fit_307.yaml --world scenes/train/fit_308.yaml --world scenes/train/fit_309.yaml --world scenes/train/fit_310.yaml --world scenes/train/fit_311.yaml --world scenes/train/fit_312.yaml --world scenes/train/fit_313.yaml --world scenes/train/fit_314.yaml --world scenes/train/fit_315.yaml --world scenes/train/fit_316.yaml --threads 2
  worlds: [scenes/train/fit_301.yaml, scenes/train/fit_302.yaml, scenes/train/fit_303.yaml, scenes/train/fit_304.yaml, scenes/train/fit_305.yaml, scenes/train/fit_306.yaml, scenes/train/fit_307.yaml, scenes/train/fit_308.yaml, scenes/train/fit_309.yaml, scenes/train/fit_310.yaml, scenes/train/fit_311.yaml, scenes/train/fit_312.yaml, scenes/train/fit_313.yaml, scenes/train/fit_314.yaml, scenes/train/fit_315.yaml, scenes/train/fit_316.yaml]
  steps: 30
  seconds: 28.106425180999999
  seed: 1
  created: 2026-12-24T16:30:50Z
