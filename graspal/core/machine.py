"""The machine a run's times and float rounding depend on: its CPU model, those of its flags that change float
kernels, and the kernels torch dispatches to. 000's CT is measured time, and wider kernels round otherwise, so
every stage records them (graspal.app.orchestrator) and so do the benchmarks' headers."""

from __future__ import annotations

from functools import cache
from pathlib import Path

CPUINFO = Path("/proc/cpuinfo")
SIMD = ("fma", "avx2", "avx512f", "avx512_bf16", "amx_tile")  # the flags that change float kernels' rounding and speed


@cache
def cpuinfo() -> tuple[str, frozenset[str]]:
    """The CPU's model name and flags, from its first processor's lines in /proc/cpuinfo ("unknown CPU" and none
    where the file is absent, as off Linux)."""
    text = CPUINFO.read_text() if CPUINFO.is_file() else ""
    first = text.split("\n\n", 1)[0]
    line = {k.strip(): v.strip() for k, _, v in (x.partition(":") for x in first.splitlines()) if k.strip()}
    return line.get("model name", "unknown CPU"), frozenset(line.get("flags", "").split())


def cpu() -> str:
    """The CPU model and those of its flags in SIMD, as in "AMD EPYC (fma avx2)"."""
    model, flags = cpuinfo()
    return f"{model} ({' '.join(f for f in SIMD if f in flags) or 'no AVX'})"


def kernels() -> str:
    """The CPU kernels torch dispatches to ("AVX2", "AVX512", ...): wider ones round otherwise, and an episode's
    near ties in x* break otherwise from its first queries on; ATEN_CPU_CAPABILITY (with oneDNN's and MKL's own
    caps) holds them narrower."""
    import torch  # loaded with Lightning when a run starts, not by `graspal --help`

    return torch.backends.cpu.get_cpu_capability()
