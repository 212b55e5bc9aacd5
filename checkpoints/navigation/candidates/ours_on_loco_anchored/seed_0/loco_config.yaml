task: loco
preset: anchored_back_out
env:
  num_envs: 1024
  seed: 0
  episode_length_s: 20.0
  decimation: 4
  action_scale: 0.5
  action_clip: 100.0
  robot:
    kp: 80.0
    kd: 2.0
    torque_limit: 80.0
    armature: 0.01
    friction: 1.0
    self_collision: false
  physics:
    timestep: 0.005
    integrator: implicitfast
    solver: newton
    iterations: 10
    ls_iterations: 6
    cone: elliptic
    impratio: 1.0
    noslip_iterations: 0
    ccd_iterations: 35
    ground_friction: 1.0
    pit_walls: true
  terrain:
    resolution: 0.04
    tile_size: 8.0
    num_rows: 10
    types:
    - obstacles_hilly
    - obstacles_boxes
    - pits_hilly
    - pits_boxes
    repeats: 1
    border: 3.0
    tile_margin: 0.4
    feature_gap: 0.7
    seed: 0
    hilly:
      amplitude:
        easy: 0.04
        hard: 0.3
      wavelength: 4.0
      octaves: 4
      persistence:
        easy: 0.3
        hard: 0.5
    boxes:
      step_height:
        easy: 0.03
        hard: 0.16
      num_boxes: 40
      size:
      - 0.6
      - 2.0
    stairs:
      step_height:
        easy: 0.05
        hard: 0.23
      step_width: 0.31
      platform: 3.0
      down_share: 0.5
    obstacles:
      count:
        easy: 0
        hard: 4
      shape_weights:
      - 0.4
      - 0.35
      - 0.25
      height:
      - 0.6
      - 1.2
      box_side:
      - 0.3
      - 1.4
      wall_length:
      - 0.8
      - 2.4
      wall_thickness:
      - 0.1
      - 0.3
      pillar_radius:
      - 0.1
      - 0.35
    pits:
      count:
        easy: 0
        hard: 4
      round_weight: 0.4
      depth:
      - 0.1
      - 0.6
      side:
      - 0.4
      - 1.4
      radius:
      - 0.25
      - 0.7
    points:
      num_points: 64
      reach_radius: 0.3
      clearance: 0.6
    traversability:
      smoothing: 0.04
      step_window: 0.12
      slope_crit: 0.6
      step_crit: 0.35
      untraversable_below: 0.1
  commands:
    lin_vel_x:
    - -1.0
    - 1.0
    lin_vel_y:
    - -1.0
    - 1.0
    ang_vel_z:
    - -1.0
    - 1.0
    heading_mode: true
    heading_stiffness: 0.5
    heading_share: 0.5
    standing_share: 0.1
    resample_time_s: 10.0
    min_planar_speed: 0.2
  actor_obs:
    base_lin_vel:
      func: resnav.envs.mdp.observations:base_lin_vel
      params: {}
      scale: 2.0
      noise: 0.2
      clip: null
    base_ang_vel:
      func: resnav.envs.mdp.observations:base_ang_vel
      params: {}
      scale: 0.25
      noise: 0.05
      clip: null
    projected_gravity:
      func: resnav.envs.mdp.observations:projected_gravity
      params: {}
      scale: 1.0
      noise: 0.05
      clip: null
    velocity_command:
      func: resnav.envs.mdp.observations:velocity_command
      params: {}
      scale: 1.0
      noise: 0.0
      clip: null
    joint_pos:
      func: resnav.envs.mdp.observations:joint_pos_rel
      params: {}
      scale: 1.0
      noise: 0.01
      clip: null
    joint_vel:
      func: resnav.envs.mdp.observations:joint_vel
      params: {}
      scale: 0.05
      noise: 0.075
      clip: null
    last_action:
      func: resnav.envs.mdp.observations:last_action
      params: {}
      scale: 1.0
      noise: 0.0
      clip: null
    foot_scan:
      func: resnav.envs.mdp.observations:foot_scan
      params:
        perceived: true
      scale: 5.0
      noise: 0.1
      clip: null
  critic_obs:
    base_lin_vel:
      func: resnav.envs.mdp.observations:base_lin_vel
      params: {}
      scale: 2.0
      noise: 0.0
      clip: null
    base_ang_vel:
      func: resnav.envs.mdp.observations:base_ang_vel
      params: {}
      scale: 0.25
      noise: 0.0
      clip: null
    projected_gravity:
      func: resnav.envs.mdp.observations:projected_gravity
      params: {}
      scale: 1.0
      noise: 0.0
      clip: null
    velocity_command:
      func: resnav.envs.mdp.observations:velocity_command
      params: {}
      scale: 1.0
      noise: 0.0
      clip: null
    joint_pos:
      func: resnav.envs.mdp.observations:joint_pos_rel
      params: {}
      scale: 1.0
      noise: 0.0
      clip: null
    joint_vel:
      func: resnav.envs.mdp.observations:joint_vel
      params: {}
      scale: 0.05
      noise: 0.0
      clip: null
    last_action:
      func: resnav.envs.mdp.observations:last_action
      params: {}
      scale: 1.0
      noise: 0.0
      clip: null
    foot_scan:
      func: resnav.envs.mdp.observations:foot_scan
      params:
        perceived: false
      scale: 5.0
      noise: 0.0
      clip: null
  rewards:
    track_lin_vel_xy:
      func: resnav.envs.mdp.rewards:track_lin_vel_xy_exp
      weight: 1.0
      params: {}
      after_clip: false
    track_ang_vel_z:
      func: resnav.envs.mdp.rewards:track_ang_vel_z_exp
      weight: 0.5
      params: {}
      after_clip: false
    lin_vel_z:
      func: resnav.envs.mdp.rewards:lin_vel_z_l2
      weight: -2.0
      params: {}
      after_clip: false
    ang_vel_xy:
      func: resnav.envs.mdp.rewards:ang_vel_xy_l2
      weight: -0.05
      params: {}
      after_clip: false
    torques:
      func: resnav.envs.mdp.rewards:joint_torques_l2
      weight: -1.0e-05
      params: {}
      after_clip: false
    dof_acc:
      func: resnav.envs.mdp.rewards:joint_acc_l2
      weight: -2.5e-07
      params: {}
      after_clip: false
    action_rate:
      func: resnav.envs.mdp.rewards:action_rate_l2
      weight: -0.01
      params: {}
      after_clip: false
    collision:
      func: resnav.envs.mdp.rewards:undesired_contacts
      weight: -1.0
      params: {}
      after_clip: false
    feet_air_time:
      func: resnav.envs.mdp.rewards:FeetAirTime
      weight: 1.0
      params: {}
      after_clip: false
    joint_limits:
      func: resnav.envs.mdp.rewards:joint_pos_limits
      weight: -1.0
      params: {}
      after_clip: false
    base_contact:
      func: resnav.envs.mdp.rewards:base_contact
      weight: -2.0
      params: {}
      after_clip: false
    fall:
      func: resnav.envs.mdp.rewards:fall
      weight: -5.0
      params: {}
      after_clip: true
    foot_in_pit:
      func: resnav.envs.mdp.pits:foot_in_pit
      weight: -2.0
      params: {}
      after_clip: true
  terminations:
    bad_orientation:
      func: resnav.envs.mdp.terminations:bad_orientation
      params: {}
    physics_unstable:
      func: resnav.envs.mdp.terminations:physics_unstable
      params: {}
    out_of_terrain:
      func: resnav.envs.mdp.terminations:out_of_terrain
      params: {}
    base_below_ground:
      func: resnav.envs.mdp.terminations:base_below_ground
      params: {}
  clip_negative_reward: true
  curriculum: true
  max_init_level: 4
  fixed_level: null
  visibility: 0.5
  frictions:
  - 0.5
  - 0.75
  - 1.0
  - 1.25
  added_base_masses:
  - -5.0
  - -1.7
  - 1.7
  - 5.0
  push_interval_s: 15.0
  push_velocity: 1.0
  reset_joint_scale:
  - 0.5
  - 1.5
  reset_base_velocity: 0.5
  pit_starts:
    share: 0.1
    inner: 0.15
    outer: 0.25
    per_tile: 64
  pit_walk_ins:
    share: 0.8
    distance:
    - 0.3
    - 1.0
    speed:
    - 0.4
    - 1.0
    hold_s: 2.0
    yaw_noise: 0.3
    back_out_s: 2.5
    back_out_speed:
    - 0.3
    - 0.8
    episode_s: 5.0
  extra_obs:
    anchor:
      ordinary:
        func: resnav.envs.mdp.anchor:ordinary_step
        params: {}
        scale: 1.0
        noise: 0.0
        clip: null
  nthread: null
train:
  num_steps_per_env: 24
  max_iterations: 1500
  save_interval: 20
  obs_groups:
    actor:
    - actor
    critic:
    - critic
  check_for_nan: true
  algorithm:
    class_name: resnav.rl.anchored_ppo:AnchoredPPO
    num_learning_epochs: 5
    num_mini_batches: 4
    clip_param: 0.2
    gamma: 0.99
    lam: 0.95
    value_loss_coef: 1.0
    entropy_coef: 0.01
    learning_rate: 0.001
    max_grad_norm: 1.0
    schedule: adaptive
    desired_kl: 0.01
    anchor_checkpoint: checkpoints/locomotion/model.pt
    anchor_coef: 1.0
  actor:
    class_name: MLPModel
    hidden_dims:
    - 512
    - 256
    - 128
    activation: elu
    obs_normalization: true
    distribution_cfg:
      class_name: GaussianDistribution
      init_std: 1.0
  critic:
    class_name: MLPModel
    hidden_dims:
    - 512
    - 256
    - 128
    activation: elu
    obs_normalization: true
