# The shipped model's recipe: `mapnav train configs/train/sim-small.yaml` (2-core CPU, fp32).
# Step time measured at batch 16 on 2 threads ~0.25-0.35 s -> 6000 steps fit well inside 60 min.
data: data/grounding          # written by `mapnav datagen`
model: sim-small              # patchify conv + FiLM backbone, AHD decoder (k=3, bottleneck 128)
loss: bce                     # the paper's pixel-wise BCE
steps: 6000
batch_size: 16
lr: 2.0e-3                    # small model from scratch: far above the paper's 3e-5 fine-tuning rate
warmup_steps: 300
min_lr_ratio: 0.02
weight_decay: 0.1
augment_strength: 1.0
seed: 0
val_every: 500
val_samples: 512
checkpoint_every: 250
refuse_threshold: 0.5
out: runs/sim-small
ship: mapnav/robomap/weights/robomap-sim-small.safetensors
