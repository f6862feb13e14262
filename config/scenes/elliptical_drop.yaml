# Monaghan (1994) elliptical drop: free-surface ISPH without surface tension.
# geometry.radius [m]: initial radius R.  initial.strain_rate [1/s]: A0 of u = -A0 x, v = A0 y.
# Reference (REFERENCES.md): at t = 0.0076 s, a = 0.514266, b = 1.944517, p0 = 1221.97 (rho = 1).
scene: elliptical_drop
dim: 2
numerics:
  dx: 0.025          # m
  h_ratio: 3.0       # h/dx
  t_end: 0.0075      # s
fluid:
  rho: 1.0           # kg/m^3
  mu: 0.0            # Pa s (inviscid)
geometry:
  radius: 1.0
initial:
  strain_rate: 100.0
output:
  every: 0.0025      # s
