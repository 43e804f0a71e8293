# The shipped image model fine-tuned on far and small instances (measured, not shipped: see the model card,
# "Far and small instances: a fine-tune of the image model"):
#   mapnav datagen data/far --worlds 20 --views 10 --heldout                                  # val split
#   mapnav datagen data/far --worlds 200 --views 24 --far-views 0.5 --min-object-pixels 40 --seed-base 300
#   mapnav train configs/train/sim-small-far.yaml
# Half the views face an object from 4 m indoors / 8 m outdoors or more, and objects are named from 40
# pixels (not 150). It reads far instances better (8-12 m: 0.65 against 0.45 of them as their own
# category) but names the wrong category on 2.6x as many instances, and navigates worse.
data: data/far
model: sim-small-tokens2
loss: softmax_ce
steps: 2500
batch_size: 16
lr: 5.0e-4                    # a quarter of the from-scratch rate: starting from trained weights
warmup_steps: 100
min_lr_ratio: 0.05
weight_decay: 0.1
augment_strength: 1.0
relation_balance: 0.7
seed: 1
val_every: 500
val_samples: 512
checkpoint_every: 250
refuse_threshold: 0.5
init: mapnav/robomap/weights/robomap-sim-small.safetensors
bf16: true                    # 0.37 s a step at batch 16 on a 2-core AVX512-BF16 EPYC
out: runs/sim-small-far
