"""The machine a stage records: the CPU model and SIMD flags read from /proc/cpuinfo, as the sweep's manifests and
the benchmarks' headers name it."""

from __future__ import annotations

import platform
from collections.abc import Iterator
from pathlib import Path

import pytest

from graspal.core import machine

TWO_PROCESSORS = """processor\t: 0
vendor_id\t: AuthenticAMD
model name\t: AMD EPYC 9R14
flags\t\t: fpu sse2 avx fma avx2 avx512f avx512_bf16 sha_ni

processor\t: 1
vendor_id\t: AuthenticAMD
model name\t: AMD EPYC 9R14
flags\t\t: fpu sse2 avx fma avx2 avx512f avx512_bf16 sha_ni
"""


@pytest.fixture
def cpuinfo(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    """A /proc/cpuinfo of the test's own, read afresh (cpuinfo() caches the machine's)."""
    path = tmp_path / "cpuinfo"
    monkeypatch.setattr(machine, "CPUINFO", path)
    machine.cpuinfo.cache_clear()
    yield path
    machine.cpuinfo.cache_clear()


def test_the_cpu_is_its_model_and_the_simd_flags_that_change_float_kernels(cpuinfo: Path) -> None:
    cpuinfo.write_text(TWO_PROCESSORS)
    assert machine.cpuinfo() == ("AMD EPYC 9R14", frozenset("fpu sse2 avx fma avx2 avx512f avx512_bf16 sha_ni".split()))
    assert machine.cpu() == "AMD EPYC 9R14 (fma avx2 avx512f avx512_bf16)"  # in SIMD's order; not sse2, not sha_ni


def test_a_cpu_without_avx_or_without_proc_cpuinfo_is_still_named(cpuinfo: Path) -> None:
    cpuinfo.write_text("processor\t: 0\nmodel name\t: Old Core\nflags\t\t: fpu sse2\n")
    assert machine.cpu() == "Old Core (no AVX)"
    machine.cpuinfo.cache_clear()
    cpuinfo.unlink()  # as off Linux
    assert machine.cpu() == "unknown CPU (no AVX)"


@pytest.mark.skipif(not machine.CPUINFO.is_file() or platform.machine() != "x86_64",
                    reason="an x86-64 Linux /proc/cpuinfo names the model and flags (ARM's say Features)")
def test_this_machine_is_named_by_its_own_cpuinfo() -> None:
    model, flags = machine.cpuinfo()
    assert model != "unknown CPU" and "fpu" in flags  # the first processor's lines were read
    assert machine.cpu().startswith(f"{model} (")
