name: global-term
dataset: /nonexistent/dataset
output: /nonexistent/out
reference: {traverse: forward_summer, camera: rear}
queries:
  - {traverse: forward_summer, camera: front}
  - {traverse: backward_night, camera: front}
features: {type: builtin, builtin: {channels: 32, working_width: 160}}
vlad: {num_clusters: 8}
top_n: 3
methods: [seq2single, netvlad_top1]
depth_sources:
  - {name: gt, type: gt}
  - {name: noisy, type: noisy, noisy: {models: [{type: multiplicative_gaussian, severity: 0.2}]}}
noise_sweep: {model: multiplicative_gaussian, severities: [0, 0.1]}
depth_threshold_m: [5, 10, 50]
seq_len: [1, 2, 4]
frame_skip: [1, 2]
sequence_anchor: start
global_weight: 2
radius_m: 30
radii_m: [0, 10, 30]
