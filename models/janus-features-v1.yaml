format: janus-learned-features
format_version: 1
architecture: janus-fcn-v1
weights: janus-features-v1.pt
weights_id: 2935699:94a845ae57e07b94
input_width: 320
input_height: 240
mean: [0.48499999999999999, 0.45600000000000002, 0.40600000000000003]
std: [0.22900000000000001, 0.224, 0.22500000000000001]
widths: [16, 32, 96, 192]
channels: 256
stride: 16
global_dims: 256
training:
  janus_version: 0.1.0 (commit 9fe70131e879+dirty)
  command: janus train features /work/data/train_a /work/data/train_b -o /work/data/stage4/janus-features-v1.yaml --steps 900 --seed 4 --pairs 8 --lr 0.0005 --validation /work/data/val --init-from /work/data/ckpt-v1-stage3/janus-features-v1.yaml
  worlds: [scenes/train/train_a.yaml, scenes/train/train_b.yaml]
  steps: 900
  seconds: 679.36981705899996
  seed: 4
  created: 2026-12-15T15:08:57Z
