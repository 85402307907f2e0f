# Whitening world 316 for `janus train whitening` (docs/learning.md): the recipe of val.yaml (400 m,
# 101 frames a traverse) with a seed of its own, a rear reference t0 (overcast autumn) and front
# queries in four conditions (t1 summer, t2 dawn winter, t3 night, t4 autumn). The global
# whitening of janus-features-v11 was fitted on fit_301-fit_316; no network was trained on them
# and no evaluation world (scenes/*.yaml) has their seeds.
seed: 316
route:
  length_m: 400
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
  building_frontage: 0.8
  tree_spacing_m: 14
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
    cameras: [rear]
    direction: forward
    condition: overcast_autumn
    frame_spacing_m: 4
  - name: t1
    cameras: [front]
    direction: forward
    condition: overcast_summer
    frame_spacing_m: 4
    scene_change_fraction: 0.3
  - name: t2
    cameras: [front]
    direction: forward
    condition: dawn_winter
    frame_spacing_m: 4
    scene_change_fraction: 0.3
  - name: t3
    cameras: [front]
    direction: forward
    condition: night_autumn
    frame_spacing_m: 4
    scene_change_fraction: 0.3
  - name: t4
    cameras: [front]
    direction: forward
    condition: overcast_autumn
    frame_spacing_m: 4
    scene_change_fraction: 0.3
