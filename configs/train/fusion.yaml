# The fusion ablation budget: how the instruction enters the visual tokens, measured on the shipped
# recipe's data and loss at a short budget (val peak-in-region per relation decides).
#   mapnav train configs/train/fusion.yaml --model sim-small-attn   --out runs/fusion/pooled
#   mapnav train configs/train/fusion.yaml --model sim-small-tokens --out runs/fusion/tokens
#   mapnav bench grounding --data data/grounding-v2 --split val --ablation runs/fusion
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
