format: janus-learned-features
format_version: 1
architecture: janus-fcn-v1
weights: janus-features-v1.pt
weights_id: 2935699:b793b926eb6a0dbe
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
  command: janus train features /work/data/train_a /work/data/train_b -o models/janus-features-v1.yaml --steps 1200 --seed 3 --pairs 8 --lr 0.001 --validation /work/data/val --init-from /work/data/ckpt-v1-stage2/model.yaml
  worlds: [scenes/train/train_a.yaml, scenes/train/train_b.yaml]
  steps: 1200
  seconds: 844.99272882800005
  seed: 3
  created: 2026-12-15T14:56:16Z
