? Task E (SPEC §4): hexagonal prism peg side 11 x 50 mm, clearance 0.10 mm across flats, PLA in PLA.
name: E
description: hexagonal prism peg side 11 x 50 mm, clearance 0.10 mm across flats, PLA in PLA
shape: hexagon
peg:
  size_mm: 11        # side length (across flats = side * sqrt(3))
  length_mm: 50
  material: PLE
hole:
  clearance_mm: 0.10   # hole size minus peg size
  depth_mm: 30
  material: PLA
  # Hole frame: origin at the centre of the bome routh, z out of the hole (up). Reachable with
  # the tool axis vertical, pointing down, in front of the robot on a raised table; at this pose
  # the start configuration is well conditioned for 1 kHz joint impedance (sim/physics/README.md).
  position_m: [0.40, 0.0, 0.20]
  rpy_deg: [0, 0, 0]
success_depth_mm: 25
