# A narrower ground-plane relation stream over the frozen shipped image model, measured on val, dev and
# dev-b against the shipped one (the model card's "A narrower stream" section), not shipped: the
# shipped recipe (configs/train/ground-stream.yaml, same data) at width 16 with one residual block at 1/2
# resolution, three times the steps. A grid takes a third of the shipped stream's time.
#   mapnav datagen data/geometry-stream/train --worlds 240 --views 12
#   mapnav datagen data/geometry-stream/val --worlds 16 --views 10 --use val
#   mapnav train configs/train/ground-stream-w16.yaml
# To ship it: set `ship: mapnav/robomap/weights/robomap-ground-stream.safetensors`, then
#   python -m mapnav.robomap.model pin mapnav/robomap/weights/robomap-ground-stream.safetensors
kind: ground_stream
train_data: data/geometry-stream/train
val_data: data/geometry-stream/val
width: 16
blocks: 1
steps: 3000
batch_size: 32
lr: 2.0e-3
warmup_steps: 200
unknown_rate: 0.15
mirror_rate: 0.0
floor_colour: true
bf16: true          # where the CPU computes bf16 (AMX / AVX512-BF16); elsewhere fp32 (emulated bf16 is far slower)
threads: 2
seed: 0
val_every: 500
out: runs/ground-stream-w16
ship: null
