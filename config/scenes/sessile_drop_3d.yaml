# Sessile drop, 3D (paper §3.2, Figs. 8-9): a hemisphere relaxing on a flat wall.
# Units arbitrary and consistent: rho = 1, sigma = 1.
#
# geometry.radius [length]: radius R0 of the initial hemisphere, 1.0 (R0/dx = 10)
# geometry.wall_width [length]: wall extent along x and y (default: 1.5x the equilibrium
#   base diameter + 4h, at least 2 R0 + 4h)
# No initial.* keys: starts at rest (90 degrees).
# wall.contact_angle_deg [deg]: theta of Eq. 24; paper's 3D set: 30 (wetting), 60.
#
# Reference: apparent angle = theta (Eq. 24).
# Measure: isph measure contact_angle FILE --json
scene: sessile_drop
dim: 3
numerics:
  dx: 0.1
  h_ratio: 3.0
  t_end: 8.0
fluid:
  rho: 1.0
  sigma: 1.0
  mu: 0.05
wall:
  contact_angle_deg: 60.0
geometry:
  radius: 1.0
output:
  every: 0.1
