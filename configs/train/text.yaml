# The text side (what an instruction asks for): a small transformer adapter over MiniLM's frozen
# contextual token features (all six of its layers run frozen, once per training sentence), with
# relation and referent heads, trained text-only on the training grammar (mapnav/tasks/grammar.py) and
# the TRAIN templates; the step kept is the best on VAL sentences. Chosen on val against the adapter
# over MiniLM's embedding layer only (minilm_layers: 0) and against fine-tuning MiniLM's top layer
# (minilm_layers: 6, tuned_layers: 1, tuned_lr: 1.0e-4): see the model card.
# Then, on val images, whether the image model hears the understood goal in its canonical TRAIN
# wording (and above which understanding confidence) is chosen against the words as said, and the
# refusal threshold is calibrated with that choice:
#   mapnav datagen data/language-val --worlds 20 --views 10 --heldout   # val: held-out seeds, VAL phrasings
#   mapnav train configs/train/text.yaml
# After the image model changes, `mapnav train configs/train/text.yaml --calibrate-only` redoes only that
# choice and threshold for it (the text side's weights stay).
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
minilm_layers: 6             # the adapter reads MiniLM's last layer (frozen)
tuned_layers: 0
out: mapnav/robomap/weights/robomap-text.safetensors
calibrate_image: mapnav/robomap/weights/robomap-sim-small.safetensors
calibrate_data: data/language-val
min_confidence_candidates: [0.9, 0.6, 0.0]
# Val false refusals <= 0.085: the 0.10 bound less a one-sided 95 % binomial margin for val's 1,007
# present samples (1.645 * sqrt(0.1 * 0.9 / 1007) = 0.016), so that the bound holds off val too.
max_false_refusal: 0.085
