# Opposing viewpoints (rear-camera reference vs front-camera queries) with trained CNN
# features instead of the builtin weight-free ones (docs/experiments.md, "Trained CNN
# features across opposing viewpoints").
#
# The model is NOT part of janus: Yolo-Fastest 1.1 (COCO-trained detector, Darknet cfg +
# weights, YOLO licence v2), expected at ../shared/models/ from the repository root (see
# ../shared/models/README.md). Every relative path of a sweep YAML (dataset, output, model
# files) resolves against the current directory. Run from the repository root after
# `./janus paper` (which writes out/paper/dataset):
#   ./janus paper && ./janus sweep scenes/sweeps/opposing-dnn.yaml
#
# leaky_82 is OpenCV's name for the output of Darknet layer 81 after its batch norm and
# leaky ReLU (OpenCV numbers the activation with the next index): 136 x 20 x 20 at
# 320 x 320 input. conv_81 is the raw convolution before batch norm; leaky_106 the
# 224 x 10 x 10 map. Baseline with the builtin features: replace `features` by
#   features: {type: builtin, builtin: {channels: 256}}
name: opposing-dnn
dataset: out/paper/dataset
output: out/sweeps/opposing-dnn
reference: {traverse: reference, camera: rear}
queries:
  - {traverse: query_autumn, camera: front}
  - {traverse: query_summer, camera: front}
  - {traverse: query_winter, camera: front}
  - {traverse: query_night, camera: front}
features:
  type: dnn
  dnn:
    model: ../shared/models/yolo-fastest-1.1/yolo-fastest-1.1.weights
    config: ../shared/models/yolo-fastest-1.1/yolo-fastest-1.1.cfg
    output_layer: leaky_82
    input_width: 320
    input_height: 320
    scale: 0.00392156862745098
    swap_rb: true
vlad: {num_clusters: 64}
top_n: 5
methods: [seq2single, netvlad_top1, lostx, lostx_no_layout]
depth_sources:
  - {name: gt, type: gt}
depth_threshold_m: [5, 10, 20, 50, 100]
seq_len: [1, 4, 12]
frame_skip: [1]
radius_m: 30
radii_m: [0, 10, 20, 30, 40, 50, 60]
