# isph studies (Nair & Pöschel, Chem. Eng. Sci. 2018).  Keys: config/README.md;
# schema: workflow/schemas/config.schema.yaml (unknown keys are rejected).
#
# A generic study section: the scene (config/scenes/<scene>.yaml), the metrics
# (`isph measure`), which metric fields are the table's measured / reference / error,
# a target |error| for the speed-vs-accuracy table, and per suite (quick, paper) a grid
# (product of axes) and/or cases (a list).  Axes are engine config keys
# (`isph keys SCENE`), or `resolution` (numerics.dx = length / resolution), or
# `periods` / `frames_per_period` (t_end and output.every in units of the drop's
# Rayleigh period, Eqs. 26-27).  `set` holds overrides for every run.

# studies built by `quick` and `paper` (generic ones below, and other engineers'
# sections whose rules `<name>_quick` / `<name>_paper` are then pulled in)
studies:
  - elliptical
  - hydrostatic
  - drop_resolution
  - sigma_scaling
  - drop_3d
  - drop_convergence
  - contact_angle
  - wetting
  - capillary_rise
  - slot_plug
  - laplace
  - stability
  - free_surface_ellipse
  - free_surface_drop
  - pressure_gradient
  - bridge
  - splash

# scene files: <scenes_dir>/<scene>.yaml (relative to the repository)
scenes_dir: config/scenes

# per-run job defaults (a study may override each)
defaults:
  threads: 1          # numba threads per run; in a sweep, 1-thread runs side by side
                      # use 2 cores best (2 processes 1.97x, 2 threads 1.5-2.1x)
  mem_mb: 2000        # -> Slurm --mem
  runtime: 30         # minutes -> Slurm -t

# short names of axes in run ids (results/runs/<study>/<suite>/<run id>.h5)
aliases:
  numerics.h_ratio: hr
  numerics.dt_safety: dts
  numerics.free_surface: fs
  numerics.pressure_gradient: pg
  numerics.wall_pressure: wp
  numerics.density_relaxation: alpha
  fluid.sigma_model: sm
  numerics.dx: dx
  fluid.sigma: sigma
  fluid.rho: rho
  wall.contact_angle_deg: theta
  wall.wetting_model: wm
  resolution: res
  dim: d
  gravity: g
  geometry.width: w

# ------------------------------------------------------------------ engine checks
elliptical:                    # Monaghan (1994) elliptical drop: free-surface PPE alone
  scene: elliptical_drop
  length: 2.0                  # resolution = particles across the initial diameter
  metrics: [ellipse]
  diagnostics: [pressure_noise, spray, volume_change]
  columns:
    measured: ellipse.p_centre
    reference: ellipse.p_centre_exact
    error: ellipse.p_centre_error
  target: 0.05                 # centre pressure within 5 %
  quick:
    grid:
      resolution: [24, 40, 80]
      numerics.h_ratio: [2.0, 3.0]
  paper:
    grid:
      resolution: [40, 80, 160]
      numerics.h_ratio: [1.3, 2.0, 3.0]

hydrostatic:                   # tank at rest under gravity: p = rho g (H - y)
  scene: hydrostatic_tank
  length: 0.1                  # resolution = particles across the depth H
  metrics: [hydrostatic]
  columns:
    error: hydrostatic.max_rel_error
  target: 0.02
  quick:
    grid:
      resolution: [20]
  paper:
    grid:
      resolution: [20, 40, 80]

# ------------------------------------------------------- oscillating drops (§3.1)
drop_resolution:               # Fig. 4 (and Fig. 5 from the same runs)
  scene: oscillating_drop      # ellipse A = 2.0, B = 1.6 at rest, sigma = rho = 1
  length: 2.0                  # resolution = A/dx
  metrics: [oscillation, fluctuation]
  columns:
    measured: oscillation.period
    reference: oscillation.period_exact
    error: oscillation.period_error
  target: 0.05
  quick:
    set: {periods: 3, frames_per_period: 30}
    grid:
      numerics.h_ratio: [1.25, 2.75, 3.75]
      resolution: [20, 40]
  paper:
    set: {periods: 4, frames_per_period: 100}
    grid:
      numerics.h_ratio: [1.25, 1.75, 2.25, 2.75, 3.25, 3.75]
      resolution: [40, 80, 160]
    threads: 4
    runtime: 600

