# sim-small-fast trained with the presence term: the fast image model (96 channels, one attention layer)
# whose own peak learns "there is none here", for the refusal that the fast model lost without it:
#   mapnav datagen data/grounding-v2 --worlds 300 --views 24            # train split, world seeds 0..299
#   mapnav datagen data/grounding-v2 --worlds 20 --views 10 --heldout   # val split (held-out seeds, VAL phrasings)
#   mapnav train configs/train/sim-small-fast-presence.yaml
# 6,000 steps: sim-small-fast scored the same on val at 6,000 and 10,000 (0.614 / 0.613, the model card).
# Not shipped: at weight 1.0 val refusal is 0.989 / false refusals 0.047 (the plain fast model 0.842 / 0.033)
# but peak-in-region 0.383 as worded (plain 0.614); see the model card's presence-term section.
data: data/grounding-v2
model: sim-small-fast
loss: softmax_ce
presence_weight: 1.0          # + BCE of each sample's peak logit against present / absent (losses.py)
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
out: runs/sim-small-fast-presence
ship: null
