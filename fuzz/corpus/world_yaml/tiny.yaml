# A world small enough for CI: ~100 m of drivable street (plus 40 m of street beyond
# each end), one crossing street, two traverses in opposite directions under two
# conditions, 160x120 cameras. Schema: docs/sim.md.
seed: 7
route:
  length_m: 100
  end_margin_m: 40
  min_straight_m: 60
  max_straight_m: 90
  curve_probability: 1.0
  min_curve_radius_m: 40
  max_curve_radius_m: 60
  min_curve_angle_deg: 20
  max_curve_angle_deg: 30
  intersection_spacing_m: 70
density:
  building_frontage: 0.8
rig:
  width: 160
  height: 120
  hfov_deg: 65
  camera_height_m: 1.6
  stereo_baseline_m: 0.54
  cameras: [front, rear, front_right, rear_right]
traverses:
  - name: forward_summer
    direction: forward
    condition: overcast_summer
    frame_spacing_m: 5
  - name: backward_night
    direction: backward
    condition: night_autumn
    frame_spacing_m: 5
    scene_change_fraction: 0.3
