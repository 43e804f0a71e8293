"""Each network's inference precision follows the CPU and its own switch (mapnav.robomap.precision)."""

from __future__ import annotations

import importlib

import pytest


@pytest.mark.parametrize("module", ["mapnav.robomap.ground_stream", "mapnav.robomap.model"])
def test_a_network_infers_in_bf16_only_where_the_cpu_computes_bf16_and_its_switch_is_on(module, monkeypatch):
    """Emulated bf16 (a CPU without AMX or AVX512-BF16) was 8x slower than fp32: the default precision
    follows the CPU, and the network's INFERENCE_BF16 False turns bf16 off for it everywhere."""
    net = importlib.import_module(module)
    monkeypatch.setattr(net, "INFERENCE_BF16", True)
    monkeypatch.setattr(net, "native_bf16", lambda: False)
    assert net.inference_bf16() is False
    monkeypatch.setattr(net, "native_bf16", lambda: True)
    assert net.inference_bf16() is True
    monkeypatch.setattr(net, "INFERENCE_BF16", False)
    assert net.inference_bf16() is False
