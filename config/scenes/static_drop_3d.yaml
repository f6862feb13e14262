# Static drop, 3D: a cube of liquid relaxing to a sphere; Young-Laplace jump 2 sigma/R.
# Units arbitrary and consistent: rho = 1, sigma = 1.
#
# geometry.side [length]: side L of the initial cube, 1.6 -> R = L (3/(4 pi))^(1/3) = 0.993
# No initial.* keys: starts at rest.
#
# Reference: p(centre) - p_o = 2 sigma/R = 2.01 (physical pressure, virial removed).
# dx = 0.1, h/dx = 3: 4096 particles.
# Measure: isph measure laplace FILE --json
scene: static_drop
dim: 3
numerics:
  dx: 0.1
  h_ratio: 3.0
  t_end: 6.0
fluid:
  rho: 1.0
  sigma: 1.0
  mu: 0.05
geometry:
  side: 1.6
output:
  every: 0.1
