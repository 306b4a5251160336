# Materials and friction coefficients shared by every task in this directory.
# A task may add materials under its own `materials:` key or override the coefficient with
# `friction: <mu>`.
#
# Densities are nominal handbook values. Friction coefficients are Coulomb coefficients
# (static = kinetic in the simulator) for dry, clean surfaces, chosen as representative
# mid-range values of published polymer-on-polymer and polymer-on-metal tables; they are
# assumptions, not measurements of the study's parts. Change them here.
materials:
  PAM:
    density_kg_m3: 1400
    note: CNC-machined engineering plastic (acetal/polyamide class)
  PLA:
    density_kg_m3: 1240
    note: FDM-printed polylactic acid
  aluminium:
    density_kg_m3: 2700
    note: CNC-machined aluminium alloy

friction:
  PAM/PLA: 0.30
  PLA/PLA: 0.35
  PAM/aluminium: 0.25
