#!/usr/bin/env bash
# The paper's data set with the seed–seed sliding friction set to 0.15 and 0.17, and the model
# the studies point to (README.md).
set -euo pipefail
cd "$(dirname "$0")"
for mu in 0.15 0.17; do
  jq --argjson mu "$mu" '.interactions["maize-maize"].static_friction = $mu' ../../paper/paper-maize-2020.json \
    > "data-mus${mu/./}.json"
done
# The model the studies point to: seed–seed sliding friction 0.13 and seed–aluminium rolling
# friction 0.3 (docs/diagnose_paper.md).
jq '.interactions["maize-maize"].static_friction = 0.13 | .interactions["maize-aluminum"].rolling_friction = 0.3' \
  ../../paper/paper-maize-2020.json > data-m1.json
