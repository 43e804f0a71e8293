# The shipped model's recipe (2-core CPU, fp32):
#   mapnav datagen data/grounding-v2 --worlds 300 --views 24            # train split, world seeds 0..299
#   mapnav datagen data/grounding-v2 --worlds 20 --views 10 --heldout   # val split (held-out seeds, VAL phrasings)
#   mapnav train configs/train/sim-small.yaml
# Loss was chosen with the ablation budget (configs/train/ablation.yaml), fusion with configs/train/fusion.yaml;
# see the model card.
data: data/grounding-v2
model: sim-small-tokens2      # patchify conv + FiLM + two self/cross-attention layers over the sentence vector
                              # and MiniLM's token features, AHD decoder (k=3, bottleneck 128)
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
out: runs/sim-small-v2
ship: mapnav/robomap/weights/robomap-sim-small.safetensors
