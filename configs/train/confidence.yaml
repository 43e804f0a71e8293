# The robomap grounder's confidence calibration (mapnav/robomap/confidence.py), shipped as
# mapnav/robomap/weights/robomap-confidence.json; fitted on the two val sets with the shipped image model
# and text side (it is ignored when either changes: refit it then):
#   mapnav datagen data/geometry-stream/val --worlds 16 --views 10 --use val
#   mapnav datagen data/language-val --worlds 20 --views 10 --use val      # as configs/train/text.yaml makes it
#   mapnav train configs/train/confidence.yaml
# bound: the val share of present targets falsely refused that the thresholds are taken at (0.08 leaves a
# margin under a 0.10 bound on held-out data).
kind: confidence
val_data: [data/geometry-stream/val, data/language-val]
bound: 0.08
min_understanding: 0.9
threads: 1
out: mapnav/robomap/weights/robomap-confidence.json
