# Splash crown, preview: the paper's drop, film, speed and liquid (see splash_crown.yaml) at a
# resolution a 2-core machine runs in under an hour on one thread.
#   dx = 0.1 mm (paper 0.05): D = 30 dx, film = 4 layers; h/dx = 2 (paper 3) -> ~270
#   neighbours a particle instead of ~900, 4 wall layers; L = 9 mm (3 D); t_end = 2 ms
#   (t̂ = 1.2: the crown base, r_b ≈ 1.25 D √t̂, is then ~0.5 mm from the film wave of its
#   periodic images); PPE tolerance 1e-6 (default 1e-8).  79,128 particles (46,728 fluid).
# What it can show: the ejecta sheet, the crown wall and the growth of its base radius
# r_b(t) (inertial, resolved by ~4 particles across the film); the trajectories of film
# particles.  What it cannot: the fingers — the crown sheet is 1–2 particles thick and the
# rim ~2 dx, so the capillary rim instability is unresolved; the azimuthal spectrum is
# dominated by the lattice's fourfold symmetry (modes 4, 8, 12, …).  Full domain, no
# symmetry planes (odd modes are not suppressed).
scene: splash_crown
dim: 3
numerics:
  dx: 1.0e-4           # m
  h_ratio: 2.0         # h/dx
  t_end: 2.0e-3        # s
  ppe_tol: 1.0e-6
fluid:
  rho: 985.0           # kg/m^3
  mu: 2.0e-3           # Pa s
  sigma: 0.03505       # N/m
gravity: [0.0, 0.0, -9.81]
geometry:
  drop_diameter: 3.0e-3
  film_thickness: 4.0e-4
  trough_width: 9.0e-3
initial:
  impact_velocity: 1.8
output:
  every: 1.0e-4        # s (20 frames)
