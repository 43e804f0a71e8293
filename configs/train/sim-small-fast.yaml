# A faster image model for the forward-vs-render budget: the shipped recipe with 96 channels and one
# attention layer (8.3 ms a forward against 12.8 ms, beside a 14.5 ms render, 2 threads):
#   mapnav datagen data/grounding-v2 --worlds 300 --views 24            # train split, world seeds 0..299
#   mapnav datagen data/grounding-v2 --worlds 20 --views 10 --heldout   # val split (held-out seeds, VAL phrasings)
#   mapnav train configs/train/sim-small-fast.yaml
# Not shipped: the confidence, the ground stream and the navigation figures were made with the shipped model.
data: data/grounding-v2
model: sim-small-fast        # 96 channels, one self/cross-attention layer, token features, AHD decoder
loss: softmax_ce              # spatial softmax CE + a per-pixel BCE term (calibrated peaks); see losses.py
steps: 10000
batch_size: 16
lr: 2.0e-3                    # small model from scratch: far above the paper's 3e-5 fine-tuning rate
warmup_steps: 300
min_lr_ratio: 0.02
weight_decay: 0.1
augment_strength: 1.0
relation_balance: 0.7         # relation r drawn in proportion to count_r ** 0.3 (behind is 1 % of the data)
seed: 0
val_every: 2500
val_samples: 512
checkpoint_every: 250
refuse_threshold: 0.5         # used for val monitoring; the shipped threshold is calibrated on val at the end
out: runs/sim-small-fast
ship: null                    # a candidate, not shipped (see the model card)
