# Environment 4: the goal at (2, -2) hidden behind a 9 m wall.
name: env4_occluded_goal
arena: {size: [20.0, 20.0], wall_height: 0.5}
walls:
  - {center: [0.0, 0.0], length: 9.0, thickness: 0.4, yaw_deg: 45, height: 1.0}
start: {position: [-8.0, 8.0], heading_deg: -45}
goal: {position: [2.0, -2.0], radius: 0.5}
goal_discovery_start: {position: [-8.0, 8.0], heading_deg: -45}
