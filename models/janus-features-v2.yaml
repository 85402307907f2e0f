format: janus-learned-features
format_version: 1
architecture: janus-fcn-v1
weights: janus-features-v2.pt
weights_id: 3934334:f509556abe995548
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
global_widths: [16, 32, 64, 128]
training:
  janus_version: 0.1.0 (commit 8ec96a73fcdf+dirty)
  command: janus train features /work/data/train_a /work/data/train_b /work/data/train_c /work/data/train_d --validation /work/data/val -o fc2.yaml --world /work/main/scenes/train/train_a.yaml --world /work/main/scenes/train/train_b.yaml --world /work/main/scenes/train/train_c.yaml --world /work/main/scenes/train/train_d.yaml --global-head facade_colour --global-dims 384 --global-tensor-weight 0.5 --global-only --global-weight 0 --attention-weight 1 --init-from /work/main/models/janus-features-v1.yaml --init-from /work/scratch-feat/fc/fc1.yaml --pairs 16 --min-correspondences 60 --steps 300 --max-minutes 12 --lr 0.0003 --seed 32 --threads 2 --validate-every 150
  worlds: [/work/main/scenes/train/train_a.yaml, /work/main/scenes/train/train_b.yaml, /work/main/scenes/train/train_c.yaml, /work/main/scenes/train/train_d.yaml]
  steps: 300
  seconds: 377.62857566299999
  seed: 32
  created: 2026-12-18T07:10:13Z
