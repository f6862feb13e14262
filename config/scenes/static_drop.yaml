# Static drop, 2D: a square of liquid relaxing to a circle; Young-Laplace jump sigma/R.
# Units arbitrary and consistent: rho = 1, sigma = 1.
#
# geometry.side [length]: side L of the initial square, 1.6 -> R = L/sqrt(pi) = 0.903
# No initial.* keys: starts at rest.
#
# Reference: p(centre) - p_o = sigma/R = 1.108 with the physical pressure
# p = p_ISPH + P_v (virial removed, Eqs. 22-23; P_v = -17.0 here, 15x the jump).
# mu = 0.05 (Lamb decay 0.25 per unit time) brings the drop to rest by t ~ 6;
# the metric averages the frames with t >= 0.75 t_end.
# Measure: isph measure laplace FILE --json
scene: static_drop
dim: 2
numerics:
  dx: 0.05
  h_ratio: 3.75
  t_end: 10.0
fluid:
  rho: 1.0
  sigma: 1.0
  mu: 0.05
geometry:
  side: 1.6
output:
  every: 0.1
