# Task D (SPEC §4): cuboid peg 35 x 25 x 60 mm, clearance 0.10 mm, PLA peg in a PLA hole.
name: D
description: cuboid peg 35 x 25 x 60 mm, clearance 0.10 mm, PLA peg in a PLA hole
shape: rectangle
peg:
  size_mm: [35, 25]        # x, y widths
  length_mm: 60
  material: PLA
hole:
  clearance_mm: 0.10   # hole size minus peg size
  depth_mm: 30
  material: PLA
  # Hole frame: origin at the centre of the bore mouth, z out of the hole (up). Reachable with
  # the tool axis vertical, pointing down, in front of the robot on a raised table; at this pose
  # the start configuration is well conditioned for 1 kHz joint impedance (sim/physics/README.md).
  position_m: [0.40, 0.0, 0.20]
  rpy_deg: [0, 0, 0]
success_depth_mm: 25
