#!/usr/bin/env bash
# Device call: issue 7's paper-resolution target, the paper's flume (H/dp 10.204) for 25 s simulated, once
# per kernel in $KERNELS (default "cubic", the paper's; ~5 min each, so one kernel per 600 s device call),
# with the wall-time split. Fast math is the CUDA default (session 5): PRECISE=1 adds the first kernel's run
# with SPHWARP_FAST_MATH=0. NOISE=1 adds the run-to-run noise of F at H/dp 4 (Wendland): the same run with dp
# changed by 2.5e-6 (H/dp 4.00001) and one with SPHWARP_FAST_MATH=0 (~2.5 min); KERNELS= (empty) skips the
# 25 s runs. Run after
# .gpu/device-install.sh and .gpu-pyd (pydantic); results into $OUT.
set -uo pipefail
export PYTHONPATH=/tmp/site:$PWD PYTHONUNBUFFERED=1
OUT=${OUT:-/tmp/out}
F="^Warp\|^   \|CUDA warning"
nvidia-smi --query-gpu=name --format=csv,noheader | tee $OUT/gpu.txt
for k in ${KERNELS-cubic}; do  # KERNELS= (empty) skips the 25 s runs
  timeout ${P25_TIMEOUT:-330} python3 benchmarks/flume_convergence.py --device cuda:0 --hdp 10.204 --tmax 25 \
    --set physics.kernel=$k --out /tmp/p25_$k --json $OUT/paper25_$k.json 2>&1 | grep -v "$F" | tail -3 | tee -a $OUT/paper25.txt
done
if [ -n "${PRECISE:-}" ]; then  # the same 25 s run without fast math (first kernel of $KERNELS)
  k=${KERNELS:-cubic}; k=${k%% *}
  SPHWARP_FAST_MATH=0 timeout ${P25_TIMEOUT:-330} python3 benchmarks/flume_convergence.py --device cuda:0 --hdp 10.204 \
    --tmax 25 --set physics.kernel=$k --out /tmp/p25_${k}_precise --json $OUT/paper25_${k}_precise.json 2>&1 | grep -v "$F" | tail -3 | tee -a $OUT/paper25.txt
fi
if [ -n "${NOISE:-}" ]; then
  timeout 150 python3 benchmarks/flume_convergence.py --device cuda:0 --hdp 4 4.00001 --set physics.kernel=wendland \
    --out /tmp/noise --json $OUT/noise.json 2>&1 | grep -v "$F" | tail -4 | tee $OUT/noise.txt
  SPHWARP_FAST_MATH=0 timeout 80 python3 benchmarks/flume_convergence.py --device cuda:0 --hdp 4 --set physics.kernel=wendland \
    --out /tmp/precise --json $OUT/precise.json 2>&1 | grep -v "$F" | tail -3 | tee $OUT/precise.txt
fi
python3 benchmarks/flume_rescore.py $(ls -d /tmp/p25_*/hdp_* /tmp/noise/hdp_* /tmp/precise/hdp_* 2>/dev/null) | tee $OUT/rescore.txt
(cd /tmp && tar czf $OUT/runs.tgz $(ls -d p25_*/*/summary.json p25_*/*/flume.png noise/*/summary.json precise/*/summary.json 2>/dev/null)) || true
true
