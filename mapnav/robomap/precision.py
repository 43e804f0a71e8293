"""Inference precision on this CPU: bf16 autocast where the CPU computes bf16 itself, else fp32.

With bf16 arithmetic units (AMX tiles or AVX512-BF16) oneDNN runs bf16 convolutions and matmuls
natively and faster than fp32; without them it emulates bf16, tens of times slower (on an AVX2-only
EPYC one ground-stream forward took 140 ms in bf16 against 17.5 ms in fp32). Each network has its own
switch beside its inference, on where its accuracy was measured equal in both precisions.
"""

from __future__ import annotations

from functools import lru_cache

import torch


@lru_cache(maxsize=1)
def native_bf16() -> bool:
    """Whether this CPU has bf16 arithmetic units (AMX tiles or AVX512-BF16) that oneDNN uses."""
    checks = [getattr(torch.cpu, name, None) for name in ("_is_amx_tile_supported", "_is_avx512_bf16_supported")]
    return any(bool(check()) for check in checks if check is not None)


__all__ = ["native_bf16"]
