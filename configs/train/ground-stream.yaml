# The ground-plane relation stream (mapnav/robomap/ground_stream.py) over the frozen shipped image model:
#   mapnav datagen data/geometry-stream/train --worlds 80 --views 12            # train: world seeds 0..79
#   mapnav datagen data/geometry-stream/val --worlds 16 --views 10 --use val    # val: seeds 1,000,000..
#   mapnav train configs/train/ground-stream.yaml
# Precomputes the image model's lifted heatmaps once (OUT/features), then trains the grid network on them.
kind: ground_stream
train_data: data/geometry-stream/train
val_data: data/geometry-stream/val
width: 32
blocks: 2
steps: 1500
batch_size: 32
lr: 2.0e-3
warmup_steps: 100
unknown_rate: 0.15
bf16: true
seed: 0
val_every: 250
out: runs/ground-stream
