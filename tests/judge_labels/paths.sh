# Sourced by make_traces*.sh: strict mode, the work folder (the first argument, default out/judge_labels),
# the tools' folder, Debian's python and the configs here.
set -euo pipefail
W=${1:-out/judge_labels}
B=${BUILD:-build}/apps
PY=${PYTHON:-/usr/bin/python3}
C=tests/judge_labels/configs
mkdir -p "$W"
