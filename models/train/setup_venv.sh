#!/usr/bin/env bash
# Recreates the training venv from the pinned requirements.
# Usage: models/train/setup_venv.sh [VENV_DIR]   (default: models/train/.venv, git-ignored)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
venv="${1:-$here/.venv}"
python="${PYTHON:-python3.11}"
"$python" -m venv "$venv"
"$venv/bin/python" -m pip install --upgrade pip==23.2.1
"$venv/bin/python" -m pip install -r "$here/requirements.txt"
"$venv/bin/python" -c "import torch, onnx, onnxruntime, numpy; print('torch', torch.__version__, 'onnx', onnx.__version__, 'onnxruntime', onnxruntime.__version__, 'numpy', numpy.__version__)"
