# The text side (what an instruction asks for): a small transformer over MiniLM's frozen token
# embeddings with relation and referent heads, trained text-only on the training grammar
# (mapnav/tasks/grammar.py) and the TRAIN templates; the step kept is the best on VAL sentences.
# Then, on val images, whether the image model hears the understood goal in its canonical TRAIN
# wording (and above which understanding confidence) is chosen against the words as said, and the
# refusal threshold is calibrated with that choice:
#   mapnav datagen data/language-val --worlds 20 --views 10 --heldout   # val: held-out seeds, VAL phrasings
#   mapnav train configs/train/text.yaml
kind: text
steps: 800
batch_size: 128
lr: 2.0e-3
warmup_steps: 100
weight_decay: 0.05
pool: 20000                  # distinct training sentences (deterministic per seed)
template_share: 0.25         # a quarter worded by TRAIN templates, the rest by the grammar
seed: 0
val_samples: 1000
val_every: 100
width: 128
layers: 2
heads: 4
ff: 256
dropout: 0.1
out: mapnav/robomap/weights/robomap-text.safetensors
calibrate_image: mapnav/robomap/weights/robomap-sim-small.safetensors
calibrate_data: data/language-val
min_confidence_candidates: [0.9, 0.6, 0.0]
