"""Shard format round trip: write_shard -> GroundingDataset -> synthesised targets; photometric-only augmentation."""

import json

import numpy as np
import pytest
import torch

from mapnav.errors import MapnavError
from mapnav.tasks import synthesis
from mapnav.robomap.dataset import (KIND_BOX, KIND_EMPTY, KIND_MASK, KIND_POINTS, GroundingDataset, Sample,
                                    photometric_augment, write_shard)


def _frames(n):
    rng = np.random.default_rng(0)
    return rng.integers(0, 255, size=(n, 224, 224, 3), dtype=np.uint8)


def test_write_read_and_target_values(tmp_path):
    mask = np.zeros((224, 224), bool)
    mask[100:120, 50:80] = True
    samples = [
        Sample(0, "free space between the sweepers", "between", KIND_MASK, eval_mask=mask, mask=mask, world_seed=3),
        Sample(1, "the red chair", "at", KIND_BOX, eval_mask=mask, box=(10, 20, 50, 100), world_seed=3),
        Sample(1, "the cones", "at", KIND_POINTS, eval_mask=mask, points=np.array([[30.5, 40.5], [150.5, 60.5]])),
        Sample(0, "the purple giraffe", "absent", KIND_EMPTY, eval_mask=np.zeros((224, 224), bool)),
    ]
    frames = _frames(2)
    write_shard(tmp_path, 0, frames, samples)
    write_shard(tmp_path, 1, frames[:1], samples[:1], split="val")
    manifest = json.loads((tmp_path / "manifest.json").read_text())
    assert [e["split"] for e in manifest["shards"]] == ["train", "val"]
    assert not list(tmp_path.glob("*.tmp*"))

    ds = GroundingDataset(tmp_path, "train")
    assert len(ds) == 4 and ds.texts[ds.text_ids[3]] == "the purple giraffe"
    a, b, c, d = (ds[i] for i in range(4))
    assert torch.equal(a["rgb"], torch.from_numpy(frames[0].transpose(2, 0, 1)))
    assert torch.equal(b["rgb"], torch.from_numpy(frames[1].transpose(2, 0, 1)))
    # mask label: 1 inside, Gaussian fall-off outside (column 85 is 6 px from column 79: exp(-1/2))
    assert a["target"].shape == (1, 224, 224)
    assert float(a["target"][0, 110, 60]) == 1.0
    assert float(a["target"][0, 110, 85]) == pytest.approx(np.exp(-0.5), abs=0.05)
    assert torch.equal(a["eval_mask"], torch.from_numpy(mask))
    np.testing.assert_allclose(b["target"][0].numpy(), synthesis.box_heatmap((10, 20, 50, 100), (224, 224)))
    assert float(c["target"][0, 40, 30]) == pytest.approx(1.0) and float(c["target"][0, 60, 150]) == pytest.approx(1.0)
    assert float(d["target"].max()) == 0.0 and int(d["kind"]) == 0
    assert len(GroundingDataset(tmp_path, "val")) == 1


