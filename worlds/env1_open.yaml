# Environment 1: the open 20 x 20 m arena (docs/worlds.md).
name: env1_open
arena: {size: [20.0, 20.0], wall_height: 0.5}
walls: []
start: {position: [-8.0, 8.0], heading_deg: -45}
goal: {position: [7.0, -7.0], radius: 0.5}
goal_discovery_start: {position: [-8.0, 8.0], heading_deg: -45}
