#!/usr/bin/env bash
# Device call: flume convergence (H/dp list in $HDP, default "4 6 8") and optionally the hard-case sweep.
# Run on the GPU machine after .gpu/device-install.sh; results into $OUT (a tarball of run summaries and plots).
set -uo pipefail
export PYTHONPATH=/tmp/site:$PWD PYTHONUNBUFFERED=1
OUT=${OUT:-/tmp/out}
HDP=${HDP:-"4 6 8"}
nvidia-smi --query-gpu=name --format=csv,noheader | tee $OUT/gpu.txt
# CONV_SET: extra flume_convergence.py options, e.g. CONV_SET="--set physics.kernel=wendland"
timeout ${CONV_TIMEOUT:-500} python3 benchmarks/flume_convergence.py --device cuda:0 --hdp $HDP --out /tmp/conv ${CONV_SET:-} \
  --json $OUT/convergence.json 2>&1 | grep -v "^Warp\|^   \|CUDA warning" | tee $OUT/convergence.txt
if [ -n "${HARD:-}" ]; then
  timeout ${HARD_TIMEOUT:-240} python3 benchmarks/hard_cases.py --device cuda:0 --out /tmp/hc --json $OUT/hard_cases.json 2>&1 | tail -45 | tee $OUT/hard_cases.txt
fi
(cd /tmp && tar czf $OUT/runs.tgz $(ls -d conv/*/summary.json conv/*/flume.png conv/*/run.h5 hc/*/summary.json 2>/dev/null)) || true
true
