# Free disc (2D) of wall particles in a closed periodic box of fluid: the momentum-
# exchange test of isph.bodies (tests/test_bodies.py).  The disc starts with a velocity
# and spin, the fluid at rest; no gravity, no free surface.  Reference: total linear
# momentum of fluid + disc = M v0 for all time (to round-off).
# geometry.drop_radius instead of the box: a free drop around the disc (then set
# numerics.free_surface: nair_tomar), for angular momentum without periodic images.
scene: sphere_in_box
dim: 2
numerics:
  dx: 1.0e-3             # m
  h_ratio: 3.0
  free_surface: none     # closed periodic domain
  t_end: 0.5             # s
fluid:
  rho: 1000.0            # kg/m³
  mu: 1.0e-3             # Pa s
geometry:
  box: 0.048             # m, periodic box edge
  radius: 0.008          # m, disc radius (full disc of wall particles)
solid:
  density: 2000.0        # kg/m³
initial:
  velocity: [0.01, 0.005]     # m/s
  omega: [0.0, 0.0, 2.0]      # rad/s
output:
  every: 0.1             # s
