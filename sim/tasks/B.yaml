# Task B (SPEC §4): cylinder peg D40 x 50 mm, clearance 0.13 mm, PAM peg in a PLA hole.
name: B
description: cylinder peg D40 x 50 mm, clearance 0.13 mm, PAM peg in a PLA hole
shape: circle
peg:
  size_mm: 40        # diameter
  length_mm: 50
  material: PAM
hole:
  clearance_mm: 0.13   # hole size minus peg size
  depth_mm: 30
  material: PLA
  # Hole frame: origin at the centre of the bore mouth, z out of the hole (up). Reachable with
  # the tool axis vertical, pointing down, in front of the robot on a raised table; at this pose
  # the start configuration is well conditioned for 1 kHz joint impedance (sim/physics/README.md).
  position_m: [0.40, 0.0, 0.20]
  rpy_deg: [0, 0, 0]
success_depth_mm: 25