sigma_scaling:                 # Fig. 3: sigma measured from the period vs sigma set
  scene: oscillating_drop
  length: 2.0
  metrics: [oscillation]
  set: {numerics.h_ratio: 3.75}
  columns:
    measured: oscillation.sigma_measured
    reference: fluid.sigma
    error: oscillation.period_error
  target: 0.05
  quick:
    set: {periods: 3, frames_per_period: 30, resolution: 20}
    cases:
      - {fluid.rho: 1.0}
      - {fluid.rho: 10.0}
    grid:
      fluid.sigma: [0.01, 0.1, 1.0, 10.0]
  paper:
    set: {periods: 4, frames_per_period: 60}
    cases:
      - {dim: 2, fluid.rho: 1.0, resolution: 40}
      - {dim: 2, fluid.rho: 10.0, resolution: 40}
      - {dim: 2, fluid.rho: 100.0, resolution: 40}
      - {dim: 3, fluid.rho: 1.0, resolution: 24}
    grid:
      fluid.sigma: [0.001, 0.01, 0.1, 1.0, 10.0]
  runtime: 240

drop_3d:                       # Fig. 2 (3D; its 2D trace is drop_resolution's finest run)
  scene: oscillating_drop      # prolate spheroid A = 2.0, B = 1.6 at rest
  length: 2.0
  metrics: [oscillation]
  columns:
    measured: oscillation.period
    reference: oscillation.period_exact
    error: oscillation.period_error
  target: 0.05
  set: {dim: 3}
  threads: 2
  quick:
    set: {periods: 3, frames_per_period: 30}
    cases:
      - {resolution: 16, numerics.h_ratio: 2.5}
  paper:
    # the paper's symmetric pressure force at A/dx 20 (its sigma is ~0.46 of the set one:
    # period +83 %, README "Status"), and the renormalised one that capillary runs use,
    # as dx halves (A/dx 20, 30, 40) at the issue's h/dx 3 and the paper's Fig. 2 3.75
    # (2 cores: ~2 h in all, the A/dx 40 runs 45-50 min each on one core)
    set: {periods: 4, frames_per_period: 100}
    cases:
      - {resolution: 20, numerics.h_ratio: 3.0, numerics.pressure_gradient: symmetric}
      - {resolution: 20, numerics.h_ratio: 3.0, numerics.pressure_gradient: renormalised}
      - {resolution: 30, numerics.h_ratio: 3.0, numerics.pressure_gradient: renormalised}
      - {resolution: 40, numerics.h_ratio: 3.0, numerics.pressure_gradient: renormalised}
      - {resolution: 20, numerics.h_ratio: 3.75, numerics.pressure_gradient: renormalised}
      - {resolution: 30, numerics.h_ratio: 3.75, numerics.pressure_gradient: renormalised}
      - {resolution: 40, numerics.h_ratio: 3.75, numerics.pressure_gradient: renormalised}
      # s_ll from sigma/chi, chi the relaxed slab's tension (isph/calibration.py; 3D h/dx 3)
      - {resolution: 30, numerics.h_ratio: 3.0, numerics.pressure_gradient: renormalised,
         fluid.sigma_model: slab}
      - {resolution: 40, numerics.h_ratio: 3.0, numerics.pressure_gradient: renormalised,
         fluid.sigma_model: slab}
    threads: 16
    mem_mb: 16000
    runtime: 2880

drop_convergence:              # 2D period against A/dx with the renormalised pressure force
  scene: oscillating_drop      # and the paper's Kirkwood-Buff s_ll at Fig. 4's h/dx 3.75
  length: 2.0                  # (the capillarity issue's 2D target: 2 % at A/dx 40 and 80)
  metrics: [oscillation]
  columns:
    measured: oscillation.period
    reference: oscillation.period_exact
    error: oscillation.period_error
  target: 0.02
  set: {numerics.h_ratio: 3.75, numerics.pressure_gradient: renormalised}
  quick:
    set: {periods: 3, frames_per_period: 30}
    grid:
      resolution: [20, 40]
  paper:
    set: {periods: 4, frames_per_period: 60}
    grid:
      resolution: [20, 40, 80, 120, 160]
    runtime: 240

