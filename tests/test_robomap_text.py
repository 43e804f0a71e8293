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


def test_token_features_carry_the_sentence_vector_and_real_tokens_only():
    enc = TextEncoder()
    texts = ["the space to the left of the chair", "the space to the right of the chair", "go"]
    pooled = enc.encode(texts)
    feats = enc.encode(texts, tokens=24)
    assert feats.shape == (3, 25, 384) and feats.dtype == np.float32
    np.testing.assert_allclose(feats[:, 0], pooled, atol=1e-5)  # row 0: the sentence vector
    real = np.abs(feats[:, 1:]).sum(-1) > 0
    # [CLS] + words + [SEP]; the batch's padding to its longest text is not copied in
    n_ids = [len(enc._load().tokenize([t])["input_ids"][0]) for t in texts]
    assert real.sum(1).tolist() == n_ids and n_ids[2] == 3
    assert all(real[i, :n].all() for i, n in enumerate(n_ids))
    # pooled, left/right are nearly one vector; the differing word's token features are far apart
    assert pooled[0] @ pooled[1] > 0.95
    a, b = feats[0, 1 + 5], feats[1, 1 + 5]  # token 5 of "[CLS] the space to the LEFT of the chair [SEP]"
    assert a @ b / (np.linalg.norm(a) * np.linalg.norm(b)) < 0.9
    alone = TextEncoder().encode(["go"], tokens=24)  # padding in a batch does not change a text's features
    np.testing.assert_allclose(alone, feats[2:], atol=1e-4)
