# Sessile drop, 2D (paper §3.2, Fig. 7): a semicircle relaxing on a flat wall.
# Units arbitrary and consistent: rho = 1, sigma = 1 (as the oscillating drop, paper:
# "resolution and geometry of the drop is similar to the previous validation case").
#
# geometry.radius [length]: radius R0 of the initial semicircle, 1.0 (R0/dx = 20)
# geometry.wall_width [length]: wall extent along x; default (null) = 1.5x the
#   equilibrium base width + 4h, at least 2 R0 + 4h
# No initial.* keys: starts at rest (90 degrees).
# wall.contact_angle_deg [deg]: theta of Eq. 24, s_ls = s_ll (1 + cos theta)/2.
# wall.wetting_model: eq24 (the paper) or calibrated: s_ls/s_ll from the table of
#   isph/wetting.py, so that the drop's macroscopic (cap-fit) angle is theta; Eq. 24's
#   drops meet the wall at theta only within ~h of the contact line (cap fit 56/89/125
#   deg for 30/60/90 at R0/dx 20, renormalised).  Tabulated: 2D, renormalised, mirror
#   wall, h/dx 3, 3.5, 3.75, theta 20-124 deg (h/dx 3: 27-124); 3D h/dx 3, 45-115 deg
#   (--set dim=3 --set numerics.h_ratio=3 --set numerics.dx=0.125), e.g.
#   --set numerics.pressure_gradient=renormalised --set wall.wetting_model=calibrated;
#   2D deficit wall (--set numerics.wall_pressure=deficit), h/dx 3.75, 41-158 deg, above
#   115 deg measured with gravity (Bond 0.5) and refused without it, e.g.
#   --set wall.contact_angle_deg=150 --set 'gravity=[0, -0.5]' (151.8 deg at R0/dx 40;
#   isph/wetting.py).  With --set numerics.density_relaxation=0.05 as well (its own
#   rows: 24-166 deg) the deficit wall holds its angles to finer drops (120 deg: 120.2 /
#   120.4 at R0/dx 40 / 60; without it 122.6 / 123.7; README).  Under gravity
#   `isph measure contact_angle` adds the Young-Laplace profile fit (angle_gravity_fit;
#   angle_macro = it, or the cap fit without gravity).
# geometry.shape: cap (default) or film (a flat periodic layer of thickness radius).
#   Paper's set: 30, 60, 90, 150.  For theta > 90 add gravity to keep the drop down, e.g.
#   --set wall.contact_angle_deg=150 --set 'gravity=[0, -0.1]'  (Bond rho g R0^2/sigma = 0.1)
#   (measured at this resolution with Eq. 24: at 150 deg the drop jumps off with Bo = 0.1,
#   and with Bo = 1 it comes back but rests ~3 dx above the wall on the wall particles'
#   pressure: `isph measure contact_angle` then reports detached: true and no angle)
#
# Reference: apparent angle = theta (Eq. 24).
# Measure: isph measure contact_angle FILE --json
scene: sessile_drop
dim: 2
numerics:
  dx: 0.05
  h_ratio: 3.75
  t_end: 15.0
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
