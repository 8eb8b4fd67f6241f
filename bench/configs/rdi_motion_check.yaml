# RDI's motion check on (DynamicRemovalSetting::motion_check, gate 0.2 m, support 0.9): a vehicle
# that the landmark rule calls moving is kept when the previous scan shows it standing still.
# Used with `run_accuracy.py --variant sage-motion=sage:bench/configs/rdi_motion_check.yaml`.
dynamic_removal:
  motion_check: true
  motion_gate: 0.2
  min_support: 0.9
