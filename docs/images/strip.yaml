# The frames shown in docs/sim.md (Rendering): the default world (scenes/default.yaml:
# same seed, route and density) at route distance 300 m, one traverse per condition,
# front and rear cameras at 160x120. Regenerate with:
#   ./janus generate docs/images/strip.yaml -o /tmp/strip
# and copy <traverse>/{front,rear}/rgb/000000.png to docs/images/<traverse>_{front,rear}.png.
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
  width: 160
  height: 120
  hfov_deg: 65
  camera_height_m: 1.6
  cameras: [front, rear]
traverses:
  - name: overcast_summer
    direction: forward
    condition: overcast_summer
    frame_spacing_m: 4
    start_m: 300
    end_m: 304
  - name: overcast_autumn
    direction: forward
    condition: overcast_autumn
    frame_spacing_m: 4
    start_m: 300
    end_m: 304
  - name: dawn_winter
    direction: forward
    condition: dawn_winter
    frame_spacing_m: 4
    start_m: 300
    end_m: 304
  - name: night_autumn
    direction: forward
    condition: night_autumn
    frame_spacing_m: 4
    start_m: 300
    end_m: 304
  - name: sunny_noon
    direction: forward
    condition: sunny_noon
    frame_spacing_m: 4
    start_m: 300
    end_m: 304
  - name: sunset
    direction: forward
    condition: sunset
    frame_spacing_m: 4
    start_m: 300
    end_m: 304
  - name: fog
    direction: forward
    condition: fog
    frame_spacing_m: 4
    start_m: 300
    end_m: 304
  - name: rain
    direction: forward
    condition: rain
    frame_spacing_m: 4
    start_m: 300
    end_m: 304
  - name: snow
    direction: forward
    condition: snow
    frame_spacing_m: 4
    start_m: 300
    end_m: 304
  - name: night_rain
    direction: forward
    condition: night_rain
    frame_spacing_m: 4
    start_m: 300
    end_m: 304
