# The fusion ablation budget: how the instruction enters the visual tokens, measured on the shipped
# recipe's data and loss at a short budget (val peak-in-region per relation decides).
#   mapnav train configs/train/fusion.yaml --model sim-small-attn    --out runs/fusion/pooled
#   mapnav train configs/train/fusion.yaml --model sim-small-tokens2 --out runs/fusion/tokens2
#   mapnav bench grounding --data data/grounding-v2 --split val --weights runs/fusion/<run>/final.safetensors
# Measured (val peak-in-region, 1,523 samples): pooled 0.458, tokens2 0.459 overall; in_front_of 0.07 -> 0.25,
# right_of 0.22 -> 0.35, left_of 0.15 -> 0.18 (see the model card). sim-small-tokens (one layer) was not run.
data: data/grounding-v2
model: sim-small-attn
loss: softmax_ce
steps: 1500
batch_size: 16
lr: 2.0e-3
warmup_steps: 150
min_lr_ratio: 0.02
weight_decay: 0.1
augment_strength: 1.0
seed: 0
val_every: 1500
val_samples: 512
checkpoint_every: 500
refuse_threshold: 0.5
out: runs/fusion/pooled
