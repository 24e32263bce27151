#!/usr/bin/env bash
# The environment for running Debian's OpenFOAM v1912 with the foamfit plugin.
#
# Two uses:
#   source scripts/of-env.sh                  # in a bash script: sets the variables below
#   scripts/of-env.sh pimpleFoam -case DIR    # runs one command in that environment
#
# Debian's etc/bashrc is broken and must not be sourced; every OpenFOAM tool only needs
# WM_PROJECT_DIR to find etc/controlDict. Sets:
#   WM_PROJECT_DIR        /usr/share/openfoam (unless already set)
#   FOAMFIT_REPO          the repository root
#   FOAMFIT_PLUGIN_DIR    <repo>/build/of-plugin (the built library and bin/)
#   LD_LIBRARY_PATH       prefixed with $FOAMFIT_PLUGIN_DIR/lib, so controlDict can say
#                         libs ("libfoamfitFiber.so"); an absolute path works as well.

FOAMFIT_REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export FOAMFIT_REPO
export WM_PROJECT_DIR="${WM_PROJECT_DIR:-/usr/share/openfoam}"
export FOAMFIT_PLUGIN_DIR="${FOAMFIT_PLUGIN_DIR:-$FOAMFIT_REPO/build/of-plugin}"
case ":${LD_LIBRARY_PATH:-}:" in
    *":$FOAMFIT_PLUGIN_DIR/lib:"*) ;;
    *) export LD_LIBRARY_PATH="$FOAMFIT_PLUGIN_DIR/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" ;;
esac
# Allow mpirun as root (everything here runs as root).
export OMPI_ALLOW_RUN_AS_ROOT="${OMPI_ALLOW_RUN_AS_ROOT:-1}"
export OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="${OMPI_ALLOW_RUN_AS_ROOT_CONFIRM:-1}"

# Executed (not sourced): run the given command in this environment.
if [[ "${BASH_SOURCE[0]}" == "$0" ]]; then
    set -euo pipefail
    if (($# == 0)); then
        echo "usage: $0 COMMAND [ARGS...]   (or: source $0)" >&2
        exit 2
    fi
    exec "$@"
fi