# ------------------------------------------------------------ wetting (§3.2, §3.3)
contact_angle:                 # Figs. 7 and 8: sessile drops at angles from Eq. 24
  scene: sessile_drop          # semicircle / hemisphere R0 = 1 at rest on a wall
  length: 1.0                  # resolution = R0/dx
  metrics: [contact_angle]
  columns:
    measured: contact_angle.angle_paper
    reference: contact_angle.angle_expected
    error: contact_angle.error_deg
  target: 5.0                  # degrees
  quick:
    set: {resolution: 10, numerics.t_end: 10.0, output.every: 0.2}
    grid:                      # the paper's mirror wall vs the wetting-deficit wall pressure
      numerics.pressure_gradient: [symmetric, renormalised]
      numerics.wall_pressure: [mirror, deficit]
    cases:                     # dewetting drops get gravity (Bond 0.1), as in the paper
      - {dim: 2, wall.contact_angle_deg: 30}
      - {dim: 2, wall.contact_angle_deg: 60}
      - {dim: 2, wall.contact_angle_deg: 90}
      - {dim: 2, wall.contact_angle_deg: 120, gravity: [0.0, -0.1]}
      - {dim: 2, wall.contact_angle_deg: 150, gravity: [0.0, -0.1]}
  paper:
    set: {resolution: 20, numerics.t_end: 15.0, output.every: 0.1}
    cases:
      - {dim: 2, wall.contact_angle_deg: 30}
      - {dim: 2, wall.contact_angle_deg: 60}
      - {dim: 2, wall.contact_angle_deg: 90}
      - {dim: 2, wall.contact_angle_deg: 120, gravity: [0.0, -0.1]}
      - {dim: 2, wall.contact_angle_deg: 150, gravity: [0.0, -0.1]}
      - {dim: 3, wall.contact_angle_deg: 30, resolution: 10, numerics.h_ratio: 3.0}
      - {dim: 3, wall.contact_angle_deg: 60, resolution: 10, numerics.h_ratio: 3.0}
      - {dim: 3, wall.contact_angle_deg: 120, gravity: [0.0, 0.0, -0.1], resolution: 10,
         numerics.h_ratio: 3.0}
    threads: 16
    mem_mb: 16000
    runtime: 2880

