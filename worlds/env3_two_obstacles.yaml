# Environment 3: two parallel 7 m walls.
name: env3_two_obstacles
arena: {size: [20.0, 20.0], wall_height: 0.5}
walls:
  - {center: [0.0, 4.0], length: 7.0, thickness: 0.4, yaw_deg: 45, height: 1.0}
  - {center: [0.0, -4.0], length: 7.0, thickness: 0.4, yaw_deg: 45, height: 1.0}
start: {position: [-8.0, 8.0], heading_deg: -45}
goal: {position: [7.0, -7.0], radius: 0.5}
goal_discovery_start: {position: [-8.0, 8.0], heading_deg: -45}
