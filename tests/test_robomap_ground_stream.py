"""The ground-plane relation stream: shapes, the region loss, fp16 round trip, and its training config."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from mapnav.mapping.ground import GROUND_GRID
from mapnav.robomap.ground_stream import (IN_CHANNELS, STREAM_RELATIONS, UNKNOWN_INDEX, RelationStream, StreamConfig,
                                          coordinate_channels, ground_values, load_stream, region_loss,
                                          relation_index, save_stream)


def test_shapes_and_conditioning():
    torch.manual_seed(0)
    s = RelationStream(StreamConfig(width=16, blocks=1, dilations=(1, 2)))
    x = torch.rand(2, IN_CHANNELS, *GROUND_GRID.shape)
    out = s(x, torch.tensor([relation_index("behind"), UNKNOWN_INDEX]), torch.tensor([0.0, 3.0]))
    assert out.shape == (2, *GROUND_GRID.shape)
    assert STREAM_RELATIONS[-1] == "unknown" and relation_index("nonsense") == UNKNOWN_INDEX
    assert coordinate_channels().shape == (4, *GROUND_GRID.shape)


def test_the_quarter_layout_predicts_every_cell_from_quarter_resolution_features():
    torch.manual_seed(0)
    s = RelationStream(StreamConfig(width=16, dilations=(1, 2), layout="quarter")).eval()
    x = torch.rand(2, IN_CHANNELS, *GROUND_GRID.shape)
    rel, dist = torch.tensor([relation_index("behind"), UNKNOWN_INDEX]), torch.tensor([0.0, 3.0])
    out = s(x, rel, dist)
    assert out.shape == (2, *GROUND_GRID.shape)
    # the head gives each of a 1/4 cell's 4 x 4 sub-cells its own logit (not one upsampled value) ...
    assert len(torch.unique(out[0, :4, :4])) == 16
    # ... and a change in one 4 x 4 patch of the input reaches cells far beyond it (the dilated blocks)
    y = x.clone()
    y[:, :, 64:68, 64:68] += 1.0
    moved = (s(y, rel, dist) - out).abs()[0] > 1e-6
    assert moved[64:68, 64:68].all() and moved[:, :40].any()
    with pytest.raises(ValueError, match="layout"):
        StreamConfig(layout="pyramid")


def test_a_quarter_stream_round_trips_with_its_layout(tmp_path):
    torch.manual_seed(2)
    s = RelationStream(StreamConfig(width=16, dilations=(1,), layout="quarter"))
    save_stream(s, tmp_path / "q.safetensors", {})
    t, doc = load_stream(tmp_path / "q.safetensors")
    assert doc["config"]["layout"] == "quarter" and t.config == s.config
    x = torch.rand(1, IN_CHANNELS, *GROUND_GRID.shape)
    assert torch.allclose(s.eval()(x, torch.tensor([0]), torch.tensor([0.0])),
                          t(x, torch.tensor([0]), torch.tensor([0.0])), atol=0.05)


def test_ground_values_peak_at_the_confidence_and_loss_prefers_the_region():
    logits = torch.zeros(1, 8, 8)
    logits[0, 2, 3] = 5.0
    v = ground_values(logits, torch.tensor([0.7]))
    assert float(v.max()) == pytest.approx(0.7) and tuple(np.unravel_index(int(v.argmax()), (8, 8))) == (2, 3)
    region = torch.zeros(1, 8, 8, dtype=torch.bool)
    region[0, 2, 3] = True
    away = torch.zeros(1, 8, 8)
    away[0, 6, 6] = 5.0
    assert float(region_loss(logits, region)) < float(region_loss(away, region))


def test_fp16_round_trip(tmp_path):
    torch.manual_seed(1)
    s = RelationStream(StreamConfig(width=16, blocks=1, dilations=(1,)))
    save_stream(s, tmp_path / "s.safetensors", {"note": "test"})
    t, doc = load_stream(tmp_path / "s.safetensors")
    assert doc["meta"]["note"] == "test" and doc["config"]["width"] == 16
    x = torch.rand(1, IN_CHANNELS, *GROUND_GRID.shape)
    a = s.eval()(x, torch.tensor([0]), torch.tensor([0.0]))
    b = t(x, torch.tensor([0]), torch.tensor([0.0]))
    assert torch.allclose(a, b, atol=0.05)


def test_a_checkpoint_config_without_the_newer_fields_loads_with_their_defaults_and_a_bad_one_is_refused(tmp_path):
    import json

    from mapnav.errors import MapnavError

    s = RelationStream(StreamConfig(width=16, blocks=1, dilations=(1,)))
    save_stream(s, tmp_path / "s.safetensors", {})
    side = tmp_path / "s.json"
    doc = json.loads(side.read_text())
    for field in ("floor_colour", "layout"):
        doc["config"].pop(field)
    side.write_text(json.dumps(doc))
    t, _ = load_stream(tmp_path / "s.safetensors")
    assert t.config == s.config
    doc["config"]["layout"] = "pyramid"
    side.write_text(json.dumps(doc))
    with pytest.raises(MapnavError, match="not a ground-stream config"):
        load_stream(tmp_path / "s.safetensors")


def test_stream_config_is_recognised_and_validated(tmp_path):
    from mapnav.errors import MapnavError
    from mapnav.robomap.ground_train import load_stream_config
    from mapnav.robomap.train import config_kind

    good = tmp_path / "g.yaml"
    good.write_text("kind: ground_stream\ntrain_data: a\nval_data: b\nsteps: 5\n")
    assert config_kind(good) == "ground_stream" and load_stream_config(good).steps == 5
    bad = tmp_path / "b.yaml"
    bad.write_text("kind: ground_stream\ntrain_data: a\nval_data: b\nstepz: 5\n")
    with pytest.raises(MapnavError, match="stepz.*unknown key.*line 4"):
        load_stream_config(bad)


def test_mirrored_samples_swap_left_and_right_and_keep_the_grid_coordinates():
    from mapnav.robomap.ground_stream import VIEW_CHANNELS
    from mapnav.robomap.ground_train import mirrored

    rows, cols = GROUND_GRID.shape
    x = torch.zeros(3, IN_CHANNELS, rows, cols)
    x[:, VIEW_CHANNELS:] = torch.from_numpy(coordinate_channels())
    x[:, 0, 10, cols - 5] = 1.0  # the instruction's heat on the left (+y)
    region = torch.zeros(3, rows, cols, dtype=torch.bool)
    region[:, 10, cols - 5] = True
    rel = torch.tensor([relation_index("left_of"), relation_index("right_of"), relation_index("behind")])
    mx, mr, mrel = mirrored(x, region, rel, torch.tensor([True, True, False]))
    assert [STREAM_RELATIONS[int(r)] for r in mrel] == ["right_of", "left_of", "behind"]
    assert float(mx[0, 0, 10, 4]) == 1.0 and bool(mr[0, 10, 4]) and not bool(mr[0, 10, cols - 5])
    assert torch.equal(mx[2], x[2]) and torch.equal(mr[2], region[2])  # not flipped
    assert torch.equal(mx[:, VIEW_CHANNELS:], x[:, VIEW_CHANNELS:])  # the grid's coordinates describe the grid
    assert float(x[0, 0, 10, 4]) == 0.0  # the inputs are not changed in place
    # the grid is symmetric about the heading, so a mirrored cell sits at -y
    ys = GROUND_GRID.centres()[1][0]
    assert ys[4] == pytest.approx(-ys[cols - 5])


@pytest.fixture(scope="module")
def sweepers_frame():
    from mapnav.sim.catalogue import load_world
    from mapnav.sim.env import SimEnv

    with SimEnv(load_world("sweepers")) as env:
        env.reset()
        yield env.observe()


def test_the_default_grounder_reasons_on_the_ground_with_the_shipped_stream(sweepers_frame):
    """robomap ships with its relation stream (the test fails, not skips, if the weights are missing):
    a frame with depth gets the stream's ground heatmap, whose height is the grounder's confidence;
    robomap-image and a plain image get none. The navigator's predict + predict_ground of one frame
    run the image model once, on a batch of the instruction and the one category it names."""
    from mapnav.grounding import View, make_grounder
    from mapnav.robomap.ground_stream import SHIPPED_STREAM

    assert SHIPPED_STREAM.is_file() and SHIPPED_STREAM.with_suffix(".json").is_file(), "no shipped ground stream"
    g = make_grounder("robomap")
    assert g.stream is not None and g.offers_ground
    calls = []
    infer = g._infer_224
    g._infer_224 = lambda rgb, texts: calls.append(list(texts)) or infer(rgb, texts)
    text = "free space between the sweepers"
    heat = g.predict(sweepers_frame, text)
    ground = g.predict_ground(sweepers_frame, text)
    assert ground is not None and ground.values.shape == GROUND_GRID.shape
    assert float(ground.values.max()) == pytest.approx(heat.confidence, abs=1e-4)
    assert [sorted(c) for c in calls] == [sorted([text, "go to the sweeper"])]  # one batched forward
    g.predict_ground(sweepers_frame, text)
    assert len(calls) == 1  # the same frame again: answered from the cache
    assert g.predict_ground(View(rgb=sweepers_frame.rgb), text) is None
    assert make_grounder("robomap-image").predict_ground(sweepers_frame, text) is None


def test_stream_data_drops_samples_whose_region_has_no_cell_on_the_grid(tmp_path):
    """A goal beyond the grid gives the region loss no target (0 / 0): such a sample is not trained on."""
    from mapnav.robomap.ground_train import StreamData

    rows, cols = GROUND_GRID.shape
    bits = np.zeros((3, rows * cols // 8), np.uint8)
    bits[0, 5] = 1
    bits[2, 9] = 128
    np.savez(tmp_path / "f.npz", grids=np.zeros((3, 3, rows, cols), np.uint8),
             geometry=np.zeros((1, 2, rows, cols), np.uint8), relation=np.array([0, 1, 2]),
             distance=np.zeros(3, np.float32), confidence=np.ones(3, np.float32), frame=np.zeros(3, np.int64),
             ground_bits=bits)
    d = StreamData(tmp_path / "f.npz")
    assert len(d) == 2 and d.relation.tolist() == [0, 2]
    assert bool(d.regions(np.arange(2)).flatten(1).any(1).all())


def test_floor_colour_inputs_and_the_colours_added_to_old_features_match_precompute(tmp_path, sweepers_frame):
    """A stream with floor_colour reads the view's colours lifted onto the grid (3 more view channels,
    flipped by mirroring); `ensure_colour` adds them to a features file in precompute's frame order."""
    from mapnav.mapping.ground import Lifter, ViewGeometry
    from mapnav.robomap.datagen import DatagenConfig, generate
    from mapnav.robomap.ground_stream import COLOUR_CHANNELS, lifted_colour, stream_ground, stream_inputs
    from mapnav.robomap.ground_train import ImageHeatmaps, ensure_colour, mirrored, precompute
    from mapnav.tasks.seeds import SEED_RANGES

    cfg = StreamConfig(width=16, blocks=1, dilations=(1,), floor_colour=True)
    assert cfg.in_channels == IN_CHANNELS + COLOUR_CHANNELS
    f = sweepers_frame
    lifter = Lifter(ViewGeometry(f.depth, f.K, f.T_world_cam))
    heat = np.zeros(f.rgb.shape[:2], np.float32)
    x = stream_inputs(lifter, heat, [], f.rgb)
    assert x.shape == (cfg.in_channels, *GROUND_GRID.shape)
    colour = lifted_colour(lifter, f.rgb)
    assert np.array_equal(x[5:8], colour) and 0.0 <= colour.min() and colour.max() <= 1.0
    seen = lifter.geometry().floor_visible
    assert colour[:, seen].max() > 0.2 and colour[:, ~seen & (lifter.lift(np.ones_like(heat)) == 0)].max() == 0.0
    with pytest.raises(ValueError, match="rgb"):
        stream_ground(RelationStream(cfg), lifter, heat, None, lambda c: heat)
    # mirroring flips the colour channels with the other view channels, not the coordinates
    t = torch.from_numpy(x)[None]
    mx, _, _ = mirrored(t, torch.zeros(1, *GROUND_GRID.shape, dtype=torch.bool), torch.tensor([0]),
                        torch.tensor([True]), cfg.view_channels)
    assert torch.equal(mx[0, 5:8], t[0, 5:8].flip(-1)) and torch.equal(mx[0, 8:], t[0, 8:])

    data = tmp_path / "views"
    generate(data, DatagenConfig(worlds=1, views_per_world=2, samples_per_view=2, split="val", use="regression",
                                 seed_base=SEED_RANGES["regression"].start + 900, phrasing_split="test"),
             workers=1, progress=False)
    feats = precompute(data, "val", ImageHeatmaps(threads=1), tmp_path / "f.npz", progress=False)
    with np.load(feats) as z:
        arrays = {k: z[k] for k in z.files}
    assert len(arrays["colour"]) == len(arrays["geometry"]) >= 1
    np.savez(tmp_path / "old.npz", **{k: v for k, v in arrays.items() if k != "colour"})
    ensure_colour(data, "val", tmp_path / "old.npz", progress=False)
    with np.load(tmp_path / "old.npz") as z:
        assert np.array_equal(z["colour"], arrays["colour"])


