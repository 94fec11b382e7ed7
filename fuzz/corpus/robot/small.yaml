name: r
root_from_camera: [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]
table: {plane: [0, 0, 1, 0.19], margin_m: 0.01, required: true}
hands:
  right:
    palm_normal: [0, 0, 1]
    ellipsoid: {size: [0.03, 0.06, 0.03], epsilon: [1, 1], center: [0, 0, 0.03], rpy_deg: [0, 0, 0], stretch_axis: y}
    points: 32
    workspace: {min: [-0.5, -0.2, -0.3], max: [0.0, 0.25, 0.2]}
    approach_cones:
      - {axis: -z, direction: [0, -1, 0], half_angle_deg: 85}
    pregrasp_offset: [-0.075, 0, -0.015]
    arm:
      base: [[0, -1, 0, 0], [0, 0, -1, 0], [1, 0, 0, 0], [0, 0, 0, 1]]
      tool: [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]
      joints:
        - {name: a, a: 0.032, d: 0, alpha_deg: 90, offset_deg: 0, min_deg: 0, max_deg: 30}
        - {name: b, a: 0, d: -0.0055, alpha_deg: 90, offset_deg: -90, min_deg: -20, max_deg: 20}
