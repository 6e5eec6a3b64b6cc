#!/usr/bin/env bash
# Checks that LeRobot's own loader opens what `coherence export --format lerobot` writes.
#
# Builds a Python venv with lerobot 0.6 (dataset codebase v3.0; needs Python >= 3.12 and
# pulls torch, several GB, so it is not part of CI), teaches a short session, exports it,
# and loads the export with `LeRobotDataset`, iterating every frame and checking that
# timestamps grow by exactly one tick within each episode. Then it scores the export and
# the LeRobot-written fixture with `coherence analyze`.
#
#   scripts/check-lerobot.sh [VENV_DIR]      (default: target/lerobot-venv)
#
# Environment: PYTHON (a python3.12 or newer), LEROBOT_SPEC (default 'lerobot[dataset]>=0.6,<0.7').
set -euo pipefail

root="$(cd "$(dirname "$0")/.." && pwd)"
venv="${1:-$root/target/lerobot-venv}"
spec="${LEROBOT_SPEC:-lerobot[dataset]>=0.6,<0.7}"
export HF_HUB_OFFLINE=1 # a missing local file must fail, not send the loader to the Hub
# torchcodec may print a traceback about missing FFmpeg libraries while LeRobot imports it:
# the export has no videos, and LeRobot falls back to pyav; it is harmless here.

find_python() {
    if [[ -n "${PYTHON:-}" ]]; then echo "$PYTHON"; return; fi
    local p
    # A pyenv shim exists for every installed version but runs only the active one: try it.
    for p in python3.13 python3.12; do
        if command -v "$p" >/dev/null 2>&1 && "$p" -c '' 2>/dev/null; then
            command -v "$p"; return
        fi
    done
    if command -v pyenv >/dev/null 2>&1; then
        for v in $(pyenv versions --bare 2>/dev/null | grep -E '^3\.(1[2-9])' | sort -V -r); do
            p="$(pyenv root)/versions/$v/bin/python"
            if [[ -x "$p" ]]; then echo "$p"; return; fi
        done
    fi
    echo "no Python >= 3.12 found: set PYTHON, or install one (e.g. pyenv install 3.12)" >&2
    exit 1
}

if [[ ! -x "$venv/bin/python" ]]; then
    python="$(find_python)"
    echo "== creating $venv with $python"
    "$python" -m venv "$venv"
fi
if ! "$venv/bin/python" -c 'import lerobot' 2>/dev/null; then
    echo "== pip install '$spec' (downloads torch: several GB, takes a while)"
    "$venv/bin/pip" install --progress-bar off "$spec"
fi
"$venv/bin/python" -c 'import importlib.metadata as m; print("lerobot", m.version("lerobot"), "datasets", m.version("datasets"), "pyarrow", m.version("pyarrow"))'

echo "== building coherence"
cargo build --release -q -p coherence-cli --manifest-path "$root/Cargo.toml"
bin="${CARGO_TARGET_DIR:-$root/target}/release/coherence"

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
echo "== teach (3 laps, case 2) and export"
"$bin" teach --case 2 --expertise novice --laps 3 --seed 4 --out "$work/session"
"$bin" export "$work/session" --format lerobot --out "$work/export"
"$bin" export "$work/session" --format lerobot --include-teleop --out "$work/export-teleop"

echo "== loading with LeRobotDataset"
"$venv/bin/python" - "$work/export" "$work/export-teleop" <<'PY'
import sys
from pathlib import Path

import torch
from lerobot.datasets.lerobot_dataset import LeRobotDataset

for root in sys.argv[1:]:
    ds = LeRobotDataset("coherence/export", root=Path(root))
    meta = ds.meta
    print(f"{Path(root).name}: codebase {meta.info.codebase_version}, fps {ds.fps}, "
          f"{ds.num_episodes} episodes, {ds.num_frames} frames, tasks {list(meta.tasks.index)}")
    print("  features:", {k: (v["dtype"], tuple(v["shape"])) for k, v in meta.features.items()})
    print("  state names:", meta.features["observation.state"]["names"])
    assert ds.num_frames == meta.total_frames > 0 and ds.num_episodes == meta.total_episodes > 0
    assert meta.stats is not None and "observation.state" in meta.stats, "meta/stats.json missing"
    n, examples, last = 0, 0, {}
    for i in range(len(ds)):
        f = ds[i]
        ep, fi, ts = int(f["episode_index"]), int(f["frame_index"]), float(f["timestamp"])
        assert f["observation.state"].shape == (8,) and f["action"].shape == (2,)
        assert f["task"] == meta.tasks.index[int(f["task_index"])]
        if ep in last:
            pfi, pts = last[ep]
            assert fi == pfi + 1, (ep, pfi, fi)
            assert abs((ts - pts) - 1 / ds.fps) < 1e-4, (ep, pts, ts)
        else:
            assert fi == 0 and ts == 0.0, (ep, fi, ts)
        last[ep] = (fi, ts)
        examples += bool(f["under_control"])
        n += 1
    assert n == ds.num_frames
    print(f"  iterated {n} frames ({examples} under teacher control); timestamps step by 1/fps "
          f"within each of {len(last)} episodes")
    batch = next(iter(torch.utils.data.DataLoader(ds, batch_size=32)))
    print("  DataLoader batch:", {k: tuple(v.shape) for k, v in batch.items() if hasattr(v, "shape")})
print("LeRobotDataset loads and iterates every exported frame: OK")
PY

echo "== coherence analyze on the export and on the LeRobot-written fixture"
"$bin" analyze "$work/session" --out "$work/a-session" --json | grep -E '^  "(rows|episodes)"'
"$bin" analyze "$work/export" --out "$work/a-export" --json | grep -E '^  "(rows|episodes)"'
"$bin" analyze "$root/crates/analyze/tests/fixtures/lerobot-v3" --operator-col task \
    --out "$work/a-fixture"
cat "$work/a-fixture/operators.csv"
