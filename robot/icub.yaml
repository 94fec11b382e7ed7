# The iCub humanoid's two hands for sq-grasp (schema: docs/design.md, "A robot").
# Root frame: x backward, y to the robot's right, z up; origin at the waist. Units: metres, degrees.
# Sources (facts, not code): iKin iCubArm "v2" standard DH tables and the superquadric-grasp /
# superquadric-lib configurations, as summarised in docs/method.md sections 4 and 5.
name: icub

# Clouds and fitted models are taken to be in the root frame unless this 4x4 root_from_camera is
# given (or sq-grasp --root-from-input, --root-from-table or --head-joints overrides it).
# root_from_camera: [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]

table:
  plane: [0, 0, 1, 0.19]   # a x + b y + c z + d = 0, unit normal up: the table top at z = -0.19 m
  margin_m: 0.01           # every sampled point of the hand ellipsoid stays this far above it
  required: true           # a grasp always needs a support plane (this one, --table or --plane)

hands:
  right:
    # Hand frame = end frame of the arm chain: x towards the fingers, y across the palm, z out of
    # the palm.
    palm_normal: [0, 0, 1]
    ellipsoid:               # the graspable volume H (paper Sec. III-C)
      size: [0.03, 0.06, 0.03]   # semi-axes along H's own axes (here the hand axes) [m]
      epsilon: [1, 1]
      center: [0, 0, 0.03]       # H touches the palm: centre one semi-axis out along the normal
      rpy_deg: [0, 0, 0]         # hand_from_ellipsoid
      stretch_axis: y            # stretched to the object's largest semi-axis for lifting
    points: 32                   # L, points on the palm-side half of H
    workspace:                   # bounds on the palm position, root frame [m]
      min: [-0.5, -0.2, -0.3]
      max: [0.0, 0.25, 0.2]
    approach_cones:              # hand axis within half_angle of a root-frame direction
      - {axis: x, direction: [-0.8, -0.7, -0.5], half_angle_deg: 60}
      - {axis: z, direction: [0, -1, 0], half_angle_deg: 85}
    pregrasp_offset: [-0.075, 0, -0.015]   # hand frame: back along x, away from the palm
    # The digits close the hand along x (hand_model below: fingers from the palm's distal edge
    # against the thumb from its proximal edge). It closes around an object at most the digits'
    # bases apart (x = +-0.037: 0.074 m) plus their proximal phalanges (0.023-0.025 m each), which
    # the distal ones curl around from: 0.074 + 2 x 0.023 = 0.12 m. Wider, the digits close on its
    # faces and push it.
    closing_axis: x
    max_aperture_m: 0.12
    # The open digits' tips (hand_model below: base + direction x the phalanges' length) stay
    # table.margin_m above the table like H: not only H, since the straight digits reach 0.06 m beyond
    # the palm and, on grasps with the fingers pointing down, went 13-60 mm through the table
    # (make -C scripts sim: every ball and toy_car grasp that did failed, every other one lifted).
    table_points: [[0.1, 0.016, 0.007], [0.104, 0, 0.007], [0.094, -0.016, 0.007], [-0.1, 0, 0.007]]
    # The simulated hand of `sq-eval simulate` (lib/sim, docs/method.md "Simulated grasp and lift"),
    # in the palm frame: x towards the fingers, z the palm normal (the left hand uses the same model
    # turned half a turn about x). Sizes: the iCub hand is about the size of a 3.5-year-old child's
    # hand (Schmitz et al., "Design, realization and sensorization of the dexterous iCub hand",
    # Humanoids 2010); the lengths, ranges and efforts below are assumed at that scale, not measured.
    # Index, middle and the coupled ring-little pair curl towards the palm normal from the palm's
    # distal edge; the thumb opposes them from the proximal edge with their summed effort.
    # sq-grasp reads the box the closed digits enclose from it (x +-0.037, y +-0.023, z 0..0.074:
    # docs/method.md 4.5, the closing width and the weight within the grip).
    hand_model: &icub_hand_model
      palm: {size: [0.03, 0.025, 0.01], center: [0, 0, -0.01]}   # half extents [m]; surface at z = 0
      mass_kg: 0.2
      closing_time_s: 0.6
      digits:   # range [deg] open..closed per joint; effort [N m] per joint (position servo's limit)
        - {name: index,       base: [0.037, 0.016, 0.007],  direction: [1, 0, 0],  phalanges: [0.025, 0.02, 0.018], radius: 0.007, range: [0, 90], effort: 0.1}
        - {name: middle,      base: [0.037, 0.0, 0.007],    direction: [1, 0, 0],  phalanges: [0.027, 0.022, 0.018], radius: 0.007, range: [0, 90], effort: 0.1}
        - {name: ring_little, base: [0.037, -0.016, 0.007], direction: [1, 0, 0],  phalanges: [0.023, 0.018, 0.016], radius: 0.007, range: [0, 90], effort: 0.1}
        - {name: thumb,       base: [-0.037, 0.0, 0.007],   direction: [-1, 0, 0], phalanges: [0.025, 0.02, 0.018], radius: 0.008, range: [0, 90], effort: 0.3}
    arm:                         # iKin iCubArm v2, standard DH: Rz(q + offset) Tz(d) Tx(a) Rx(alpha)
      # Torso limited as is usual when grasping (hardware: pitch -22..84, roll -39..39 degrees).
      # sq-grasp's IK keeps the joints --joint-margin (5 deg) inside these limits where the pose allows.
      base: [[0, -1, 0, 0], [0, 0, -1, 0], [1, 0, 0, 0], [0, 0, 0, 1]]
      joints:
        - {name: torso_pitch,           a: 0.032,      d: 0,        alpha_deg: 90,  offset_deg: 0,    min_deg: 0,     max_deg: 30}
        - {name: torso_roll,            a: 0,          d: -0.0055,  alpha_deg: 90,  offset_deg: -90,  min_deg: -20,   max_deg: 20}
        - {name: torso_yaw,             a: -0.0233647, d: -0.1433,  alpha_deg: 90,  offset_deg: -105, min_deg: -59,   max_deg: 59}
        - {name: shoulder_pitch,        a: 0,          d: -0.10774, alpha_deg: 90,  offset_deg: -90,  min_deg: -95.5, max_deg: 5}
        - {name: shoulder_roll,         a: 0,          d: 0,        alpha_deg: -90, offset_deg: -90,  min_deg: 0,     max_deg: 160.8}
        - {name: shoulder_yaw,          a: -0.015,     d: -0.15228, alpha_deg: -90, offset_deg: -105, min_deg: -37,   max_deg: 100}
        - {name: elbow,                 a: 0.015,      d: 0,        alpha_deg: 90,  offset_deg: 0,    min_deg: 5.5,   max_deg: 106}
        - {name: wrist_prosup,          a: 0,          d: -0.1413,  alpha_deg: 90,  offset_deg: -90,  min_deg: -50,   max_deg: 50}
        - {name: wrist_pitch,           a: 0,          d: 0,        alpha_deg: 90,  offset_deg: 90,   min_deg: -65,   max_deg: 10}
        - {name: wrist_yaw,             a: 0.0625,     d: 0.02598,  alpha_deg: 0,   offset_deg: 180,  min_deg: -25,   max_deg: 25}
  left:
    # Same axes; z points out of the back of the left hand, so the palm normal is -z.
    palm_normal: [0, 0, -1]
    ellipsoid:
      size: [0.03, 0.06, 0.03]
      epsilon: [1, 1]
      center: [0, 0, -0.03]
      rpy_deg: [0, 0, 0]
      stretch_axis: y
    points: 32
    workspace:
      min: [-0.5, -0.25, -0.3]
      max: [0.0, 0.2, 0.2]
    approach_cones:
      - {axis: x, direction: [-0.8, 0.7, -0.5], half_angle_deg: 60}
      - {axis: -z, direction: [0, 1, 0], half_angle_deg: 85}
    pregrasp_offset: [-0.075, 0, 0.015]
    closing_axis: x              # the right hand's span (same hand model)
    max_aperture_m: 0.12
    table_points: [[0.1, -0.016, -0.007], [0.104, 0, -0.007], [0.094, 0.016, -0.007], [-0.1, 0, -0.007]]   # the right's, mirrored
    hand_model: *icub_hand_model   # the right hand's, in the palm frame (z = this hand's palm normal)
    arm:                         # iKin iCubArm v2, standard DH: Rz(q + offset) Tz(d) Tx(a) Rx(alpha)
      # Torso limited as is usual when grasping (hardware: pitch -22..84, roll -39..39 degrees).
      # sq-grasp's IK keeps the joints --joint-margin (5 deg) inside these limits where the pose allows.
      base: [[0, -1, 0, 0], [0, 0, -1, 0], [1, 0, 0, 0], [0, 0, 0, 1]]
      joints:
        - {name: torso_pitch,           a: 0.032,      d: 0,        alpha_deg: 90,  offset_deg: 0,    min_deg: 0,     max_deg: 30}
        - {name: torso_roll,            a: 0,          d: -0.0055,  alpha_deg: 90,  offset_deg: -90,  min_deg: -20,   max_deg: 20}
        - {name: torso_yaw,             a: 0.0233647,  d: -0.1433,  alpha_deg: -90, offset_deg: 105,  min_deg: -59,   max_deg: 59}
        - {name: shoulder_pitch,        a: 0,          d: 0.10774,  alpha_deg: -90, offset_deg: 90,   min_deg: -95.5, max_deg: 5}
        - {name: shoulder_roll,         a: 0,          d: 0,        alpha_deg: 90,  offset_deg: -90,  min_deg: 0,     max_deg: 160.8}
        - {name: shoulder_yaw,          a: 0.015,      d: 0.15228,  alpha_deg: -90, offset_deg: 75,   min_deg: -37,   max_deg: 100}
        - {name: elbow,                 a: -0.015,     d: 0,        alpha_deg: 90,  offset_deg: 0,    min_deg: 5.5,   max_deg: 106}
        - {name: wrist_prosup,          a: 0,          d: 0.1413,   alpha_deg: 90,  offset_deg: -90,  min_deg: -50,   max_deg: 50}
        - {name: wrist_pitch,           a: 0,          d: 0,        alpha_deg: 90,  offset_deg: 90,   min_deg: -65,   max_deg: 10}
        - {name: wrist_yaw,             a: 0.0625,     d: -0.02598, alpha_deg: 0,   offset_deg: 0,    min_deg: -25,   max_deg: 25}

