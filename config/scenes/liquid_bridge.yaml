# Liquid bridge between two colliding wet spheres (paper §4, Figs. 15-17).
# Two glass spheres (d = 50 µm, 2500 kg/m³) each carry half of 1072 µm³ of water
# (μ = 0.001 Pa s, σ = 0.071 N/m) as a sessile drop (θ = 90°, the paper gives none) on
# the facing side.  The drops settle for initial.settle_time with the spheres held,
# then the spheres are launched at each other with ±½ initial.approach_velocity; e = 1.
# The run ends once the outcome (agglomerated / ruptured) is decided (monitor.*).
# Wall particles: a shell of the kernel support 2h on a 70° cap only (see the scene doc).
# Paper resolution dx = 0.75 µm; the critical-velocity search runs at 1.5 µm.
#   isph run config/scenes/liquid_bridge.yaml --set initial.approach_velocity=5.0 -o run.h5
#   isph measure bridge run.h5 --json
scene: liquid_bridge
dim: 3
numerics:
  dx: 1.5e-6             # m (paper: 0.75e-6)
  h_ratio: 3.0           # h/dx (paper)
  t_end: 80.0e-6         # s, upper bound: runs normally stop at the outcome
fluid:
  rho: 1000.0            # kg/m³
  mu: 0.001              # Pa s
  sigma: 0.071           # N/m
wall:
  contact_angle_deg: 90.0
geometry:
  sphere_diameter: 50.0e-6    # m
  liquid_volume: 1072.0e-18   # m³, total (half per sphere)
  cap_half_angle_deg: 70.0    # wall particles only on this cap (180 = full shell)
solid:
  density: 2500.0        # kg/m³ (glass)
  restitution: 1.0       # paper: purely elastic
initial:
  approach_velocity: 1.0 # m/s, relative
  settle_time: 3.0e-6    # s, spheres held while the drops settle
output:
  every: 1.0e-6          # s
