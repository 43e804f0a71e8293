# Tried, not shipped (see the model card): the shipped stream fine-tuned on instruction heatmaps of the
# text side's wording (`conditioned`), the wording the grounder conditions the image model on at inference.
# Same data as configs/train/ground-stream.yaml; the best val checkpoint lands in OUT/final.safetensors:
#   mapnav train configs/train/ground-stream-conditioned.yaml
kind: ground_stream
train_data: data/geometry-stream/train
val_data: data/geometry-stream/val
init: mapnav/robomap/weights/robomap-ground-stream.safetensors
width: 32
blocks: 2
steps: 300
batch_size: 32
lr: 5.0e-4
warmup_steps: 25
unknown_rate: 0.15
mirror_rate: 0.0
floor_colour: true
conditioned: true
bf16: true
threads: 1
seed: 0
val_every: 100
out: runs/ground-stream-conditioned
ship: null
