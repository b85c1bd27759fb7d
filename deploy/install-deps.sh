#!/usr/bin/env bash
# Installs the Debian 12 packages lfdem needs to build, run and test. Debian packages only.
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends \
  g++ make cmake pkg-config ca-certificates curl procps iproute2 openssl \
  libeigen3-dev libsuitesparse-dev libopenblas0-pthread liblapack-dev libblas-dev \
  libhdf5-dev hdf5-tools libsqlite3-dev sqlite3 \
  libcpp-httplib-dev nlohmann-json3-dev \
  libgtest-dev libgmock-dev libcli11-dev \
  clang libclang-rt-14-dev \
  libjs-chart.js chromium python3-h5py python3-matplotlib python3-ase python3-gsd \
  python3-venv python3-setuptools python3-wheel python3-pytest python3-numpy python3-pandas python3-tqdm \
  jupyter-nbconvert python3-ipykernel \
  slurm-wlm munge
