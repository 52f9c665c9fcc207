# Environment 2: one obstacle, a 7 m wall across the start-goal line with two 3 m wings.
name: env2_one_obstacle
arena: {size: [20.0, 20.0], wall_height: 0.5}
walls:
  - {center: [0.0, 0.0], length: 7.0, thickness: 0.4, yaw_deg: 45, height: 1.0}
  - {center: [2.089, 3.911], length: 3.0, thickness: 0.4, yaw_deg: 105, height: 1.0}
  - {center: [-2.370, -3.647], length: 3.0, thickness: 0.4, yaw_deg: 105, height: 1.0}
start: {position: [-8.0, 8.0], heading_deg: -45}
goal: {position: [7.0, -7.0], radius: 0.5}
goal_discovery_start: {position: [-8.0, 8.0], heading_deg: -45}
