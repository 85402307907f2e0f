# The default world of the paper job: ~800 m of street, a reference traverse
# (forward, overcast_autumn; the experiments use its rear camera) and query traverses
# (forward; front camera) under overcast_summer, dawn_winter and night_autumn, plus a
# backward traverse. 320x240 at 4 m spacing: 201 frames per traverse. The reference
# renders front, rear and rear_right (stereo depth for the depth-quality preset), the
# queries their front camera only: 1407 images in all.
# Schema: docs/sim.md.
seed: 2019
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
