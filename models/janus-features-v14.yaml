# janus-features-v14: v13 (v10's network and keys, a cell VLAD and a dawn-winter gate) whose cells also carry their
# image half's VLAD, projected on its 64 principal axes (`janus train vlad-projection` on scenes/train/fit_301-308 in
# 13 s; 2026-12-24, session 33), weighted 0.05 in every keypoint's cosine. The global descriptor is v13's.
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
cell_vlad: janus-features-v14.vlad.bin
cell_vlad_id: 16384:dbeee5327dad5a8f
cell_vlad_clusters: 16
cell_vlad_temperature: 30
cell_vlad_scale: 0.10000000000000001
cell_vlad_dark_scale: 0.5
cell_vlad_context_weight: 0.050000000000000003
cell_vlad_projection: janus-features-v14.vladproj.bin
cell_vlad_projection_id: 1064960:7a6bf382a6a48080
cell_vlad_projection_dims: 64
gate_condition: dawn_winter
gate_mean: [0.29255933904177989, 0.30451638765162792, 0.31258923237636221, 0.19258024794287548, 0.3776525949337925, 0.39080143240541887, 0.40006241620255528, 0.25160306996074971, 0.22264952067370694, 0.26006938413049124]
gate_std: [0.091895771803538195, 0.084854468562470836, 0.084112844456578836, 0.035732830828769754, 0.14814878757997024, 0.14337286002809124, 0.15468514058823571, 0.04457362873586574, 0.12217188372845293, 0.13287699570251096]
gate_weights: [-1.5389287032843553, -1.4502308597457028, 0.8186049641116252, 1.2650025710241459, -0.20402463404970733, 0.18581028567879809, 2.3334751531569191, 2.00051178980892, -1.1882081057373379, -1.3932096789085433]
gate_bias: -4.387266103584329
gate_block_weights: [0.53848308364256092, 2.7198988366655921, 0.8168937969320742, 29.448302290103921, 0.37390311870208215, 4.5102349254657694, 0.077119581458679365, 0.95922717979989036, 4.9159816303135981, 28.054995646889029, 12.900397879887327, 0.36363702192707231, 0.051792252594155874, 0.036240962289637461, 0.020294881269493695, 0.28415817552684736, 0.29028729689893901, 39.625556293654284, 2.755217316924651, 14.57044055053367, 4.665938111681835, 0.34214231136815171, 326.6480794082276, 0.25532392437359785, 3.6512308534094116, 2.22128781721073, 2.0461488805079617, 0.83886107289681411, 0.068616044248095878, 0.031049144137960602, 31.150403152107142, 24.335832046031946, 81.037808198643674, 501.32537513058315]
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
gate_training:
  janus_version: 0.1.0 (commit 8a70463ccb71+dirty)
  command: janus train gate /work/data/fit_301 /work/data/fit_302 /work/data/fit_303 /work/data/fit_304 /work/data/fit_305 /work/data/fit_306 /work/data/fit_307 /work/data/fit_308 /work/data/fit_309 /work/data/fit_310 /work/data/fit_311 /work/data/fit_312 /work/data/fit_313 /work/data/fit_314 /work/data/fit_315 /work/data/fit_316 --model models/janus-features-v12.yaml -o models/janus-features-v13.yaml --world scenes/train/fit_301.yaml --world scenes/train/fit_302.yaml --world scenes/train/fit_303.yaml --world scenes/train/fit_304.yaml --world scenes/train/fit_305.yaml --world scenes/train/fit_306.yaml --world scenes/train/fit_307.yaml --world scenes/train/fit_308.yaml --world scenes/train/fit_309.yaml --world scenes/train/fit_310.yaml --world scenes/train/fit_311.yaml --world scenes/train/fit_312.yaml --world scenes/train/fit_313.yaml --world scenes/train/fit_314.yaml --world scenes/train/fit_315.yaml --world scenes/train/fit_316.yaml --threads 2
  worlds: [scenes/train/fit_301.yaml, scenes/train/fit_302.yaml, scenes/train/fit_303.yaml, scenes/train/fit_304.yaml, scenes/train/fit_305.yaml, scenes/train/fit_306.yaml, scenes/train/fit_307.yaml, scenes/train/fit_308.yaml, scenes/train/fit_309.yaml, scenes/train/fit_310.yaml, scenes/train/fit_311.yaml, scenes/train/fit_312.yaml, scenes/train/fit_313.yaml, scenes/train/fit_314.yaml, scenes/train/fit_315.yaml, scenes/train/fit_316.yaml]
  steps: 100
  seconds: 58.215007120999999
  seed: 0
  created: 2026-12-24T17:27:30Z
vlad_projection_training:
  janus_version: 0.1.0 (commit 383a54df4e7f+dirty)
  command: janus train vlad-projection /work/scratch/s33/data/fit_301 /work/scratch/s33/data/fit_302 /work/scratch/s33/data/fit_303 /work/scratch/s33/data/fit_304 /work/scratch/s33/data/fit_305 /work/scratch/s33/data/fit_306 /work/scratch/s33/data/fit_307 /work/scratch/s33/data/fit_308 --model models/janus-features-v13.yaml -o models/janus-features-v14.yaml --world scenes/train/fit_301.yaml --world scenes/train/fit_302.yaml --world scenes/train/fit_303.yaml --world scenes/train/fit_304.yaml --world scenes/train/fit_305.yaml --world scenes/train/fit_306.yaml --world scenes/train/fit_307.yaml --world scenes/train/fit_308.yaml --dims 64 --weight 0.05 --threads 2
  worlds: [scenes/train/fit_301.yaml, scenes/train/fit_302.yaml, scenes/train/fit_303.yaml, scenes/train/fit_304.yaml, scenes/train/fit_305.yaml, scenes/train/fit_306.yaml, scenes/train/fit_307.yaml, scenes/train/fit_308.yaml]
  steps: 1
  seconds: 13.232155970999999
  seed: 0
  created: 2026-12-24T20:02:02Z
