seed: 3
rig: {width: 64, height: 48, cameras: [front, rear]}
traverses:
  - {name: ref, direction: forward, condition: overcast_autumn, frame_spacing_m: 5}
  - name: q
    direction: backward
    condition: {from: overcast_autumn, to: night_autumn, alpha: 0.4}
    frame_spacing_m: 4
    start_m: 50
    end_m: 120
