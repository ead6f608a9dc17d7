#!/usr/bin/env bash
# Submits a job file to a demcal server and prints the new job's id.
#   examples/api/submit.sh examples/calibrate/paper-detailed-quick.json [http://127.0.0.1:8080]
# A calibrate or diagnose job's "data" path is taken from the job file's folder and sent inline, so the
# server needs no access to your files. DEMCAL_TOKEN, if set, is sent as a bearer token.
set -euo pipefail
job=${1:?usage: submit.sh JOB.json [URL]}
url=${2:-${DEMCAL_URL:-http://127.0.0.1:8080}}
dir=$(cd "$(dirname "$job")" && pwd)
body=$(mktemp)
trap 'rm -f "$body"' EXIT
if jq -e '(.kind == "calibrate" or .kind == "diagnose") and (.data | type) == "string"' "$job" > /dev/null; then
  data=$(jq -r .data "$job")
  [[ "$data" = /* ]] || data="$dir/$data"
  jq --slurpfile d "$data" '.data = $d[0] | del(.cache)' "$job" > "$body"
else
  cp "$job" "$body"
fi
auth=()
[[ -n "${DEMCAL_TOKEN:-}" ]] && auth=(-H "Authorization: Bearer $DEMCAL_TOKEN")
answer=$(curl -sS -w '\n%{http_code}' -X POST "${auth[@]}" -H 'Content-Type: application/json' \
  --data-binary @"$body" "$url/api/v1/jobs")
code=${answer##*$'\n'}
answer=${answer%$'\n'*}
if [[ "$code" != 201 ]]; then
  echo "submit: HTTP $code: $(jq -r '.error.message // .' <<< "$answer")" >&2
  exit 1
fi
jq -r .id <<< "$answer"
