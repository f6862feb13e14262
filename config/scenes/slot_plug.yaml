# A liquid plug in a 2D slot without gravity (isph/scenes/slot_plug.py): the capillary
# rise's meniscus on its own.  SI units; the liquid and wall of capillary_rise.yaml.
#
# geometry.width [m]: slot width w (a whole number of dx); 0.5/0.75/1.0 mm at this dx are
#   the rise's w/dx = 8/12/16
# geometry.plug_length [m]: between the ends' contact lines (default 2w + 8h)
# initial.ends: arc (circular ends at the set angle; settles fastest) or flat
#
# Measure: isph measure plug FILE --json — the ends' apparent angle theta_m, the suction
# p - p_o between them, and jurin_ratio = -(p - p_o) w / (2 sigma cos theta): the h_b/h_J
# a capillary rise in this slot would reach.
scene: slot_plug
dim: 2
numerics:
  dx: 6.25e-5              # m (the rise's coarse dx)
  h_ratio: 3.5
  t_end: 0.1               # s
  pressure_gradient: renormalised
  density_relaxation: 0.05
  shifting: 0.5
fluid:
  rho: 1000.0              # kg/m^3
  sigma: 0.01419           # N/m
  mu: 0.005                # Pa s
wall:
  contact_angle_deg: 30.0
  wetting_model: calibrated
geometry:
  width: 5.0e-4            # m
output:
  every: 0.0025            # s
