format: janus-learned-depth
format_version: 1
architecture: janus-depth-unet-v1
weights: janus-depth-v2.pt
weights_id: 1788456:15627e5892319a21
output: log_depth
input_width: 160
input_height: 120
mean: [0.48499999999999999, 0.45600000000000002, 0.40600000000000003]
std: [0.22900000000000001, 0.224, 0.22500000000000001]
widths: [16, 32, 64, 128]
head_width: 8
min_depth_m: 0.5
max_depth_m: 80
training:
  janus_version: 0.1.0 (commit e60119dc84b6+dirty)
  command: janus train depth /work/data/train_a /work/data/train_b /work/data/train_c /work/data/train_d --validation /work/data/val -o /work/scratch-depth/v2/janus-depth-v2.yaml --world scenes/train/train_a.yaml --world scenes/train/train_b.yaml --world scenes/train/train_c.yaml --world scenes/train/train_d.yaml --steps 6000 --max-minutes 80 --threads 2 --seed 1 --lr 0.002 --batch 16 --input-width 160 --input-height 120 --validate-every 1000 --validation-frames 100
  worlds: [scenes/train/train_a.yaml, scenes/train/train_b.yaml, scenes/train/train_c.yaml, scenes/train/train_d.yaml]
  steps: 6000
  seconds: 3751.1894258269999
  seed: 1
  created: 2026-12-18T02:37:20Z
