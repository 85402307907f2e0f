# Evaluation world 2 of the held-out set (never trained on, never chosen on): the default
# world's size, density and rig with seed 5151, beside heldout.yaml (4242), so that the
# learned features' targets are measured on more unseen worlds than one. `./janus paper
# --scale heldout2`. Schema: docs/sim.md.
seed: 5151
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
  cameras: [front, rear, front_right, rear_right]
traverses:
  - name: reference
    cameras: [front, rear, rear_right]
    direction: forward
    condition: overcast_autumn
    frame_spacing_m: 4
  - name: query_summer
    cameras: [front]
    direction: forward
    condition: overcast_summer
    frame_spacing_m: 4
    scene_change_fraction: 0.3
  - name: query_winter
    cameras: [front]
    direction: forward
    condition: dawn_winter
    frame_spacing_m: 4
    scene_change_fraction: 0.3
  - name: query_night
    cameras: [front]
    direction: forward
    condition: night_autumn
    frame_spacing_m: 4
    scene_change_fraction: 0.3
  - name: query_backward
    cameras: [front]
    direction: backward
    condition: overcast_summer
    frame_spacing_m: 4
    scene_change_fraction: 0.3