wetting:                       # macroscopic angle (cap fit; with gravity the Young-Laplace
                               # profile fit): Eq. 24 vs the calibrated wall
  scene: sessile_drop          # (isph/wetting.py: s_ls/s_ll tabulated at R0/dx = 20;
  length: 1.0                  #  here R0/dx = 10, an independent size)
  metrics: [contact_angle]
  columns:
    measured: contact_angle.angle_macro_late_mean
    reference: contact_angle.angle_expected
    error: contact_angle.error_macro_late_deg
  target: 3.0                  # degrees (issue 3)
  quick:
    set: {resolution: 10, numerics.t_end: 10.0, output.every: 0.2,
          numerics.pressure_gradient: renormalised}
    grid:
      wall.wetting_model: [eq24, calibrated]
    cases:
      - {dim: 2, wall.contact_angle_deg: 30}
      - {dim: 2, wall.contact_angle_deg: 60}
      - {dim: 2, wall.contact_angle_deg: 90}
      - {dim: 2, wall.contact_angle_deg: 120}
      # dewetting on the deficit wall, held down by gravity (Bond 0.5, as its table)
      - {dim: 2, wall.contact_angle_deg: 120, gravity: [0.0, -0.5],
         numerics.wall_pressure: deficit}
      # ... and with density relaxation, which keeps its packing from the base mode
      # (isph/pressure.py; the table has rows of its own for it)
      - {dim: 2, wall.contact_angle_deg: 120, gravity: [0.0, -0.5],
         numerics.wall_pressure: deficit, numerics.density_relaxation: 0.05}
  paper:
    set: {resolution: 40, numerics.t_end: 15.0, output.every: 0.1,
          numerics.pressure_gradient: renormalised}
    grid:
      wall.wetting_model: [eq24, calibrated]
    cases:
      - {dim: 2, wall.contact_angle_deg: 30}
      - {dim: 2, wall.contact_angle_deg: 60}
      - {dim: 2, wall.contact_angle_deg: 90}
      - {dim: 2, wall.contact_angle_deg: 120}
      - {dim: 2, wall.contact_angle_deg: 120, gravity: [0.0, -0.5],
         numerics.wall_pressure: deficit}
      - {dim: 2, wall.contact_angle_deg: 140, gravity: [0.0, -0.5],
         numerics.wall_pressure: deficit}
      - {dim: 2, wall.contact_angle_deg: 150, gravity: [0.0, -0.5],
         numerics.wall_pressure: deficit}
      - {dim: 2, wall.contact_angle_deg: 110, numerics.wall_pressure: deficit,
         numerics.density_relaxation: 0.05}
      - {dim: 2, wall.contact_angle_deg: 120, gravity: [0.0, -0.5],
         numerics.wall_pressure: deficit, numerics.density_relaxation: 0.05}
      - {dim: 2, wall.contact_angle_deg: 140, gravity: [0.0, -0.5],
         numerics.wall_pressure: deficit, numerics.density_relaxation: 0.05}
      - {dim: 2, wall.contact_angle_deg: 150, gravity: [0.0, -0.5],
         numerics.wall_pressure: deficit, numerics.density_relaxation: 0.05}
      # 3D (h/dx 3, the 3D table's): R0/dx 16 against the table's 10 (45-115 deg) and
      # 20 (ratios >= 1: 30 deg and below); t_end and frames as the table's rows
      - {dim: 3, wall.contact_angle_deg: 30, resolution: 16, numerics.h_ratio: 3.0,
         numerics.t_end: 8.0, output.every: 0.25}
      - {dim: 3, wall.contact_angle_deg: 60, resolution: 16, numerics.h_ratio: 3.0,
         numerics.t_end: 8.0, output.every: 0.25}
    runtime: 240

