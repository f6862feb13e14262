# Capillary rise in a 2D slot (paper §3.3, Fig. 10, Table 1).  SI units.
# x periodic, y up.  The paper gives neither sigma, rho nor g; this liquid has a
# capillary length l_c = sqrt(sigma/(rho g)) = 1.2026 mm, so that Jurin's height at
# w = 0.50 mm is the paper's 5.01 mm (Jurin at 0.75 / 1.00 mm: 3.34 / 2.51 mm; the
# paper's analytical 2.78 / 1.56 mm do not follow Jurin's 1/w).
#
# geometry.width [m]: slot width w between the plates' inner faces (paper 0.50/0.75/1.00 mm);
#   a whole number of dx
# geometry.depth [m]: reservoir depth D above the bottom wall (whole number of dx)
# geometry.immersion [m]: how far the plates dip below the initial level (< depth)
# geometry.plate_height [m]: plate top above the initial level (default 1.5 Jurin + 4h)
# geometry.plate_thickness [m]: plate thickness (default wall_layers*dx >= 2h)
# geometry.domain_width [m]: periodic length in x (default w + 2t + 10 l_c)
# initial.column_height [m]: initial liquid height in the slot above the level
#   (0 = the paper's flat start)
#
# wall.wetting_model: eq24 (the paper's Eq. 24) or calibrated (isph/wetting.py: s_ls/s_ll
#   such that a sessile drop's macroscopic angle is theta; needs
#   numerics.pressure_gradient: renormalised).  Measured at dx 0.0625 mm, t 0.3 s
#   (heights from the surface, isph measure rise): Eq. 24 -44 % (w 0.5 mm); calibrated
#   -15.1 / -13.2 / -9.2 % (w 0.5 / 0.75 / 1.0 mm), with
#   numerics.density_relaxation: 0.05 as well -9.1 / -1.8 / +1.6 % (1.0 mm at t 0.6 s;
#   see README); at this file's dx (0.03125 mm) w 0.5 mm -2.0 % at 0.3 s, with close
#   particle pairs and a cavity in the column on the way (isph measure packing; README).
# numerics.shifting: 0.5 (opt-in; isph/shifting.py) keeps particle pairs from closing
#   in the column (close pairs 36 -> 5 a frame at dx 0.0625 mm; README).
# numerics.density_relaxation: the slot packs its liquid 5-7 % denser than one particle
#   per dx^2 (slot_fill), which makes the column heavier; 0.05 takes that out.
# fluid.mu: with 0.005 Pa s the column stops wherever it arrives (session 12, dx
#   0.0625 mm, w 0.5 mm, calibrated, alpha 0.05, shifting 0.5: started at 3.8 / 4.6 /
#   5.4 mm it ends at -16.9 / -10.0 / -2.4 %), so the heights quoted above are
#   start-dependent, not equilibria; with 0.001 Pa s (water) both starts meet (-21.3 /
#   -23.3 % at 0.2 s).  Bracket a height by starting above and below Jurin (README).
# numerics.h_ratio: at the paper's 3.5 the calibrated wall grips the liquid: a film of it
#   does not flow below 0.0022-0.0044 sigma/dx; at 3.75 it flows down to 0.00055
#   (benchmarks/film_flow.py), and the dx 0.0625 mm column above reads -18.5 / -16.1 % from
#   3.8 / 5.4 mm (session 13).  At this file's dx the band at 3.75 is still open
#   (-11.2 / +2.5 % at 0.13 s from 4.2 / 5.4 mm, closing slowly; README).
# numerics.wall_pressure: deficit (h/dx 3.75, alpha 0.05, calibrated; session 26): the
#   slot plug holds 1.7-7.9 points more suction at 8-32 dx than the mirror wall, but the
#   w 1.0 mm column at this file's dx still stops where it arrives: -8.5 / +2.3 % at
#   0.15 s started at -15 / +10 % (at dx 0.0625 mm -7.8 / -5.4 % at 0.3 s; README).
# wall.adhesion: smooth (experimental; isph/forces.py) takes the grip away: the film flows
#   and the column no longer depends on its start, but stands lower (dx 0.0625 mm, w 0.5
#   mm: -28 % at h/dx 3.5, -32 % at 3.75; session 14, README).  isph measure rise also
#   reports outer_theta_deg, the plates' outer faces' apparent angle (33-37 deg for 30).
# The slot's own deficit: config/scenes/slot_plug.yaml (the meniscus without reservoir
#   or gravity) holds 0.73 / 0.88 / 0.91 / 0.98 / 1.03 of Jurin's suction at w/dx = 8 /
#   12 / 16 / 24 / 32 (h/dx 3.5; benchmarks/slot_plug.py, session 15, README): a column
#   in a slot narrower than ~6h stands low whatever the wall does.
#
# Reference: Jurin h_b = 2 sigma cos(theta)/(rho g w) (meniscus bottom) and, with the
# meniscus correction, the mean column height h_b + A_men/w (isph/measure/rise.py).
# Measure: isph measure rise FILE --json
scene: capillary_rise
dim: 2
numerics:
  dx: 3.125e-5       # 0.03125 mm (paper)
  h_ratio: 3.5       # paper
  t_end: 0.3         # s
fluid:
  rho: 1000.0        # kg/m^3
  sigma: 0.01419     # N/m  -> l_c = 1.2026 mm
  mu: 0.005          # Pa s: damps the column's oscillation, but arrests it (see fluid.mu above)
gravity: [0.0, -9.81]
wall:
  contact_angle_deg: 30.0
geometry:
  width: 5.0e-4      # m (0.50 mm); also 7.5e-4, 1.0e-3
  depth: 1.0e-3      # m
  immersion: 5.0e-4  # m
initial:
  column_height: 0.0
output:
  every: 0.005       # s
