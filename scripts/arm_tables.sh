#!/usr/bin/env bash
# The arm job: installs, builds, trains BAMDDPG on the 2D arm for several seeds and prints the
# paper's Table 1 comparison (every subpolicy and the aggregate on the same evaluation episodes).
#   --episodes N (default 500)  --members N (3)  --seeds N (3)  --eval-episodes N (100)  --out DIR (out/)
set -euo pipefail
here=$(dirname "${BASH_SOURCE[0]}")
source "$here/env.sh"

episodes=500 members=3 seeds=3 eval_episodes=100 out="$repo_root/out"
while [ $# -gt 0 ]; do
  case "$1" in
    --episodes) episodes=$2; shift 2 ;;
    --members) members=$2; shift 2 ;;
    --seeds) seeds=$2; shift 2 ;;
    --eval-episodes) eval_episodes=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    *) echo "arm_tables.sh: unknown option $1 (see the header of this script)" >&2; exit 2 ;;
  esac
done

bash "$here/install_deps.sh"
bash "$here/build.sh" bamddpg_arm_experiment
tool="$workspace/devel/lib/bamddpg/bamddpg_arm_experiment"
mkdir -p "$out"
for seed in $(seq 1 "$seeds"); do
  dir="$out/arm_seed$seed"
  if [ -f "$dir/table1.json" ] && [ "$dir/table1.json" -nt "$dir/run.ckpt" ]; then
    echo "seed $seed: done before ($dir/table1.json)"
  elif [ -f "$dir/run.ckpt" ]; then
    "$tool" --resume "$dir"  # an interrupted seed goes on from its last checkpoint
  else
    "$tool" --members "$members" --episodes "$episodes" --eval-episodes "$eval_episodes" --seed "$seed" \
      --out "$dir" --force  # --force: a seed killed before its first checkpoint starts over
  fi
done

echo
echo "Table 1 over $seeds seeds ($eval_episodes evaluation episodes each):"
/usr/bin/python3 - "$out" "$seeds" <<'PY'
import json, sys
out, seeds = sys.argv[1], int(sys.argv[2])
rows = {}
for seed in range(1, seeds + 1):
    for p in json.load(open(f"{out}/arm_seed{seed}/table1.json"))["policies"]:
        rows.setdefault(p["name"], []).append(p)
print("| policy | " + " | ".join(f"seed {s} total (successes)" for s in range(1, seeds + 1)) + " | mean average reward |")
print("| --- |" + " ---: |" * (seeds + 1))
for name, ps in rows.items():
    cells = " | ".join(f"{p['total_reward']:.2f} ({p['successes']})" for p in ps)
    mean = sum(p["average_reward"] for p in ps) / len(ps)
    print(f"| {name} | {cells} | {mean:.2f} |")
PY