capillary_rise:                # Table 1: rise in a 2D slot, theta = 30 deg
  scene: capillary_rise        # water-like liquid, sigma chosen so Jurin(0.5 mm) = 5.01 mm
  metrics: [rise]
  columns:                     # mean surface height vs Jurin + meniscus (isph measure rise)
    measured: rise.height_mean
    reference: rise.jurin_mean
    error: rise.error
  target: 0.1
  quick:                       # 4-8 particles across the slot: a smoke test of Table 1
    set:
      numerics.dx: 1.25e-4
      numerics.h_ratio: 2.5
      numerics.t_end: 0.15
      output.every: 0.005
      geometry.domain_width: 6.0e-3
    cases:                     # start near Jurin's height to shorten the transient
      - {name: w0.50mm, geometry.width: 0.5e-3, initial.column_height: 5.0e-3}
      - {name: w0.75mm, geometry.width: 0.75e-3, initial.column_height: 3.25e-3}
      - {name: w1.00mm, geometry.width: 1.0e-3, initial.column_height: 2.5e-3}
      # beside the paper's setting: renormalised pressure force, calibrated wall and the
      # one-sided density relaxation (isph/pressure.py) at h/dx 3.5 (a calibrated h/dx)
      - &rise_isph {name: w0.50mm_cal, geometry.width: 0.5e-3, initial.column_height: 4.6e-3,
         numerics.h_ratio: 3.5, numerics.pressure_gradient: renormalised,
         wall.wetting_model: calibrated, numerics.density_relaxation: 0.05}
      - {<<: *rise_isph, name: w0.75mm_cal, geometry.width: 0.75e-3, initial.column_height: 3.2e-3}
      - {<<: *rise_isph, name: w1.00mm_cal, geometry.width: 1.0e-3, initial.column_height: 2.45e-3}
      # the same column started 11 % above Jurin: a column that stops where it arrives
      # (contact-angle hysteresis) reads differently from the two sides.  At this dx both
      # starts settle together (-35 / -34 % at 0.15 s, session 12); at dx 0.0625 mm they
      # do not (README)
      - {<<: *rise_isph, name: w0.50mm_cal_above, geometry.width: 0.5e-3,
         initial.column_height: 5.6e-3}
  paper:                       # the paper: dx = 0.03125 mm, h/dx = 3.5, flat start
    set: {numerics.dx: 3.125e-5, numerics.h_ratio: 3.5, numerics.t_end: 0.3}
    cases:
      - {name: w0.50mm, geometry.width: 0.5e-3}
      - {name: w0.75mm, geometry.width: 0.75e-3}
      - {name: w1.00mm, geometry.width: 1.0e-3}
      # beside it, the calibrated column bracketed from below and above at water's
      # viscosity (at mu 0.005 a column stops wherever it arrives; README, session 12)
      - {<<: *rise_isph, name: w0.50mm_cal_mu1_below, geometry.width: 0.5e-3,
         initial.column_height: 4.6e-3, fluid.mu: 0.001, numerics.shifting: 0.5}
      - {<<: *rise_isph, name: w0.50mm_cal_mu1_above, geometry.width: 0.5e-3,
         initial.column_height: 5.4e-3, fluid.mu: 0.001, numerics.shifting: 0.5}
      # h/dx 3.75: the film at h/dx 3.5 does not flow below 0.0022 sigma/dx, at 3.75 it
      # flows down to 0.00055 (benchmarks/film_flow.py); bracketed from below and above
      # (session 13; README)
      - {<<: *rise_isph, name: w0.50mm_cal375_below, geometry.width: 0.5e-3,
         initial.column_height: 4.2e-3, numerics.h_ratio: 3.75, numerics.shifting: 0.5,
         numerics.t_end: 0.2}
      - {<<: *rise_isph, name: w0.50mm_cal375_above, geometry.width: 0.5e-3,
         initial.column_height: 5.4e-3, numerics.h_ratio: 3.75, numerics.shifting: 0.5,
         numerics.t_end: 0.2}
      # the paper's h/dx 3.5 on wall.adhesion smooth (the wall's tangential force from the
      # continuum of its cells: no grip; session 14, README), bracketed the same way
      - {<<: *rise_isph, name: w0.50mm_smooth_below, geometry.width: 0.5e-3,
         initial.column_height: 4.2e-3, wall.adhesion: smooth, numerics.shifting: 0.5,
         numerics.t_end: 0.2}
      - {<<: *rise_isph, name: w0.50mm_smooth_above, geometry.width: 0.5e-3,
         initial.column_height: 5.4e-3, wall.adhesion: smooth, numerics.shifting: 0.5,
         numerics.t_end: 0.2}
      # the two wider slots on the smooth wall, started near Jurin (session 15, README)
      - {<<: *rise_isph, name: w0.75mm_smooth, geometry.width: 0.75e-3,
         initial.column_height: 3.3e-3, wall.adhesion: smooth, numerics.shifting: 0.5,
         numerics.t_end: 0.15}
      - {<<: *rise_isph, name: w1.00mm_smooth, geometry.width: 1.0e-3,
         initial.column_height: 2.5e-3, wall.adhesion: smooth, numerics.shifting: 0.5,
         numerics.t_end: 0.15}
    threads: 8
    mem_mb: 8000
    runtime: 1440

slot_plug:                     # the rise's meniscus alone: a plug in the slot, no gravity
  scene: slot_plug             # suction on the centreline vs Jurin's -2 sigma cos(theta)/w
  metrics: [plug]              # (= rho g h_b of a rise in the slot; README, session 15)
  columns:
    measured: plug.suction
    reference: plug.suction_jurin
    error: plug.error
  target: 0.03
  quick:                       # w = 8 / 16 / 32 dx at dx 0.0625 mm
    set: {numerics.dx: 6.25e-5, numerics.t_end: 0.04, output.every: 0.0025}
    grid:
      geometry.width: [5.0e-4, 1.0e-3, 2.0e-3]
  paper:                       # Table 1's widths at the paper's dx: 16 / 24 / 32 dx
    set: {numerics.dx: 3.125e-5, numerics.t_end: 0.08, output.every: 0.0025}
    grid:
      geometry.width: [5.0e-4, 7.5e-4, 1.0e-3]
    runtime: 60

