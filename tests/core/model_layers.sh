#!/usr/bin/env bash
# The model layers depend only downward (models/CMakeLists.txt): every #include "<layer>/..."
# of a file under models/<layer>/ must name a layer that layer may use. imu/, gnss/ and
# aircraft/ never include nav/; messages/ is the shared vocabulary under imu/, gnss/ and nav/;
# nav/ may use gnss/ (the tightly coupled EGI reconstructs each satellite's signal).
#
# usage: model_layers.sh SOURCE_DIR
set -euo pipefail
models="$1/models"
declare -A allowed=(
  [core]="core"
  [earth]="core earth"
  [messages]="core earth messages"
  [imu]="core earth messages imu"
  [gnss]="core earth messages gnss"
  [aircraft]="core earth aircraft"
  [nav]="core earth messages gnss nav"
)
status=0
for layer in "${!allowed[@]}"; do
  [[ -d "$models/$layer" ]] || { echo "missing layer folder models/$layer"; status=1; continue; }
  while IFS= read -r line; do
    file="${line%%:*}"
    used=$(sed -E 's/.*#include "([a-z_]+)\/.*/\1/' <<<"$line")
    if [[ " ${allowed[$layer]} " != *" $used "* ]]; then
      echo "models/$layer/${file##*/}: includes $used/ (a $layer file may include: ${allowed[$layer]})"
      status=1
    fi
  done < <(grep -H '#include "[a-z_]*/' "$models/$layer"/* || true)
done
for dir in "$models"/*/; do
  name=$(basename "$dir")
  [[ -n "${allowed[$name]+x}" ]] || { echo "models/$name: a layer this test does not know (add its rule)"; status=1; }
done
[[ $status -eq 0 ]] && echo "model layers: every include points down"
exit $status
