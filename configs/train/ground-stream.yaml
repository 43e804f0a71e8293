# The ground-plane relation stream (mapnav/robomap/ground_stream.py) over the frozen shipped image model,
# shipped as mapnav/robomap/weights/robomap-ground-stream.safetensors (the default robomap grounder's):
#   mapnav datagen data/geometry-stream/train --worlds 240 --views 12           # train: world seeds 0..239
#   mapnav datagen data/geometry-stream/val --worlds 16 --views 10 --use val    # val: seeds 1,000,000..
#   mapnav train configs/train/ground-stream.yaml
#   python -m mapnav.robomap.model pin mapnav/robomap/weights/robomap-ground-stream.safetensors
# Precomputes the image model's lifted heatmaps once (OUT/features), then trains the grid network on them;
# the best val checkpoint is written to `ship`. Choices made on val (see the model card): 1,000 steps,
# mirror_rate 0 (flipping half of each batch left-right scored the same on val), floor_colour (the view's
# colours lifted onto the grid: 0.919 against 0.905 on a second val set, along 0.679 against 0.634).
kind: ground_stream
train_data: data/geometry-stream/train
val_data: data/geometry-stream/val
width: 32
blocks: 2
steps: 1000
batch_size: 32
lr: 2.0e-3
warmup_steps: 100
unknown_rate: 0.15
mirror_rate: 0.0
floor_colour: true
bf16: true          # where the CPU computes bf16 (AMX / AVX512-BF16); elsewhere fp32 (emulated bf16 is far slower)
threads: 1
seed: 0
val_every: 250
out: runs/ground-stream
ship: mapnav/robomap/weights/robomap-ground-stream.safetensors