laplace:                       # static drop: Young-Laplace jump sigma/R (2D), 2 sigma/R (3D)
  scene: static_drop           # square of side L = 1.6 relaxing to a circle
  length: 1.6                  # resolution = L/dx
  metrics: [laplace]
  columns:
    measured: laplace.dp
    reference: laplace.dp_exact
    error: laplace.error
  target: 0.05
  quick:
    set: {numerics.t_end: 6.0, output.every: 0.2}
    grid:
      resolution: [16, 32]
      numerics.pressure_gradient: [symmetric, renormalised]
      fluid.sigma_model: [kirkwood_buff, slab]
  paper:
    set: {numerics.t_end: 10.0, output.every: 0.1}
    cases:
      - {dim: 2}
      - {dim: 3, threads: 8}
    grid:
      resolution: [32, 64]

# ----------------------------------------------------------- numerics: stability
stability:                     # h/dx x dt safety factor (Eq. 10; > 1 exceeds it)
  scene: oscillating_drop
  length: 2.0
  metrics: [oscillation]
  columns:
    measured: oscillation.period
    reference: oscillation.period_exact
    error: oscillation.period_error
  target: 0.05
  stability_tolerance: null    # (a number: |period error| above it also counts as over-damped)
  quick:
    set: {periods: 2.5, frames_per_period: 30, resolution: 20}
    grid:
      numerics.h_ratio: [1.25, 2.75, 3.75]
      numerics.dt_safety: [0.5, 1.0, 2.0, 4.0]
  paper:
    set: {periods: 4, frames_per_period: 60, resolution: 40}
    grid:
      numerics.h_ratio: [1.25, 1.75, 2.25, 2.75, 3.25, 3.75]
      numerics.dt_safety: [0.25, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0]
  runtime: 240

free_surface_ellipse:          # heuristic free surface vs Nair-Tomar: elliptical drop
  scene: elliptical_drop
  length: 2.0
  metrics: [ellipse]
  diagnostics: [pressure_noise, spray, volume_change]
  columns:
    measured: ellipse.p_centre
    reference: ellipse.p_centre_exact
    error: ellipse.p_centre_error
  target: 0.05
  set: {numerics.h_ratio: 2.0}
  quick:
    set: {resolution: 40}
    grid:
      numerics.free_surface: [nair_tomar, heuristic]
  paper:
    set: {resolution: 160}
    grid:
      numerics.free_surface: [nair_tomar, heuristic]

free_surface_drop:             # heuristic free surface vs Nair-Tomar: oscillating drop
  scene: oscillating_drop
  length: 2.0
  metrics: [oscillation]
  diagnostics: [pressure_noise, spray, volume_change]
  columns:
    measured: oscillation.period
    reference: oscillation.period_exact
    error: oscillation.period_error
  target: 0.05
  set: {numerics.h_ratio: 3.75}
  quick:
    set: {periods: 3, frames_per_period: 30, resolution: 20}
    grid:
      numerics.free_surface: [nair_tomar, heuristic]
  paper:
    set: {periods: 4, frames_per_period: 60, resolution: 80}
    grid:
      numerics.free_surface: [nair_tomar, heuristic]
  runtime: 240

