# The robomap grounder's confidence calibration (mapnav/robomap/confidence.py), shipped as
# mapnav/robomap/weights/robomap-confidence.json; fitted on the two val sets with the shipped image model
# and text side (it is ignored when either changes: refit it then):
#   mapnav datagen data/geometry-stream/val --worlds 16 --views 10 --use val
#   mapnav datagen data/language-val --worlds 20 --views 10 --use val      # as configs/train/text.yaml makes it
#   mapnav train configs/train/confidence.yaml
# bound: the val share of present targets falsely refused that the thresholds are taken at (0.08 leaves a
# margin under a 0.10 bound on held-out data).
# rules: the evidence rules val chooses from (mapnav/robomap/confidence.py). "referents" (the named objects'
# presence alone where there is one) refuses best on val (0.971 against 0.931 with the absent reading) but
# not in the loop, where a far bench or hydrant is seen faintly: on dev / dev-b it reached 63 / 59 of 78
# with 7 / 7 false refusals, against 63 / 60 and 4 / 6 for "larger+absent" (shipped before: 62 / 60, 5 / 6).
# So the loop (dev, dev-b) keeps it out of the candidates.
kind: confidence
val_data: [data/geometry-stream/val, data/language-val]
bound: 0.08
min_understanding: 0.9
rules: [larger, larger+absent]
threads: 1
out: mapnav/robomap/weights/robomap-confidence.json
