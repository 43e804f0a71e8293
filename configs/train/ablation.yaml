# The ablation budget: every variant trains on the same data for the same steps, then
# `mapnav bench grounding --ablation runs/ablation` scores them on the held-out benchmark set.
#   mapnav train configs/train/ablation.yaml --decoder bilinear --out runs/ablation/bilinear
data: data/grounding
model: sim-small
loss: bce
steps: 1200
batch_size: 16
lr: 2.0e-3
warmup_steps: 100
min_lr_ratio: 0.02
weight_decay: 0.1
augment_strength: 1.0
seed: 0
val_every: 1200
val_samples: 256
checkpoint_every: 400
refuse_threshold: 0.5
out: runs/ablation/ahd
