task: nav
preset: oracle_bare
env:
  num_envs: 512
  seed: 2
  loco_decimation: 4
  nav_decimation: 5
  max_yaw_rate: 1.0
  min_planar_speed: 0.2
  planar_speed_floor: 0.0
  action_clip: 5.0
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
    noslip_iterations: 3
    ccd_iterations: 35
    ground_friction: 1.0
    pit_walls: false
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
        easy: 3
        hard: 12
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
        easy: 3
        hard: 10
      round_weight: 0.4
      depth:
      - 0.5
      - 1.0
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
  goal:
    min_distance: 1.5
    max_distance: 6.0
    velocity_limit:
    - 0.5
    - 1.0
    episode_length_s:
    - 16.0
    - 20.0
  loco_policy: null
  observations:
    scan:
      foot_scan:
        func: resnav.envs.mdp.observations:foot_scan
        params:
          perceived: true
        scale: 5.0
        noise: 0.1
        clip: null
    proprio:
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
      base_acc_history:
        func: resnav.envs.mdp.nav_observations:base_acc_history
        params: {}
        scale: 0.1
        noise: 0.05
        clip: null
      projected_gravity:
        func: resnav.envs.mdp.observations:projected_gravity
        params: {}
        scale: 1.0
        noise: 0.05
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
      joint_torque_history:
        func: resnav.envs.mdp.nav_observations:joint_torque_history
        params: {}
        scale: 0.05
        noise: 0.05
        clip: null
    map:
      traversability:
        func: resnav.envs.mdp.nav_observations:traversability_map
        params:
          perceived: true
        scale: 1.0
        noise: 0.0
        clip: null
    nav:
      last_action:
        func: resnav.envs.mdp.nav_observations:last_nav_action
        params: {}
        scale: 1.0
        noise: 0.0
        clip: null
      target_position:
        func: resnav.envs.mdp.nav_observations:target_position_b
        params: {}
        scale: 0.2
        noise: 0.0
        clip: null
      target_heading:
        func: resnav.envs.mdp.nav_observations:target_heading_b
        params: {}
        scale: 1.0
        noise: 0.0
        clip: null
      time_left:
        func: resnav.envs.mdp.nav_observations:time_left
        params: {}
        scale: 0.1
        noise: 0.0
        clip: null
      velocity_limit:
        func: resnav.envs.mdp.nav_observations:velocity_limit
        params: {}
        scale: 1.0
        noise: 0.0
        clip: null
    priv_proprio:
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
      base_acc_history:
        func: resnav.envs.mdp.nav_observations:base_acc_history
        params: {}
        scale: 0.1
        noise: 0.0
        clip: null
      projected_gravity:
        func: resnav.envs.mdp.observations:projected_gravity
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
    ext_force:
      directions:
        func: resnav.envs.mdp.nav_observations:external_force_directions
        params: {}
        scale: 1.0
        noise: 0.0
        clip: null
    priv_map:
      traversability:
        func: resnav.envs.mdp.nav_observations:traversability_map
        params:
          perceived: false
        scale: 1.0
        noise: 0.0
        clip: null
  actor_groups:
  - scan
  - proprio
  - map
  - nav
  critic_groups:
  - priv_proprio
  - ext_force
  - priv_map
  - nav
  rewards:
    position_tight:
      func: resnav.envs.mdp.nav_rewards:position_tracking
      weight: 10.0
      params:
        std: 0.5
        window_s: 1.0
      after_clip: false
    position_soft:
      func: resnav.envs.mdp.nav_rewards:position_tracking
      weight: 5.0
      params:
        std: 2.0
        window_s: 2.0
      after_clip: false
    heading:
      func: resnav.envs.mdp.nav_rewards:heading_tracking
      weight: 3.0
      params:
        std: 1.0
        window_s: 2.0
        max_distance: 1.0
      after_clip: false
    stand_still:
      func: resnav.envs.mdp.nav_rewards:stand_still
      weight: 3.0
      params:
        std: 0.2
        window_s: 1.0
        max_distance: 0.5
      after_clip: false
    termination:
      func: resnav.envs.mdp.nav_rewards:termination
      weight: -15.0
      params: {}
      after_clip: false
    base_collision:
      func: resnav.envs.mdp.nav_rewards:base_collision
      weight: -0.5
      params: {}
      after_clip: false
    thigh_collision:
      func: resnav.envs.mdp.nav_rewards:thigh_collision
      weight: -0.2
      params: {}
      after_clip: false
    time:
      func: resnav.envs.mdp.nav_rewards:time_penalty
      weight: -0.25
      params:
        radius: 0.5
      after_clip: false
    progress:
      func: resnav.envs.mdp.nav_rewards:TargetProgress
      weight: 1.0
      params: {}
      after_clip: false
    energy:
      func: resnav.envs.mdp.nav_rewards:energy
      weight: -0.0002
      params: {}
      after_clip: false
    action_rate:
      func: resnav.envs.mdp.nav_rewards:action_rate
      weight: -0.1
      params: {}
      after_clip: false
    action_magnitude:
      func: resnav.envs.mdp.nav_rewards:action_magnitude
      weight: -0.02
      params: {}
      after_clip: false
    loco_tracking:
      func: resnav.envs.mdp.nav_rewards:locomotion_tracking_error
      weight: -0.5
      params: {}
      after_clip: false
    overspeed:
      func: resnav.envs.mdp.nav_rewards:overspeed
      weight: -2.0
      params: {}
      after_clip: false
    yaw_rate:
      func: resnav.envs.mdp.nav_rewards:yaw_rate
      weight: -0.05
      params: {}
      after_clip: false
    heading_misalignment:
      func: resnav.envs.mdp.nav_rewards:heading_misalignment
      weight: -0.2
      params: {}
      after_clip: false
    small_command:
      func: resnav.envs.mdp.nav_rewards:small_command
      weight: -0.5
      params:
        min_speed: 0.2
        radius: 1.0
      after_clip: false
  terminations:
    bad_orientation:
      func: resnav.envs.mdp.terminations:bad_orientation
      params: {}
    base_below_ground:
      func: resnav.envs.mdp.terminations:base_below_ground
      params: {}
    physics_unstable:
      func: resnav.envs.mdp.nav_terminations:physics_unstable
      params: {}
    out_of_terrain:
      func: resnav.envs.mdp.terminations:out_of_terrain
      params: {}
  visibility: 1.0
  visibility_exact: false
  visibility_per_group: false
  success_radius: 0.5
  curriculum: true
  max_init_level: 3
  level_caps: {}
  fixed_level: null
  frictions:
  - 0.5
  - 0.75
  - 1.0
  - 1.25
  added_base_masses:
  - -5.0
  - 0.0
  - 5.0
  randomize_base_collision: true
  contact_every_substep: false
  pit_starts:
    share: 0.0
    inner: 0.15
    outer: 0.25
    per_tile: 64
  nthread: null
  torch_threads: 1
