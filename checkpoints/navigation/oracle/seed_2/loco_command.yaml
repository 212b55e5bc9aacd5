# How this navigation policy's actions become locomotion commands (NavigationEnvCfg fields).
planar_speed_floor: 0.45
