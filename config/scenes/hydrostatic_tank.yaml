# Hydrostatic tank: p(z) = rho g (H - z) after settling; walls hold the fluid.
# geometry.width [m], geometry.depth [m] = H, geometry.height [m] (walls, default 1.2 H),
# geometry.periodic_x: periodic instead of side walls.
scene: hydrostatic_tank
dim: 2
numerics:
  dx: 0.005          # m
  h_ratio: 2.0
  t_end: 1.0         # s
fluid:
  rho: 1000.0
  mu: 0.1            # Pa s: damps the settling transient
gravity: [0.0, -9.81]
geometry:
  width: 0.1
  depth: 0.1
output:
  every: 0.1
