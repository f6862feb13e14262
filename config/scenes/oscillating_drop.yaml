# Oscillating drop, 2D (paper §3.1, Figs. 2-5): an ellipse relaxing under surface tension.
# Units are arbitrary and consistent (paper §3.1): rho = 1, sigma = 1, mu = 0.001.
#
# geometry.major [length]: full length A of the major axis (x), paper A = 2.0 -> semi-axis 1.0
# geometry.minor [length]: full length B of the minor axis (y), paper B = 1.6 -> semi-axis 0.8
#   ("axis length" read as a diameter: A/dx is then the paper's "particles along the
#   initial major axis length A"; A/dx = 40 at dx = 0.05).
# No initial.* keys: the drop starts at rest.
#
# Reference (Eq. 26): T = 2 pi sqrt(rho R^3 / (6 sigma)), R = equal-area radius of the
# particles (= sqrt(a b) = 0.894 up to the lattice) -> T = 2.17; amplitude decay
# exp(-4 nu t / R^2) (Lamb).  t_end = 3 T_exact.
# Measure: isph measure oscillation FILE --json ; isph measure fluctuation FILE --json
# Resolution study (paper Fig. 4): --set numerics.dx=0.025 (A/dx = 80),
#   --set numerics.h_ratio=1.25 ... 3.75.
scene: oscillating_drop
dim: 2
numerics:
  dx: 0.05           # A/dx = 40
  h_ratio: 3.75      # paper's smoothing resolution
  t_end: 6.6
fluid:
  rho: 1.0
  sigma: 1.0
  mu: 0.001          # nearly inviscid (Eq. 26 is): Oh = 0.001, Lamb decay 0.005 per unit time
geometry:
  major: 2.0
  minor: 1.6
output:
  every: 0.04        # ~55 frames per period
