# train_b.yaml with more distinct facades (density.facade_colour_spread 4; the same seed,
# route and buildings, colours jittered 4 times as far from their base colours): the worlds
# the dense stage of models/janus-features-v7 was trained on (docs/learning.md).
# Training world for `janus train features` (docs/learning.md). Its seed is used by no
# evaluation world (scenes/*.yaml: 2019 default and full, 7 tiny, 4242 heldout), so a
# model trained here is never evaluated on it. Every condition, both directions, front
# and rear cameras: front-vs-rear pairs across conditions are the positives that matter.
seed: 102
route:
  length_m: 700
  end_margin_m: 60
  min_straight_m: 60
  max_straight_m: 180
  curve_probability: 0.7
  min_curve_radius_m: 30
  max_curve_radius_m: 90
  max_curve_angle_deg: 70
  intersection_spacing_m: 150
  cross_street_length_m: 45
density:
  facade_colour_spread: 4
  building_frontage: 0.7
  tree_spacing_m: 12
  lamp_spacing_m: 32
  parked_car_fraction: 0.5
rig:
  width: 320
  height: 240
  hfov_deg: 65
  camera_height_m: 1.6
  stereo_baseline_m: 0.54
  cameras: [front, rear]
traverses:
  - name: t0
    cameras: [front, rear]
    direction: forward
    condition: overcast_summer
    frame_spacing_m: 3
  - name: t1
    cameras: [front, rear]
    direction: forward
    condition: overcast_autumn
    frame_spacing_m: 3
    scene_change_fraction: 0.3
  - name: t2
    cameras: [front, rear]
    direction: forward
    condition: night_rain
    frame_spacing_m: 3
    scene_change_fraction: 0.3
  - name: t3
    cameras: [front, rear]
    direction: backward
    condition: dawn_winter
    frame_spacing_m: 3
    scene_change_fraction: 0.3
  - name: t4
    cameras: [front, rear]
    direction: forward
    condition: sunset
    frame_spacing_m: 3
    scene_change_fraction: 0.3
  - name: t5
    cameras: [front, rear]
    direction: forward
    condition: rain
    frame_spacing_m: 3
    scene_change_fraction: 0.3
  - name: t6
    cameras: [front, rear]
    direction: backward
    condition: night_autumn
    frame_spacing_m: 3
    scene_change_fraction: 0.3
