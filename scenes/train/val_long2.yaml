# A second validation world of the paper world's length (800 m, 201 frames per traverse):
# val_long.yaml's schema and conditions with another seed, so that a choice made on the
# validation worlds is checked on two routes of the paper's length. Seed 203 is used by no
# evaluation world (scenes/*.yaml: 2019 default and full, 7 tiny, 4242 heldout) and no
# training world (scenes/train/train_*.yaml: 101-104); no model is trained on it.
seed: 203
route:
  length_m: 800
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
    cameras: [front, rear]
    direction: forward
    condition: overcast_autumn
    frame_spacing_m: 4
  - name: t1
    cameras: [front, rear]
    direction: forward
    condition: overcast_summer
    frame_spacing_m: 4
    scene_change_fraction: 0.3
  - name: t2
    cameras: [front, rear]
    direction: forward
    condition: dawn_winter
    frame_spacing_m: 4
    scene_change_fraction: 0.3
  - name: t3
    cameras: [front, rear]
    direction: forward
    condition: night_autumn
    frame_spacing_m: 4
    scene_change_fraction: 0.3
