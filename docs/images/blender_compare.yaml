# The frames of docs/sim.md "The same frames from both backends": the default world (as
# docs/images/strip.yaml) at route distance 300 m, the front camera at 320x240, one
# traverse per condition, rendered by both backends. Regenerate with:
#   ./janus generate docs/images/blender_compare.yaml -o /tmp/cmp_vtk
#   ./janus generate docs/images/blender_compare.yaml -o /tmp/cmp_blender --no-render
#   ./janus render /tmp/cmp_blender --renderer blender --samples 64 --frames 0:1
# docs/images/blender_vs_vtk.png tiles <traverse>/front/rgb/000000.png of both, scaled to
# 240x180, VTK left and Blender right, one row per traverse in the order below.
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
  cameras: [front]
traverses:
  - name: overcast_summer
    direction: forward
    condition: overcast_summer
    frame_spacing_m: 4
    start_m: 300
    end_m: 304
  - name: sunny_noon
    direction: forward
    condition: sunny_noon
    frame_spacing_m: 4
    start_m: 300
    end_m: 304
  - name: night_autumn
    direction: forward
    condition: night_autumn
    frame_spacing_m: 4
    start_m: 300
    end_m: 304
  - name: fog
    direction: forward
    condition: fog
    frame_spacing_m: 4
    start_m: 300
    end_m: 304
