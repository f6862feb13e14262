# Tiny stand-in sweep for tests/test_slurm.py (3 parameter values -> 3 jobs + 1 aggregate).
# Target: results/sweep.csv
sweep:
  name: tiny
  values: [0.5, 1.0, 2.0]
  n: 8          # rows per CSV
