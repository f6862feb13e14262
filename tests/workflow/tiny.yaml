# Tiny end-to-end config for tests/test_workflow.py and tests/test_slurm.py: two coarse
# elliptical-drop runs (about 2 s each), their table, the engine figure and the
# speed-vs-accuracy summary.  Layered on config/config.yaml (workflow/rules/common.smk).
studies: [elliptical]
elliptical:
  quick:
    grid:
      resolution: [24]
      numerics.h_ratio: [2.0, 3.0]
