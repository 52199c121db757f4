#!/usr/bin/env bash
# Where a PBM step's time goes, as instruction counts (callgrind: deterministic, unlike timings on a shared
# machine), for issue 12's case (rtol 1e-8, 61 outputs) at one N and one b path:
#   bench/pbm/instructions.sh [N] [general|geometric] [REPEATS] [BUILD_DIR]   (defaults 30 general 20 build)
# Prints instructions per step, inclusive per part (right-hand side, Newton solves and setups, projection,
# CVODE itself = the rest of CVode), then the top functions by their own instructions.
set -euo pipefail
cd "$(dirname "$0")/../.."
n=${1:-30}
path=${2:-general}
repeats=${3:-20}
build=${4:-build}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
valgrind --tool=callgrind --callgrind-out-file="$tmp/cg.out" "$build/bench/pbm/pbm-bench" profile "$n" "$path" "$repeats" \
  > "$tmp/run.txt" 2>/dev/null
cat "$tmp/run.txt"
steps=$(sed -n 's/.* solves of \([0-9]*\) steps/\1/p' "$tmp/run.txt")
callgrind_annotate --inclusive=yes --threshold=100 "$tmp/cg.out" 2>/dev/null > "$tmp/inclusive.txt"
/usr/bin/python3 - "$tmp/inclusive.txt" "$steps" "$repeats" <<'PY'
import re, sys
text = open(sys.argv[1]).read()
steps, repeats = int(sys.argv[2]), int(sys.argv[3])
def inclusive(pattern):
    return sum(int(m.group(1).replace(",", "")) for m in re.finditer(r"^\s*([\d,]+) \([^)]*\)\s+\S*" + pattern, text, re.M))
parts = {
    "CVode (all of the integration)": inclusive(r"CVode \["),
    "right-hand side (rhs_callback)": inclusive(r"\(anonymous namespace\)::rhs_callback"),
    "  of which F (effectiveness evaluate)": inclusive(r"[A-Za-z]+Effectiveness::evaluate"),
    "  of which b product (apply_b_minus_identity)": inclusive(r"millkin::pbm::apply_b_minus_identity\(millkin::pbm::Problem const&, Eigen::Matrix<double, -1, 1, 0, -1, 1> const&, double\*\)"),
    "Newton solves (structured solve)": inclusive(r"millkin::pbm::\(anonymous namespace\)::solve\(_generic_SUNLinearSolver"),
    "Newton setups (structured setup)": inclusive(r"millkin::pbm::\(anonymous namespace\)::setup\(_generic_SUNLinearSolver"),
    "Jacobian pieces (structured_linear_system)": inclusive(r"\(anonymous namespace\)::structured_linear_system"),
    "projection (simplex_projection)": inclusive(r"\(anonymous namespace\)::simplex_projection"),
}
ours = sum(v for k, v in parts.items() if not k.startswith(" ") and not k.startswith("CVode"))
parts["CVODE itself (CVode minus the callbacks above)"] = parts["CVode (all of the integration)"] - ours
per = steps * repeats
print(f"| part | instructions per step | share of CVode |\n|---|---|---|")
for k, v in parts.items():
    print(f"| {k} | {v / per:,.0f} | {100 * v / parts['CVode (all of the integration)']:.0f} % |")
PY
echo
callgrind_annotate "$tmp/cg.out" 2>/dev/null | grep -E "^ *[0-9,]+ \(" | sed -n 2,11p | cut -c1-150
