# `sage` without the label vote (label_vote.hpp): every label trusted, as the paper does. Used with
# `run_accuracy.py --variant sage-no-vote=sage:bench/configs/no_label_vote.yaml` and
# `sage_icp_kitti --config sage --config-file bench/configs/no_label_vote.yaml` (bench/RESULTS.md,
# "Issue 15: a vote of label groups per voxel").
labels:
  vote_voxel_size: 0
