# Oscillating drop, 3D (paper §3.1, Fig. 2): a prolate spheroid relaxing to a sphere.
# Units arbitrary and consistent: rho = 1, sigma = 1, mu = 0.001.
#
# geometry.major [length]: full length A of the x axis, 2.0 (semi-axis 1.0)
# geometry.minor [length]: full length B of the y and z axes, 1.6 (semi-axes 0.8)
#   Equal-volume sphere: R = (a b^2)^(1/3) = 0.862 (from the particle count in the metric).
# No initial.* keys: the drop starts at rest.
#
# Reference (Eq. 27): T = pi sqrt(rho R^3 / (2 sigma)) = 1.78; decay exp(-5 nu t / R^2).
# t_end = 3 T_exact.  A/dx = 20, h/dx = 3 keeps it to ~2700 particles with ~900
# neighbours each (the brief's h/dx = 3 target); the paper's Fig. 2 used h/dx = 3.75.
# Measure: isph measure oscillation FILE --json
scene: oscillating_drop
dim: 3
numerics:
  dx: 0.1            # A/dx = 20
  h_ratio: 3.0
  t_end: 5.4
fluid:
  rho: 1.0
  sigma: 1.0
  mu: 0.001          # nearly inviscid (Eq. 27 is): Lamb decay 0.007 per unit time
geometry:
  major: 2.0
  minor: 1.6
output:
  every: 0.04
