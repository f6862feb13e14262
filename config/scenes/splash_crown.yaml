# Splash crown at the paper's resolution (Nair & Pöschel 2018, §3.4, Figs. 11–14).
# A D = 3 mm drop hits a 0.4 mm film at 1.8 m/s; square trough periodic in x and y, a bottom
# wall of ceil(2h/dx) = 6 particle layers.  Not runnable on a 2-core machine: see
# config/scenes/splash_crown_preview.yaml and workflow/rules/splash.smk (rule splash_paper,
# Slurm profile) for the projected particle count, memory and wall time.
#
# Material: σ = 0.03505 N/m (paper, milk of Krechetnikov & Homsy 2009).  ρ and μ are not in the
# paper.  ρ = 985 kg/m³ is the density implied by BOTH of the paper's Weber numbers
# (We_drop = ρV²D/σ = 273 and We_film = ρV²h_f/σ = 36.5 each give ρ ≈ 985); whole milk is
# ≈ 1030 kg/m³ (We = 286) — set fluid.rho: 1030.0 for that.  μ = 2 mPa·s (milk), Re ≈ 2660.
# Trough side L = 15 mm = 5 D (not given in the paper): the crown base (r_b ≈ 1.25 D √t̂ in
# the coarse runs) stays 1 mm inside L/2 up to t_end = 4.5 ms (t̂ = 2.7).
scene: splash_crown
dim: 3
numerics:
  dx: 5.0e-5           # m  (paper: 0.05 mm)
  h_ratio: 3.0         # h/dx (paper: 3.0)
  t_end: 4.5e-3        # s
fluid:
  rho: 985.0           # kg/m^3 (see above)
  mu: 2.0e-3           # Pa s
  sigma: 0.03505       # N/m
wall:
  contact_angle_deg: 90.0   # film on its own wall: irrelevant for the splash
gravity: [0.0, 0.0, -9.81]
geometry:
  drop_diameter: 3.0e-3     # m
  film_thickness: 4.0e-4    # m
  trough_width: 1.5e-2      # m
initial:
  impact_velocity: 1.8      # m/s
output:
  every: 2.5e-4             # s (18 frames)