def test_fine_tuning_starts_from_its_init_and_refuses_another_architecture(tmp_path):
    from mapnav.errors import MapnavError
    from mapnav.robomap.ground_train import StreamTrainConfig, initial_stream

    torch.manual_seed(2)
    s = RelationStream(StreamConfig(width=16, blocks=1, dilations=(1,)))
    save_stream(s, tmp_path / "s.safetensors", {})
    cfg = StreamTrainConfig(train_data="a", val_data="b", width=16, blocks=1, dilations=(1,),
                            init=tmp_path / "s.safetensors")
    t = initial_stream(cfg)
    for name, w in s.state_dict().items():  # the init's weights, as stored (fp16)
        assert torch.equal(t.state_dict()[name].float(), w.half().float()), name
    with pytest.raises(MapnavError, match="init .* stream config"):
        initial_stream(cfg.model_copy(update={"width": 32}))
    assert initial_stream(cfg.model_copy(update={"init": None})).config == s.config


def test_conditioned_training_hears_the_instruction_in_the_text_sides_wording():
    """The grounder conditions the image model on the text side's wording at inference; a stream trained
    with `conditioned` sees the heatmaps of the same wording."""
    from mapnav.robomap.ground_train import ImageHeatmaps

    said = ["the floor dividing the two crates", "go to the middle of the two chairs"]
    heard = ImageHeatmaps(threads=1, conditioned=True)
    assert heard.instruction_texts(said) == [heard.grounder.conditioning_text(t) for t in said]
    assert heard.instruction_texts(said) == ["free space between the boxes", "free space between the chairs"]
    assert ImageHeatmaps(threads=1).instruction_texts(said) == said


