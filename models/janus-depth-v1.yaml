format: janus-learned-depth
format_version: 1
architecture: janus-depth-unet-v1
weights: janus-depth-v1.pt
weights_id: 1788456:b601367d89a84b9e
output: log_depth
input_width: 128
input_height: 96
mean: [0.48499999999999999, 0.45600000000000002, 0.40600000000000003]
std: [0.22900000000000001, 0.224, 0.22500000000000001]
widths: [16, 32, 64, 128]
head_width: 8
min_depth_m: 0.5
max_depth_m: 80
training:
  janus_version: 0.1.0 (commit fc118b62603c+dirty)
  command: janus train depth /work/data/train_a /work/data/train_b -o /work/scratch-depth/v1b/janus-depth-v1.yaml --steps 800 --seed 1 --batch 8 --lr 0.0015 --si-lambda 0.5 --smoothness 0.001 --far-weight 0.1 --input-width 128 --input-height 96 --max-depth 80 --validation /work/data/val
  worlds: [scenes/train/train_a.yaml, scenes/train/train_b.yaml]
  steps: 274
  seconds: 2296.163486941
  seed: 1
  created: 2026-12-15T17:44:29Z