def test_shard_is_loadable_without_pickle(tmp_path):
    m = np.ones((224, 224), bool)
    path = write_shard(tmp_path, 7, _frames(1), [Sample(0, "x", "at", KIND_MASK, eval_mask=m, mask=m)])
    with np.load(path, allow_pickle=False) as z:
        assert z["text"].dtype.kind == "U" and z["mask_bits"].shape == (1, 224 * 224 // 8)


def test_bad_inputs_are_rejected(tmp_path):
    m = np.ones((224, 224), bool)
    with pytest.raises(MapnavError, match="uint8"):
        write_shard(tmp_path, 0, np.zeros((1, 100, 100, 3), np.uint8), [Sample(0, "x", "at", 0, eval_mask=m)])
    with pytest.raises(MapnavError, match="frame 5"):
        write_shard(tmp_path, 0, _frames(1), [Sample(5, "x", "at", 0, eval_mask=m)])
    with pytest.raises(MapnavError, match="manifest.json"):
        GroundingDataset(tmp_path / "nowhere")


def test_epoch_order_is_a_seeded_permutation(tmp_path):
    m = np.ones((224, 224), bool)
    for i in range(3):
        write_shard(tmp_path, i, _frames(1), [Sample(0, f"t{j}", "at", 0, eval_mask=m) for j in range(5)])
    ds = GroundingDataset(tmp_path)
    o = ds.epoch_order(seed=1, epoch=0)
    assert sorted(o.tolist()) == list(range(15))
    assert np.array_equal(o, ds.epoch_order(seed=1, epoch=0))
    assert not np.array_equal(o, ds.epoch_order(seed=1, epoch=1))


def test_relation_balance_evens_out_relation_frequencies(tmp_path):
    m = np.ones((224, 224), bool)
    for i in range(4):  # per shard: 18 "near", 2 "behind"
        rels = ["near"] * 18 + ["behind"] * 2
        write_shard(tmp_path, i, _frames(1), [Sample(0, f"t{j}", r, 0, eval_mask=m) for j, r in enumerate(rels)])
    ds = GroundingDataset(tmp_path)
    rel = np.asarray(ds.relations)

    def behind_share(b):
        orders = [ds.epoch_order(seed=3, epoch=e, relation_balance=b) for e in range(50)]
        assert all(len(o) == len(ds) for o in orders)
        return float(np.mean([(rel[o] == "behind").mean() for o in orders]))

    assert behind_share(0.0) == pytest.approx(0.1)  # the data's own frequency, a permutation
    assert behind_share(1.0) == pytest.approx(0.5, abs=0.03)  # 72 near vs 8 behind drawn evenly
    assert behind_share(0.5) == pytest.approx(np.sqrt(8) / (np.sqrt(8) + np.sqrt(72)), abs=0.03)  # = 0.25
    o = ds.epoch_order(seed=3, epoch=0, relation_balance=1.0)
    assert np.array_equal(o, ds.epoch_order(seed=3, epoch=0, relation_balance=1.0))  # seeded
    blocks = o.reshape(4, 20) // 20  # still shard-grouped: each run of 20 draws comes from one shard
    assert all(len(set(b.tolist())) == 1 for b in blocks) and sorted(blocks[:, 0].tolist()) == [0, 1, 2, 3]


def test_photometric_augment_keeps_geometry():
    img = torch.zeros(4, 3, 224, 224, dtype=torch.uint8)
    img[:, :, 50:60, 70:90] = 200
    out = photometric_augment(img, torch.Generator().manual_seed(0))
    assert out.shape == img.shape and out.min() >= 0 and out.max() <= 1
    bright = out.mean(dim=1) > out.mean(dim=1).mean(dim=(1, 2), keepdim=True)
    assert torch.equal(bright, (img[:, 0] > 0))  # the bright patch stays where it was
    assert not torch.allclose(out[0], out[1])  # each sample gets its own jitter


def test_by_shard_reads_each_chosen_sample_once_from_its_own_shard(tmp_path):
    m = np.ones((224, 224), bool)
    for k, n in enumerate((3, 1, 4)):  # samples 0-2, 3, 4-7; texts say which global index each is
        first = (0, 3, 4)[k]
        write_shard(tmp_path, k, _frames(1), [Sample(0, f"s{first + j}", "at", KIND_MASK, eval_mask=m, mask=m)
                                              for j in range(n)])
    ds = GroundingDataset(tmp_path, "train")
    assert ds.evenly_spaced(None).tolist() == list(range(8)) and ds.evenly_spaced(3).tolist() == [0, 4, 7]
    with pytest.raises(MapnavError, match="--max-samples must be positive"):
        ds.evenly_spaced(0)
    got = [(lo, local.tolist(), [str(d["text"][j]) for j in local]) for lo, d, local in ds.by_shard(np.array([1, 2, 5]))]
    assert got == [(0, [1, 2], ["s1", "s2"]), (4, [1], ["s5"])]  # the middle shard holds none: not read
    assert [(lo, len(local)) for lo, _, local in ds.by_shard()] == [(0, 3), (3, 1), (4, 4)]  # None: every sample
    # these shards carry no view geometry: ground-plane readers get one line saying what to do
    with pytest.raises(MapnavError, match=r"^shard_00000\.npz in .* has no view geometry or ground labels: regenerate"):
        next(ds.by_shard(ground=True))
