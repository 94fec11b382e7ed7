name: r
hands:
  left:
    palm_normal: [0, 0, -1]
    ellipsoid: {size: [0.03, 0.06, 0.03], center: [0, 0, -0.03]}
    points: 8
    workspace: {min: [-1, -1, -1], max: [1, 1, 1]}
    arm: {joints: [{a: 0, d: 0, alpha_deg: 0, offset_deg: 0, min_deg: -90, max_deg: 90}]}
