#!/usr/bin/env bash
# The share of a GLSL code base that shadercheck translates, among the
# shaders glslang accepts: every vertex and fragment shader under DIR
# (.vert/.frag/.vs/.fs, and opengl-tutorial.org's .vertexshader/
# .fragmentshader), each checked alone with glslangValidator (the
# stage from the extension), then translated by shadercheck.
#   bash scripts/tutorial-share.sh DIR   (a tutorial code base, not bundled)
set -euo pipefail
dir=${1:?usage: tutorial-share.sh DIR}
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="$root/target/release/shadercheck"
[ -x "$bin" ] || (cd "$root" && cargo build --release --locked -q)
accepted=0 translated=0
while IFS= read -r -d '' f; do
    case "$f" in
        *.vert | *.vs | *.vertexshader) stage=vert ;;
        *) stage=frag ;;
    esac
    glslangValidator -S "$stage" "$f" > /dev/null 2>&1 || continue
    accepted=$((accepted + 1))
    if "$bin" translate "$f" > /dev/null 2>&1; then
        translated=$((translated + 1))
    else
        echo "not translated: $f"
        { "$bin" translate "$f" 2>&1 || true; } | grep -m1 -E 'error\[' | sed 's/^ */    /' || true
    fi
done < <(find "$dir" -type f \( -name '*.vert' -o -name '*.frag' -o -name '*.vs' -o -name '*.fs' \
    -o -name '*.vertexshader' -o -name '*.fragmentshader' \) -print0 | sort -z)
echo "$translated of $accepted shaders glslang accepts translate"
