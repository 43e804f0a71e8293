"""The frozen MiniLM text encoder: pinned hash, offline load, normalised 384-d vectors, per-string cache."""

import numpy as np
import pytest

from mapnav.errors import MapnavError
from mapnav.robomap.text import MINILM_SHA256, TextEncoder, default_model_dir, sha256_file


def test_pinned_hash_matches_the_installed_weights():
    assert sha256_file(default_model_dir() / "model.safetensors") == MINILM_SHA256


def test_hash_mismatch_is_refused():
    enc = TextEncoder(expected_sha256="0" * 64)
    with pytest.raises(MapnavError, match="sha256"):
        enc.encode(["go to the red chair"])


def test_encode_is_normalised_semantic_and_cached():
    enc = TextEncoder()
    e = enc.encode(["free space between the sweepers", "the gap between both sweepers", "go to the red chair"])
    assert e.shape == (3, 384) and e.dtype == np.float32
    np.testing.assert_allclose(np.linalg.norm(e, axis=1), 1.0, atol=1e-5)
    assert e[0] @ e[1] > 0.6 > e[0] @ e[2]
    assert enc.cache_info["size"] == 3
    enc._model = None  # the cache must answer without the model
    enc._load = lambda: (_ for _ in ()).throw(AssertionError("model reloaded"))
    again = enc.encode(["go to the red chair", "free space between the sweepers"])
    np.testing.assert_array_equal(again, e[[2, 0]])