# sq-grasp --root-from-table: a cloud from a camera that is not the robot's is put on this table
# with the model's centre over object_position (the benchmark scenes' object position, 0.3 m in
# front of the waist) and the camera looking along view_direction (forward: -x).
placement:
  object_position: [-0.3, 0, -0.19]
  view_direction: [-1, 0, 0]

# sq-grasp --head-joints: the eyes as chains, torso + neck + eye (iKin iCubEye "v2": icub-main
# src/libraries/iKin/src/iKinFwd.cpp, iCubEye::allocate, BSD-3-Clause; the table layout of the iCub
# documentation, "iCub Forward Kinematics - Head"). Hardware joint limits. The last joint is the
# eye's pan: version + vergence / 2 for the left eye, version - vergence / 2 for the right. iKin's
# eye frame is the camera's optical frame (x right, y down, z forward; at zero joints it looks
# along -x, tests/camera_pose_test.cpp), so the tool is the identity.
eyes:
  left:
    base: [[0, -1, 0, 0], [0, 0, -1, 0], [1, 0, 0, 0], [0, 0, 0, 1]]
    tool: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
    joints:
      - {name: torso_pitch, a: 0.032,   d: 0,       alpha_deg: 90,  offset_deg: 0,   min_deg: -22, max_deg: 84}
      - {name: torso_roll,  a: 0,       d: -0.0055, alpha_deg: 90,  offset_deg: -90, min_deg: -39, max_deg: 39}
      - {name: torso_yaw,   a: 0,       d: -0.2233, alpha_deg: -90, offset_deg: -90, min_deg: -59, max_deg: 59}
      - {name: neck_pitch,  a: 0.0095,  d: 0,       alpha_deg: 90,  offset_deg: 90,  min_deg: -40, max_deg: 30}
      - {name: neck_roll,   a: 0,       d: 0,       alpha_deg: -90, offset_deg: -90, min_deg: -70, max_deg: 60}
      - {name: neck_yaw,    a: -0.0509, d: 0.08205, alpha_deg: -90, offset_deg: 90,  min_deg: -55, max_deg: 55}
      - {name: eyes_tilt,   a: 0,       d: -0.034,  alpha_deg: -90, offset_deg: 0,   min_deg: -35, max_deg: 15}
      - {name: eye_pan,     a: 0,       d: 0,       alpha_deg: 90,  offset_deg: -90, min_deg: -50, max_deg: 50}
  right:
    base: [[0, -1, 0, 0], [0, 0, -1, 0], [1, 0, 0, 0], [0, 0, 0, 1]]
    tool: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
    joints:
      - {name: torso_pitch, a: 0.032,   d: 0,       alpha_deg: 90,  offset_deg: 0,   min_deg: -22, max_deg: 84}
      - {name: torso_roll,  a: 0,       d: -0.0055, alpha_deg: 90,  offset_deg: -90, min_deg: -39, max_deg: 39}
      - {name: torso_yaw,   a: 0,       d: -0.2233, alpha_deg: -90, offset_deg: -90, min_deg: -59, max_deg: 59}
      - {name: neck_pitch,  a: 0.0095,  d: 0,       alpha_deg: 90,  offset_deg: 90,  min_deg: -40, max_deg: 30}
      - {name: neck_roll,   a: 0,       d: 0,       alpha_deg: -90, offset_deg: -90, min_deg: -70, max_deg: 60}
      - {name: neck_yaw,    a: -0.0509, d: 0.08205, alpha_deg: -90, offset_deg: 90,  min_deg: -55, max_deg: 55}
      - {name: eyes_tilt,   a: 0,       d: 0.034,   alpha_deg: -90, offset_deg: 0,   min_deg: -35, max_deg: 15}
      - {name: eye_pan,     a: 0,       d: 0,       alpha_deg: 90,  offset_deg: -90, min_deg: -50, max_deg: 50}
