#!/bin/bash
# Sloshing sweep at dp = 0.04 (each run ~30-60 s on one CPU core); results in runs/sloshing/<name>.txt
cd "$(dirname "$0")/.."
mkdir -p runs/sloshing
run() { name=$1; shift; python validation/sloshing.py "$@" > runs/sloshing/$name.txt 2>&1; }
run dp04_coefh10 --dp 0.04 --coefh 1.0
run dp04_wend --dp 0.04 --kernel wendland
run dp04_alpha0 --dp 0.04 --alpha 0
run dp04_a02 --dp 0.04 --amplitude 0.02
run dp04_coefh10_wend --dp 0.04 --coefh 1.0 --kernel wendland
