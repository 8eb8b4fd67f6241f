# ICP's convergence criterion at 0.7e-4 instead of 1e-4: an equally good setting whose poses
# differ from the default's only by where each registration stops. The spread of its ratios to
# `kiss` is the resolution of the accuracy tables (bench/RESULTS.md, "How far apart two equally
# good configurations land"). Used with
# `run_accuracy.py --variant kiss-c07=kiss:bench/configs/convergence_tighter.yaml`.
registration:
  convergence_criterion: 0.7e-4
