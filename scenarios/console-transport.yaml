# A dish for the operator console (docs/console.md): a 2 mm ball, and a first short push of
# it to show the run going; then the operator decides (`ferro sim … --console PORT --realtime`).
# Long enough to give several tasks by hand.
name: console-transport
rig: paper
duration_s: 300
task:
  kind: transport
  path: {kind: line, from_mm: [-6, 0], to_mm: [-4, 0], speed_mm_s: 1.111}
initial: {droplet_mm: [-10, 5], ball_mm: [-6, 0]}
ball: {diameter_mm: 2.0}
plant: {seed: 1, camera_noise_mm: 0.05, latency_cycles: 1, disabled_coils: []}
