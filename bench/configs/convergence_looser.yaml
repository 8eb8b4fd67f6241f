# ICP's convergence criterion at 1.4e-4 instead of 1e-4; see convergence_tighter.yaml. Used with
# `run_accuracy.py --variant kiss-c14=kiss:bench/configs/convergence_looser.yaml`.
registration:
  convergence_criterion: 1.4e-4
