#!/usr/bin/env bash
# Make the peers' virtual environments for benchmarks/bench_peers.py, from PyPI.
#
#   benchmarks/peers/setup_venvs.sh DIR [PEER ...]
#
# PEER is any of udaan rotorpy crazyflow pyflyt (default: all). Each gets DIR/PEER, a
# venv of its own made with the python on PATH (3.11 or newer), so that none of their
# dependencies (torch, jax, pybullet, mujoco) touches slungload's environment. Then:
#
#   python benchmarks/bench_peers.py --venvs DIR
#
# Sizes on disk: udaan ~0.3 GB (mujoco), rotorpy ~6 GB (its `batched` extra pulls torch
# and, from PyPI on Linux, its CUDA libraries; drop `[batched]` below for ~0.3 GB and no
# batched rotorpy), crazyflow ~1.3 GB (jax CPU build, mujoco), pyflyt ~0.8 GB (pybullet).
set -euo pipefail

if [ $# -lt 1 ]; then
    echo "usage: $0 DIR [udaan|rotorpy|crazyflow|pyflyt ...]" >&2
    exit 2
fi
dir=$1
shift
peers=("$@")
[ ${#peers[@]} -eq 0 ] && peers=(udaan rotorpy crazyflow pyflyt)
python=${PYTHON:-python3}

for peer in "${peers[@]}"; do
    case $peer in
        udaan) packages=(udaan) ;;
        rotorpy) packages=("rotorpy[batched]") ;;
        crazyflow) packages=(crazyflow jax jaxlib) ;;  # jax from PyPI: the CPU build
        pyflyt) packages=(PyFlyt) ;;
        *) echo "$0: unknown peer '$peer' (udaan, rotorpy, crazyflow or pyflyt)" >&2; exit 2 ;;
    esac
    echo "== $peer: $dir/$peer <- ${packages[*]}"
    "$python" -m venv "$dir/$peer"
    "$dir/$peer/bin/python" -m pip install --quiet --upgrade pip
    "$dir/$peer/bin/python" -m pip install --quiet "${packages[@]}"
    "$dir/$peer/bin/python" -m pip freeze > "$dir/$peer/versions.txt"
done
echo "done; versions in $dir/*/versions.txt"
