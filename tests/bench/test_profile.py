"""The cold-path profiler (``python -m armctl.bench._profile OUT.json ARGS...``): the
command's exit status, its wall time, and every program JAX compiled, summed per phase."""

import json
import os
import subprocess
import sys


def test_a_profiled_command_records_its_programs_and_their_sums(tmp_path):
    out = tmp_path / "profile.json"
    env_cache = {"ARMCTL_CACHE_DIR": str(tmp_path / "cache")}
    proc = subprocess.run(
        [sys.executable, "-m", "armctl.bench._profile", str(out),
         "model", "pera3-thesis", "--q", "0.1,0.2,0.3"],
        capture_output=True, text=True, env={**os.environ, **env_cache}, timeout=300,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    p = json.loads(out.read_text())
    assert 0 < p["import_s"] < p["wall_s"]
    programs = p["programs"]
    assert programs and p["totals"]["programs"] == len(programs)  # the printed model's JAX
    assert p["totals"]["ops"] == sum(q["ops"] or 0 for q in programs)
    assert all(q["compile_s"] >= 0 and q["trace_s"] >= 0 for q in programs)
    # what no phase holds is summed as "outside the phases"
    assert p["outside"]["name"] == "outside the phases"
