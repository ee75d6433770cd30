#!/usr/bin/env bash
# Device call: A/B throughput of an older commit against this tree on the same card, in one call.
# Here: `mkdir -p .ab_base; git archive <commit> sphwarp benchmarks/throughput.py configs/flume | xz -9e >
# .ab_base/base.tar.xz` (ignored; carry it with .gpu and .gpu-pyd), then on the device after
# .gpu/device-install.sh: `AB_KERNELS="cubic wendland" bash benchmarks/gpu_ab.sh`.
# Trees alternate per kernel (base, new, base, new ...) so a drift of the card's clock shows as a spread.
# Fast math is the CUDA default since session 5: `export SPHWARP_FAST_MATH=0` to compare with a commit before it.
set -uo pipefail
OUT=${OUT:-/tmp/out}
base=/tmp/ab_base; mkdir -p $base; tar xJf .ab_base/base.tar.xz -C $base
nvidia-smi --query-gpu=name,clocks.max.sm --format=csv,noheader | tee $OUT/gpu_ab.txt
for k in ${AB_KERNELS:-cubic wendland}; do
  for tree in base new; do
    dir=$PWD; [ $tree = base ] && dir=$base
    (cd $dir && PYTHONPATH=/tmp/site:$dir PYTHONUNBUFFERED=1 timeout ${AB_TIMEOUT:-120} python3 benchmarks/throughput.py \
      --device cuda:0 --dp ${AB_DP:-0.0098 0.0049} --kernel $k --seconds ${AB_SECONDS:-2} --repeat 3 \
      --json $OUT/ab_${tree}_$k.json 2>&1 | grep -v "^Warp\|^   \|CUDA warning" | tail -4 | sed "s/^/$tree $k: /" | tee -a $OUT/gpu_ab.txt)
  done
done
true
