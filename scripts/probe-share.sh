#!/usr/bin/env bash
# `check --probe` over a whole GLSL code base: every folder under DIR that
# holds shaders (.vert/.frag/.vs/.fs, opengl-tutorial.org's
# .vertexshader/.fragmentshader), swept with a fixed seed; then the
# verdicts of the fragment stages, and the reasons of those not checked,
# by class (quoted names folded).
#   bash scripts/probe-share.sh DIR [CASES]   (a tutorial code base, not bundled)
set -euo pipefail
dir=${1:?usage: probe-share.sh DIR [CASES]}
cases=${2:-256}
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="${SHADERCHECK_BIN:-$root/target/release/shadercheck}"
[ -x "$bin" ] || (cd "$root" && cargo build --release --locked -q)
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-${TMPDIR:-/tmp}}"
out=$(mktemp)
trap 'rm -f "$out"' EXIT
mapfile -t dirs < <(find "$dir" -type f \( -name '*.vert' -o -name '*.frag' -o -name '*.vs' \
    -o -name '*.fs' -o -name '*.vertexshader' -o -name '*.fragmentshader' \) -printf '%h\n' | sort -u)
start=$(date +%s%N)
status=0
"$bin" check --probe "${dirs[@]}" --cases "$cases" --seed 1 > "$out" || status=$?
end=$(date +%s%N)
frag='\.(frag|fs|fragmentshader) '
for stage in fragment vertex; do
    if [ "$stage" = fragment ]; then pat="$frag"; else pat='\.(vert|vs|vertexshader) '; fi
    echo "$stage stages, by verdict:"
    grep -E '^(pass|FAIL|unchecked) ' "$out" | grep -E "$pat" | awk '{print "  " $1}' | sort | uniq -c
done
echo "why not checked:"
sed -n '/^unchecked, never passed:/,/^$/p' "$out" | grep -E '^  ' \
    | sed -E 's/^ *[^:]*: //; s/`[^`]*`/X/g; s/\(.*//' | cut -c1-90 | sort | uniq -c | sort -rn || true
echo "OpenGL did not judge (of the checked):"
sed -n '/^OpenGL did not judge/,/^$/p' "$out" | grep -E '^  \[' \
    | sed -E 's/^  \[([0-9]+)\] (.*): .*/\1 \2/; s/`[^`]*`/X/g' \
    | awk '{ n = $1; $1 = ""; c[substr($0, 2, 90)] += n } END { for (k in c) printf "%7d %s\n", c[k], k }' \
    | sort -rn || true
grep -E '^FAIL ' "$out" || true
tail -1 "$out"
ms=$(((end - start) / 1000000))
echo "$((ms / 1000)).$((ms % 1000 / 100)) s wall (exit $status)"