train:
  num_steps_per_env: 48
  max_iterations: 2000
  save_interval: 5
  obs_groups:
    actor:
    - scan
    - proprio
    - map
    - nav
    critic:
    - priv_proprio
    - ext_force
    - priv_map
    - nav
  check_for_nan: true
  algorithm:
    class_name: resnav.rl.latent_ppo:LatentPPO
    num_learning_epochs: 5
    num_mini_batches: 4
    clip_param: 0.2
    gamma: 0.99
    lam: 0.95
    value_loss_coef: 1.0
    entropy_coef: 0.005
    learning_rate: 0.001
    max_grad_norm: 1.0
    schedule: adaptive
    desired_kl: 0.01
    latent_loss_coef: 1.0
  actor:
    class_name: resnav.rl.models:NavActor
    hidden_dims:
    - 128
    activation: elu
    obs_normalization: true
    distribution_cfg:
      class_name: GaussianDistribution
      init_std: 0.5
    encoders:
      scan:
      - 128
      - 64
      proprio:
      - 128
      - 64
      map:
      - 256
      - 64
    mix_dim: 256
    latent_target_dim: 128
    rnn_type: lstm
    rnn_hidden_dim: 256
    rnn_num_layers: 1
  critic:
    class_name: resnav.rl.models:NavCritic
    hidden_dims:
    - 256
    - 128
    activation: elu
    obs_normalization: true
    encoders:
      priv_proprio:
      - 64
      priv_map:
      - 256
      - 64
    mix_dim: 128
