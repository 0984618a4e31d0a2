#!/bin/bash
# The ensemble update against PyTorch in one run: bamddpg_bench, then the same update in PyTorch
# (scripts/bench_pytorch_update.py: Debian's python3-torch over OpenBLAS, its best of a loop and
# a batched form on 1 and 2 threads), then bamddpg_bench again; prints both benches' key: value
# lines and update_speedup_over_pytorch (the mean of the two bamddpg_bench runs over PyTorch's best).
#   bash scripts/bench_update.sh [--seconds 3]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
seconds=3
[ "${1:-}" = "--seconds" ] && seconds="$2"
bench="${BAMDDPG_WS:-$here/../.ws}/devel/lib/bamddpg/bamddpg_bench"
[ -x "$bench" ] || { echo "bench_update: $bench is not built (bash scripts/build.sh)" >&2; exit 1; }
if ! /usr/bin/python3 -c "import torch" 2>/dev/null || [ ! -e /usr/lib/x86_64-linux-gnu/openblas-pthread/libblas.so.3 ]; then
  apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q python3-torch libopenblas0-pthread
fi
first="$("$bench" --seconds "$seconds")"
echo "$first"
# OpenBLAS's libblas.so.3 first, whichever BLAS the system's alternative names.
torch_out="$(LD_LIBRARY_PATH=/usr/lib/x86_64-linux-gnu/openblas-pthread /usr/bin/python3 "$here/bench_pytorch_update.py" --seconds "$seconds")"
echo "$torch_out"
second="$("$bench" --seconds "$seconds" | grep '^member_updates_per_s:')"
echo "second_$second"
ours="$( (echo "$first" | grep '^member_updates_per_s:'; echo "$second") | awk '{ s += $2 } END { print s / NR }')"
theirs="$(echo "$torch_out" | awk '/^pytorch_best_member_updates_per_s:/ { print $2 }')"
awk -v a="$ours" -v b="$theirs" 'BEGIN { printf "update_speedup_over_pytorch: %.2f\n", a / b }'
