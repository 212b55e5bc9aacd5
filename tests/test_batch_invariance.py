"""A robot's test episode depends only on its own state and commands, not on the robots beside it.

Run in a subprocess with torch's scalar CPU kernels (``ATEN_CPU_CAPABILITY=default``) and MKL's
strict AVX2 code path (``MKL_CBWR=AVX2,STRICT``): the vectorised kernels round the last bit
differently by tensor length, which `docs/results.md` describes, and on AVX-512 Xeons MKL's matrix
products do so by batch size (the locomotion and navigation MLPs). With both pinned, anything
that couples envs (a batch statistic in an observation, a reset or a curriculum that touches the
wrong rows) shows up as a nonzero difference.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

PROBE = """
import json, sys
sys.path.insert(0, "diagnostics")
from batch_invariance import env_gaps
from resnav.eval.course_env import parse_test_envs
(spec,) = parse_test_envs("Obstacles-50")
print(json.dumps(env_gaps("ours", spec, 4, 45)))
"""


def test_robots_end_alike_in_a_batch_of_four_and_of_eight():
    env = {**os.environ, "ATEN_CPU_CAPABILITY": "default", "MKL_CBWR": "AVX2,STRICT"}
    done = subprocess.run([sys.executable, "-c", PROBE], cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    gaps = json.loads(done.stdout.strip().splitlines()[-1])
    assert len(gaps) == 45
    assert gaps[-1]["travelled"] > 0.5, "the robots barely moved: the probe compares nothing"
    for step, gap in enumerate(gaps):
        differing = {k: v for k, v in gap.items() if k != "travelled" and v != 0.0}
        assert not differing, f"robots 0-3 differ at nav step {step} with 4 more robots beside them: {differing}"
