# A simulated uBot-6-like robot in pybullet (p.DIRECT, one client per collect worker).
_target_: graspal.backends.pybullet.backend.PybulletBackend
physics_hz: 240  # stepSimulation rate, Hz
control_hz: 40  # control rate (one controller step per period), Hz; divides physics_hz
frame_hz: 10.0  # depth frames per second of simulated time (001 §II-C: 10 Hz)
solver_iterations: 50  # pybullet's numSolverIterations
settle_s: 0.3  # a new scene settles this long before its snapshot, s
head_tilt: [0.85, 1.15]  # range of the random head angle s, rad
bounds: [-0.5, 2.0, -1.5, 1.5, -0.2, 2.0]  # objects beyond: blow-up
floor_friction: 0.8  # lateral friction of the floor
max_workers: 64  # parallel workers (one client per process)
camera:  # the head's depth camera
  width: 160  # image width, px (the Xtion's 640×480 subsampled, 001 §II-D)
  height: 120  # image height, px
  vfov_deg: 45.0  # vertical field of view (Xtion: 58° × 45°; 160/120 gives 57.8° across)
  near: 0.05  # renderer near plane, m
  far: 6.0  # renderer far plane, m
  min_range: 0.35  # returns closer than this are missing, m
  max_range: 3.5  # returns farther than this are missing, m (Xtion: 0.8–3.5 m nominal)
  noise_base: 0.0012  # a of σ(z) = a + b (z − 0.4)², m
  noise_quad: 0.0019  # b of σ(z), 1/m
  dropout: 0.005  # fraction of pixels missing at random
  edge_dropout: 0.5  # probability that a pixel at a depth discontinuity is missing
  edge_jump: 0.1  # a jump in inverse depth to a neighbour larger than this is a discontinuity, 1/m
robot:  # servo gains, home posture
  kp: 120.0  # arm joint stiffness of the PD servo, N·m/rad
  kd: 3.0  # arm joint damping of the PD servo, N·m·s/rad
  max_torque: 40.0  # arm joint torque limit, N·m
  wrist_force: 20.0  # wrist and head position-motor force limit, N·m
  home: [0.12, 0.34, 0.32]  # left hand's rest, m (right mirrored)
scenes:  # object sets and placement
  train_objects: [box, crate, jenga_tower, lego_brick, duck, teddy, mug, shape_sorter, blob_a, blob_b, ball, tray]  # targets, split "train"
  test_objects: [brown_box, cardboard_box, trash_can, computer, bunny, small_ball, wire_roll, umbrella, jenga_flat, marker]  # novel targets, split "test"
  distractors: [block, bat, small_duck, lego, domino, pillar]  # distractor objects
  train_distractors: [0, 3]  # [min, max] distractors per train scene
  test_distractors: [0, 2]  # [min, max] distractors per test scene
  target_x: [0.25, 0.43]  # target centre x range, m
  target_y: [-0.04, 0.04]  # target centre y range, m
  workspace: [0.1, 1.1, -0.5, 0.5]  # x0, x1, y0, y1 in front, m
  reach_x: 0.65  # distractors "out of reach" lie beyond this x, m
  beside_y: 0.4  # "occluding" distractors lie beyond |y| = this (outside the hands' paths), m
goals:  # 000 §IV-C's goal distribution
  x_left: [0.25, 0.43]  # range of x_L (forward), m
  y_left: [0.29, 0.31]  # range of y_L (left), m
  z_left: [0.1, 0.5]  # range of z_L (up from the ground), m
  force: 10.0  # F_ref, the fixed reference compression, N
