#!/usr/bin/env bash
# Regenerate every committed result from scratch (how long it took: docs/design/history.md).
# Usage: bash results/regenerate.sh   (from the repository root, after `make install`)
# Runs resume: an interrupted regeneration picks up where it stopped, and a folder run with
# other settings (or another loop set) is refused. FRESH=1 deletes the run databases and logs
# first, for a change of code that the settings do not show. ONLY="a b" runs only the named
# steps (ablation five real fallback cups view chair baselines benchmark table shadow).
set -euo pipefail
if [ "${FRESH:-0}" = 1 ]; then
  find results \( -name hypotheses.jsonl -o -name 'run.sqlite*' -o -name run.lock \) -delete
fi
HG=.venv/bin/holegrasp
step() { [ -z "${ONLY:-}" ] || [[ " $ONLY " == *" $1 "* ]]; }
step ablation && $HG experiment controller-ablation --out results/controller_ablation
step five && $HG experiment five-objects --out results/five_objects --cage --ablation results/controller_ablation
step real && $HG experiment real-objects --out results/real_objects --cage
step fallback && $HG experiment real-objects --out results/real_objects_fallback --cage --approach-fallback
step cups && $HG experiment cup-scale --out results/cup_scale
step view && $HG experiment partial-view --out results/partial_view --cage
step chair && $HG hypotheses chair --scale 1.6 --points 2100 --noise 0.003 --out results/chair_adult
step baselines && $HG experiment baselines --out results/baselines --cage --max-hypotheses 10
step benchmark && $HG experiment benchmark --out results/benchmark
step table && $HG experiment benchmark --out results/benchmark_table --table --object-pose settled
step shadow && $HG experiment benchmark --out results/benchmark_shadow --hand shadow
python3 results/headline.py --write