def test_the_stream_reads_every_goal_but_at_a_flat_area():
    from mapnav.robomap.ground_stream import stream_reads
    from mapnav.tasks.spec import GoalSpec

    def spec(relation, *objects):
        return GoalSpec(relation=relation, objects=list(objects))

    assert not stream_reads(spec("at", "lawn")) and not stream_reads(spec("at", "rug_2"))
    assert stream_reads(spec("at", "chair")) and stream_reads(spec("free_space_in", "lawn"))
    assert stream_reads(spec("near", "lawn")) and stream_reads(spec("at", "grand_piano")) and stream_reads(None)


def test_at_the_lawn_the_ground_heatmap_lies_on_the_lawn():
    """The stream never saw "at" a flat area (its data names `at` for solid objects only) and put this
    goal beside a lamp post 6 m off; the grounder lifts the image heatmap of the lawn instead, peaking at
    its confidence like the stream's."""
    from mapnav.geometry import Pose2D
    from mapnav.grounding import make_grounder
    from mapnav.mapping.ground import rasterise
    from mapnav.sim.catalogue import load_world
    from mapnav.sim.env import SimEnv
    from mapnav.tasks.regions import evaluate
    from mapnav.tasks.spec import GoalSpec

    world = load_world("random-outdoor", 3000106)
    lawn = world.objects_of("lawn")[0]
    pose = Pose2D(14.9, -1.3, float(np.arctan2(lawn.xy[1] + 1.3, lawn.xy[0] - 14.9)))
    g = make_grounder("robomap")
    with SimEnv(world) as env:
        env.reset(pose)
        frame = env.observe()
    text = "i need you at the lawn"
    ground = g.predict_ground(frame, text)
    region = rasterise(evaluate(GoalSpec(relation="at", objects=["lawn"]), world, pose).geometry, ground.T_world_ground)
    i, j = np.unravel_index(int(np.argmax(ground.values)), ground.values.shape)
    assert region[i, j], "the ground peak of 'at the lawn' is off the lawn"
    assert float(ground.values.max()) == pytest.approx(g.predict(frame, text).confidence, abs=1e-4)