pressure_gradient:             # paper's symmetric pressure force vs the renormalised one,
                               # each with s_ll from sigma (Kirkwood-Buff) or sigma/chi (slab)
  scene: oscillating_drop      # (isph/forces.py): the symmetric form's pressure stress
  length: 2.0                  # lowers the effective sigma; the renormalised carries none
  metrics: [oscillation]
  columns:
    measured: oscillation.sigma_measured
    reference: oscillation.sigma
    error: oscillation.period_error
  target: 0.05
  quick:
    set: {periods: 3, frames_per_period: 30, resolution: 20}
    grid:
      numerics.pressure_gradient: [symmetric, renormalised]
      numerics.h_ratio: [2.75, 3.0, 3.25, 3.75]
      fluid.sigma_model: [kirkwood_buff, slab]
  paper:
    set: {periods: 4, frames_per_period: 60}
    grid:
      numerics.pressure_gradient: [symmetric, renormalised]
      numerics.h_ratio: [2.75, 3.0, 3.25, 3.75]
      fluid.sigma_model: [kirkwood_buff, slab]
      resolution: [40, 80]
  runtime: 240

# ------------------------------------------------- other engineers' studies
# (bridge.smk, splash.smk validate their own sections; defaults live in their files)
bridge:
  # one physical start for every resolution: the drop apices 16 um apart (the scene's
  # default 2h + dx is 7 um at dx = 1 um, where the settling drops overshoot and merge
  # before the spheres move: a "bridge" that ruptures at 14 us with the spheres 18 um apart)
  # and 30 us of settling (3 us left the dx = 1 um drops oscillating: their viscous decay
  # time r^2/(5 nu) is 7 us, and they touched 20 um before contact)
  set: {output.every: 2.0e-6, geometry.gap: 1.6e-5, initial.settle_time: 3.0e-5}
  searches:
    # a verified search at dx = 2 um (the quick suite's `quick` search assumes its
    # bracket ends) for the resolution study
    dx2.0: {dx: 2.0e-6, v_min: 0.05}
    # dx = 1 um: outcomes not monotone in sessions 2-3 (0.1 and 0.2 m/s "ruptured" with
    # the old wetting reach R + link); the bracket ends are run (verify)
    dx1.0: {dx: 1.0e-6, bracket: [0.3, 1.0], v_min: 0.05, runtime: 600, mem_mb: 4000}
    # between 1.5 um (v_c 0.167) and 1 um (0.546): where the jump happens
    dx1.25: {dx: 1.25e-6, bracket: [0.1, 0.7], v_min: 0.05, runtime: 300, mem_mb: 3000}
    # contact-angle sweep at dx = 1.5 um (90 degrees is `search`)
    search_theta60: {dx: 1.5e-6, v_min: 0.05, set: {wall.contact_angle_deg: 60.0}}
    search_theta120: {dx: 1.5e-6, v_min: 0.05, set: {wall.contact_angle_deg: 120.0}}
    # the same search with the renormalised pressure force (see README "Status"; the
    # results in results/bridge_study were run before its eigenvalue bound, session 6)
    search_renorm: {dx: 1.5e-6, v_min: 0.05, set: {numerics.pressure_gradient: renormalised}}
    # session 6: bounded renormalisation + the (experimental) wetting-deficit wall pressure;
    # measured: 0.25 and 0.5 m/s rupture (by detachment), 0.0625-0.125 m/s go unstable
    # (time step collapse at 149-261 us, after contact): no v_c
    search_deficit: {dx: 1.5e-6, v_min: 0.05, set: {numerics.pressure_gradient: renormalised,
                                                     numerics.wall_pressure: deficit}}
    # the renormalised resolution study (session 4): 0.344, 0.367, 0.417 m/s at dx = 1.5,
    # 1.25, 1 um - not converged either (results/bridge_study/README.md)
    dx1.25_renorm: {dx: 1.25e-6, bracket: [0.2, 0.8], v_min: 0.05, runtime: 300, mem_mb: 3000,
                    set: {numerics.pressure_gradient: renormalised}}
    dx1.0_renorm: {dx: 1.0e-6, bracket: [0.3, 1.2], v_min: 0.05, runtime: 600, mem_mb: 4000,
                   set: {numerics.pressure_gradient: renormalised}}
  # resolution study on 2 cores: dx = 2, 1.5, 1.25, 1 um, Richardson from the three
  # finest (the paper's 0.75 um is `dx0.75`: add it on a cluster)
  convergence: {searches: [dx2.0, search, dx1.25, dx1.0]}
splash: {}
