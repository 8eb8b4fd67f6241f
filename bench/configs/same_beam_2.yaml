# The same-beam penalty (same_beam.hpp): a map point that the same beam left, seen from the sensor
# that captured it within 0.1 deg of the query's elevation, counts twice its distance when the
# nearest neighbour is chosen. Measured in bench/RESULTS.md, "Issue 14: the same beam's trace";
# the setting of `sage` and `kiss-beam` since 2026-12-24 ("Issue 14: the same-beam penalty in
# sage"), so this file now adds it to the configurations that lack it (e.g. `kiss-p2pl`).
association:
  same_beam_factor: 2.0
  same_beam_tolerance_deg: 0.1
