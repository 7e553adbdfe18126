#!/usr/bin/env bash
# Regenerate every committed result from scratch (about 40 min on 2 cores).
# Usage: bash results/regenerate.sh   (from the repository root, after `make install`)
# Runs resume: an interrupted regeneration picks up where it stopped, and a folder run with
# other settings is refused. FRESH=1 deletes the run logs first, for a change of code that
# the settings do not show.
set -euo pipefail
if [ "${FRESH:-0}" = 1 ]; then
  find results -name hypotheses.jsonl -delete
fi
HG=.venv/bin/holegrasp
$HG experiment controller-ablation --out results/controller_ablation --max-hypotheses 8
$HG experiment five-objects --out results/five_objects --cage --ablation results/controller_ablation
$HG experiment real-objects --out results/real_objects --cage
$HG experiment real-objects --out results/real_objects_fallback --cage --approach-fallback
$HG experiment cup-scale --out results/cup_scale
$HG experiment partial-view --out results/partial_view --cage
$HG hypotheses chair --scale 1.6 --noise 0.003 --out results/chair_adult
$HG experiment baselines --out results/baselines --cage --max-hypotheses 10
