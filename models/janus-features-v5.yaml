format: janus-learned-features
format_version: 1
architecture: janus-fcn-v1
weights: janus-features-v5.pt
weights_id: 3934334:4274422d5ccfaa4f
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
colour_min_luminance: 0.23
global_widths: [16, 32, 64, 128]
training:
  janus_version: 0.1.0 (commit 97961c48424c+dirty)
  command: janus train features /work/data/train_a /work/data/train_b /work/data/train_c /work/data/train_d --validation /work/data/val -o /work/scratch/v5/v5.yaml --world scenes/train/train_a.yaml --world scenes/train/train_b.yaml --world scenes/train/train_c.yaml --world scenes/train/train_d.yaml --init-from /work/scratch/kf5/kf5.yaml --global-head facade_colour --global-dims 384 --global-tensor-weight 0.5 --global-only --global-weight 0 --attention-weight 1 --pairs 16 --min-correspondences 60 --steps 1100 --max-minutes 12 --lr 0.001 --seed 31 --threads 2 --validate-every 550
  worlds: [scenes/train/train_a.yaml, scenes/train/train_b.yaml, scenes/train/train_c.yaml, scenes/train/train_d.yaml]
  steps: 444
  seconds: 720.44917089800003
  seed: 31
  created: 2026-12-22T05:56:19Z
