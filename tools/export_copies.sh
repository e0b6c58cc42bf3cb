#!/usr/bin/env bash
# Export the skeletal copy of every pair of the copy corpus (`src/cli/corpus.rs`) with a given
# tangent binary, named the way `tangent bench fidelity --results DIR` reads them:
# DIR/MOTION__BODY.glb (`/` and `:` in the names written `_`). It measures another version
# of Tangent (or, with files made by hand, another tool) on the same pairs:
#
#   tools/export_copies.sh path/to/tangent ../shared/data out/
#   tangent bench fidelity --results out/
set -euo pipefail
bin=${1:?usage: tools/export_copies.sh TANGENT SHARED_DIR OUT_DIR}
shared=${2:?shared data folder}
out=${3:?output folder}
mkdir -p "$out"
wearer="$shared/characters/MH_adult_male_cmu_rig.glb"
robot="$shared/characters/RobotExpressive.glb"

bodies=()
for b in "$shared"/characters/*.glb; do bodies+=("$b"); done
bodies+=(builtin:slim builtin:heavy builtin:child)
body_name() { case $1 in builtin:*) echo "$1" ;; *) basename "$1" .glb ;; esac; }
clean() { echo "$1" | tr '/:' '__'; }

copy() { # name source motion-or-empty animation-or-empty body
  local name=$1 source=$2 motion=$3 anim=$4 body=$5
  local file; file="$out/$(clean "$name")__$(clean "$(body_name "$body")").glb"
  local args=(retarget --mode copy --source "$source" --target "$body" --out "$file")
  [[ -n $motion ]] && args+=(--motion "$motion")
  [[ -n $anim ]] && args+=(--animation "$anim")
  "$bin" "${args[@]}" > /dev/null || echo "failed: $name on $body" >&2
}

for f in "$shared"/motions/*.bvh "$shared"/motions/bandai/*.bvh; do
  stem=$(basename "$f" .bvh)
  case $f in
    */bandai/*) stem=${stem#dataset-1_}; stem=${stem#dataset-2_}; name="bandai/$stem" ;;
    *) name=$stem ;;
  esac
  for b in "${bodies[@]}"; do copy "$name" "$wearer" "$f" "" "$b"; done
done
for m in clap hips cross head squat walk; do
  for b in "${bodies[@]}"; do copy "builtin:$m" "builtin:$m" "" "" "$b"; done
done
if [[ -f $robot ]]; then
  "$bin" inspect --json "$robot" |
    python3 -c 'import json,sys; [print(a["name"]) for a in json.load(sys.stdin)["animations"]]' |
    while read -r anim; do
      for b in "${bodies[@]}"; do copy "robot:$anim" "$robot" "" "$anim" "$b"; done
    done
fi
