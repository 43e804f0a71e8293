# sim-small-fast with the presence term switched on halfway: the first 3,000 steps are the plain fast
# recipe (localisation), the last 3,000 add the peak's level at half weight (refusal):
#   mapnav datagen data/grounding-v2 --worlds 300 --views 24            # train split, world seeds 0..299
#   mapnav datagen data/grounding-v2 --worlds 20 --views 10 --heldout   # val split (held-out seeds, VAL phrasings)
#   mapnav train configs/train/sim-small-fast-presence-late.yaml
# With the term from the first step at weight 1.0 (sim-small-fast-presence.yaml) val refusal was 0.989 but
# peak-in-region fell from 0.614 to 0.383. Switched on halfway it still fell, to 0.444 (refusal 0.959 at
# <= 10 % false refusals); not shipped, see the model card's presence-term section.
data: data/grounding-v2
model: sim-small-fast
loss: softmax_ce
presence_weight: 0.5          # + BCE of each sample's peak logit against present / absent (losses.py)
presence_from: 3000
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
out: runs/sim-small-fast-presence-late
ship: null
