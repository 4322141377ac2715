#!/usr/bin/env bash
# Validates the manifests of deploy/k8s against the Kubernetes API schemas bundled with the
# PyPI package kubernetes-validate (no cluster and no network needed once it is installed).
#   deploy/k8s/validate.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
# Pinned: its bundled schemas decide which Kubernetes versions are checked.
validator_version=1.37.0
kubernetes_version=${KUBERNETES_VERSION:-1.30.0}
venv=${XDG_CACHE_HOME:-$HOME/.cache}/graspd-k8s-validate-$validator_version
if [ ! -x "$venv/bin/kubernetes-validate" ] \
  || [ "$("$venv/bin/pip" show kubernetes-validate 2>/dev/null | awk '/^Version/ { print $2 }')" != "$validator_version" ]; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install -q "kubernetes-validate==$validator_version"
fi
manifests=(deploy/k8s/configmap.yaml deploy/k8s/deployment.yaml deploy/k8s/service.yaml
  deploy/k8s/hpa.yaml deploy/k8s/pdb.yaml)
"$venv/bin/kubernetes-validate" --strict --kubernetes-version "$kubernetes_version" "${manifests[@]}"
