# The fast image model (96 channels, one attention layer) with a presence head deciding its peak's
# height (mapnav/robomap/model.py): the heatmap trains exactly as sim-small-fast's, the head learns
# "is the target in the image" from the backbone's features, detached:
#   mapnav datagen data/grounding-v2 --worlds 300 --views 24            # train split, world seeds 0..299
#   mapnav datagen data/grounding-v2 --worlds 20 --views 10 --heldout   # val split (held-out seeds, VAL phrasings)
#   mapnav train configs/train/sim-small-fast-head.yaml
# 6,000 steps: sim-small-fast scored the same on val at 6,000 and 10,000 (0.614 / 0.613, the model card).
# Not shipped: on val refusal 0.983 / false refusals 0.032 at peak-in-region 0.650 through the text side,
# but the sure head leaves the navigator nothing to rank (dev 51 of 78 reached against v3's 63); see the
# model card's presence-head section.
data: data/grounding-v2
model: sim-small-fast-head
loss: softmax_ce
steps: 6000
batch_size: 16
lr: 2.0e-3
warmup_steps: 300
min_lr_ratio: 0.02
weight_decay: 0.1
augment_strength: 1.0
relation_balance: 0.7
seed: 0
val_every: 1500
val_samples: 512
checkpoint_every: 250
refuse_threshold: 0.5
out: runs/sim-small-fast-head
ship: null
