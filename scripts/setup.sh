#!/usr/bin/env bash
# Set up whatever is missing for midca, and nothing else: Debian packages it
# needs, an SWI-Prolog new enough for janus-swi, the virtual environment at
# .venv/ with ROS 2 Jazzy's wheels, and midca's ROS 2 interfaces (robot/interfaces/)
# built into it.  Idempotent; each step checks before it acts, so a second run
# takes a second or two and says nothing.  It never edits the system's apt sources.
#
#   scripts/setup.sh            # set up to run midca (used by scripts/run)
#   scripts/setup.sh --tests    # and what the tests need too (used by scripts/test):
#                               # the full Baxter model, a virtual display and chromium
#   MIDCA_PYTHON=python3.12 scripts/setup.sh
set -euo pipefail

extras=ros,rosidl,test,bench
all_extras=$extras,full
for_tests=
case "${1:-}" in
    --tests) for_tests=1; extras=$all_extras ;;
    "") ;;
    *) printf 'setup: unknown option %s (known: --tests)\n' "$1" >&2; exit 2 ;;
esac

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
venv=$root/.venv
swi_prefix=$root/.swipl            # project-local SWI-Prolog (Debian 12 only)
min_swi=90112                      # janus-swi needs SWI-Prolog >= 9.1.12
say() { printf 'setup: %s\n' "$*" >&2; }
die() { printf 'setup: error: %s\n' "$*" >&2; exit 1; }

as_root() {
    if [ "$(id -u)" -eq 0 ]; then "$@"
    elif command -v sudo >/dev/null; then sudo "$@"
    else die "need root to run: $* (run as root, or install sudo)"; fi
}

# Run from a Python of a ROS 2 venv (a test, say), this shell inherits the library
# path the wheels' bootstrapper set for that venv; drop it, so that each Python
# started here sets up its own (midca.robot.ros.child_environment says more).
if [ -n "${_ROS_WHEELS_BOOTSTRAP_COMPLETE:-}" ]; then
    unset LD_LIBRARY_PATH _ROS_WHEELS_BOOTSTRAP_COMPLETE
fi

scratch=$(mktemp -d); trap 'rm -rf "$scratch"' EXIT    # scratch files, gone on exit
apt_updated=
apt_log=$scratch/apt.log
apt_get() {  # apt_get ARGS...: quiet unless it fails, then show what apt said
    as_root env DEBIAN_FRONTEND=noninteractive apt-get -y -q "$@" >"$apt_log" 2>&1 \
        || { tail -n 20 "$apt_log" >&2; return 1; }
}
apt_install() {  # apt_install PKG...: install from the system's own sources
    command -v apt-get >/dev/null || die "missing $*; this script knows Debian's apt-get only"
    say "installing Debian packages: $*"
    if ! apt_get install "$@" 2>/dev/null; then
        [ -n "$apt_updated" ] && die "apt-get install $* failed"
        apt_get update || die "apt-get update failed"; apt_updated=1
        apt_get install "$@" || die "apt-get install $* failed"
    fi
}

# --- Python ---------------------------------------------------------------
python=${MIDCA_PYTHON:-python3}
command -v "$python" >/dev/null || apt_install python3
"$python" -c 'import sys; sys.exit(sys.version_info < (3, 11))' \
    || die "$python is $("$python" -V 2>&1); midca needs Python >= 3.11"

# janus-swi is built from source: it needs a C compiler and Python's headers.
command -v gcc >/dev/null || apt_install gcc libc6-dev
pyinc=$("$python" -c 'import sysconfig; print(sysconfig.get_paths()["include"])')
[ -f "$pyinc/Python.h" ] || apt_install python3-dev

# --- SWI-Prolog >= 9.1.12 -------------------------------------------------
swi_version() {  # swi_version SWIPL: prints the version as an integer, e.g. 90209
    "$1" --dump-runtime-variables 2>/dev/null | sed -n 's/^PLVERSION="\([0-9]*\)".*/\1/p'
}

# Debian 12 ships 9.0.4: take Debian 13's packages into .swipl/, unpacked, not
# installed, through a private apt source list (the system's stays untouched).
install_local_swi() {
    say "SWI-Prolog >= 9.1.12 is not packaged for this release; fetching Debian 13's into .swipl/"
    apt_install libtcmalloc-minimal4 libossp-uuid16 libgmp10 ca-certificates
    local work=$swi_prefix/apt
    rm -rf "$swi_prefix"; mkdir -p "$work/lists/partial" "$work/cache/archives/partial" "$work/debs"
    echo "deb [signed-by=/usr/share/keyrings/debian-archive-keyring.gpg] http://deb.debian.org/debian trixie main" \
        > "$work/sources.list"
    local opts=(-o "Dir::Etc::SourceList=$work/sources.list" -o Dir::Etc::SourceParts=/dev/null
                -o "Dir::State::Lists=$work/lists" -o "Dir::Cache=$work/cache"
                -o APT::Sandbox::User=root)
    apt-get "${opts[@]}" update -q >/dev/null || die "could not read Debian 13's package lists"
    (cd "$work/debs" && apt-get "${opts[@]}" download -q \
        swi-prolog-core swi-prolog-core-packages swi-prolog-nox >/dev/null) \
        || die "could not download Debian 13's SWI-Prolog packages"
    for deb in "$work/debs"/*.deb; do dpkg -x "$deb" "$swi_prefix"; done
    rm -rf "$work"
    local home=$swi_prefix/usr/lib/swi-prolog arch=$swi_prefix/usr/lib/x86_64-linux-gnu
    # janus-swi links against $home/lib/<arch>; Debian keeps libswipl elsewhere.
    local pllib; pllib=$(ls -d "$home"/lib/*-linux | head -n 1)
    ln -sf "$arch"/libswipl.so* "$pllib"/
    mkdir -p "$swi_prefix/bin"
    cat > "$swi_prefix/bin/swipl" <<EOF
#!/bin/sh
# Runs the project-local SWI-Prolog (written by scripts/setup.sh).
SWI_HOME_DIR='$home' LD_LIBRARY_PATH='$arch'\${LD_LIBRARY_PATH:+:\$LD_LIBRARY_PATH} exec '$home/bin/$(basename "$pllib")/swipl' "\$@"
EOF
    chmod +x "$swi_prefix/bin/swipl"
    # Debian builds the autoload indexes at install time; an unpacked tree has none.
    "$swi_prefix/bin/swipl" -q -g "
        make_library_index('$home/library'),
        forall(( directory_member('$home/library/ext', D, [file_type(directory)]) ),
               make_library_index(D)),
        halt" || die "could not index the unpacked SWI-Prolog library"
    [ "$(swi_version "$swi_prefix/bin/swipl")" -ge "$min_swi" ] || die "the unpacked SWI-Prolog does not run"
}

swipl=
if [ -x "$swi_prefix/bin/swipl" ] && [ "$(swi_version "$swi_prefix/bin/swipl")" -ge "$min_swi" ] 2>/dev/null; then
    swipl=$swi_prefix/bin/swipl
elif command -v swipl >/dev/null && [ "$(swi_version swipl)" -ge "$min_swi" ] 2>/dev/null; then
    swipl=$(command -v swipl)
else
    candidate=$(apt-cache policy swi-prolog-core 2>/dev/null | sed -n 's/^ *Candidate: *//p')
    if [ -n "$candidate" ] && [ "$candidate" != "(none)" ] \
        && dpkg --compare-versions "$candidate" ge 9.1.12; then
        apt_install swi-prolog-core swi-prolog-core-packages
        swipl=$(command -v swipl)
    else
        install_local_swi
        swipl=$swi_prefix/bin/swipl
    fi
fi
swi_home=$("$swipl" --dump-runtime-variables | sed -n 's/^PLBASE="\(.*\)";$/\1/p')

# --- the virtual environment ----------------------------------------------
if [ ! -x "$venv/bin/python" ]; then
    "$python" -m venv "$venv" >/dev/null 2>&1 \
        || { apt_install python3-venv; rm -rf "$venv"; "$python" -m venv "$venv"; }
fi
# Reinstall only when the dependencies, the SWI-Prolog in use or the extras changed
# (a set-up for the tests has everything a plain one needs).
stamp=$venv/.midca-setup
want="$(sha256sum "$root/pyproject.toml" | cut -c1-16) $swi_home"
have=$(cat "$stamp" 2>/dev/null || true)
if { [ "$have" != "$want $extras" ] && [ "$have" != "$want $all_extras" ]; } \
        || ! "$venv/bin/python" -c 'import midca' 2>/dev/null; then
    say "installing midca and its Python packages ($extras) into .venv/"
    # janus-swi finds the SWI-Prolog to build against through `swipl` on PATH.
    PATH=$(dirname "$swipl"):$PATH "$venv/bin/pip" install -q --disable-pip-version-check \
        -e "$root[$extras]" || die "pip install failed"
    echo "$want $extras" > "$stamp"
fi

# --- midca's ROS 2 interfaces ---------------------------------------------
# rclpy has no dynamic messages, so the types no wheel ships (Baxter's JointCommand,
# midca's Skill action and ObjectsSeen) are generated from robot/interfaces/ by the
# ROS 2 generators of the `rosidl` extra and installed into .venv/ itself, where the
# wheels' bootstrapper puts every library on the library path: nothing to source.
interfaces=$root/robot/interfaces
packages=(baxter_core_msgs midca_msgs)
site=$(echo "$venv"/lib/python3*/site-packages)
ifaces_stamp=$venv/.midca-interfaces
# Build again when the sources, the Python or any ROS 2 wheel (its name has its version) changed.
sources=$(cd "$interfaces" && find . -type f | LC_ALL=C sort | xargs sha256sum | sha256sum | cut -c1-16)
wheels=$(cd "$site" && ls -d ros_*.dist-info | sha256sum | cut -c1-16)
ifaces_want="sources $sources $(basename "$(dirname "$site")") ros-wheels $wheels"
built() {  # built PKG: its Python module and its C type support are in .venv/
    [ -f "$site/$1/__init__.py" ] && [ -f "$venv/lib/lib$1__rosidl_typesupport_c.so" ]
}
build_step() {  # build_step PKG STEP CMD...: run quietly; on failure show the log's end and stop
    local pkg=$1 step=$2 log=$scratch/build-$1.log; shift 2
    "$@" >>"$log" 2>&1 && return
    tail -n 25 "$log" >&2
    die "building robot/interfaces/$pkg failed at its $step step (the end of its log is above)"
}
build_interface() {  # build_interface PKG: configure, build and install it into .venv/
    local src=$interfaces/$1 build=$scratch/build-$1 manifest=$venv/.midca-interfaces-$1.files
    # Remove what the last build installed, so that nothing dropped from the sources stays.
    if [ -f "$manifest" ]; then xargs -d '\n' rm -f < "$manifest"; rm -f "$manifest"; fi
    build_step "$1" configure cmake -S "$src" -B "$build" -DCMAKE_BUILD_TYPE=Release \
        -DBUILD_TESTING=OFF -DCMAKE_PREFIX_PATH="$venv" -DCMAKE_INSTALL_PREFIX="$venv" \
        -DPython3_EXECUTABLE="$venv/bin/python" \
        -DCMAKE_PROJECT_INCLUDE="$interfaces/drop-wheel-includes.cmake"
    build_step "$1" build cmake --build "$build" -j "$(nproc)"
    build_step "$1" install cmake --install "$build"
    cp "$build/install_manifest.txt" "$manifest"
}
stale=
for pkg in "${packages[@]}"; do built "$pkg" || stale=1; done
if [ -n "$stale" ] || [ "$(cat "$ifaces_stamp" 2>/dev/null || true)" != "$ifaces_want" ]; then
    say "building midca's ROS 2 interfaces (${packages[*]}) into .venv/"
    missing=()
    for tool in cmake g++ make; do command -v "$tool" >/dev/null || missing+=("$tool"); done
    [ ${#missing[@]} -eq 0 ] || apt_install "${missing[@]}"
    rm -f "$ifaces_stamp"
    # The generators find other packages through the ament index, read from this variable only.
    export AMENT_PREFIX_PATH=$venv
    for pkg in "${packages[@]}"; do build_interface "$pkg"; done
    unset AMENT_PREFIX_PATH
    echo "$ifaces_want" > "$ifaces_stamp"
fi

# The tests open the simulation's window on a virtual X display, and the run viewer's
# pages in a headless Chromium (Debian's package).
if [ -n "$for_tests" ]; then
    command -v xvfb-run >/dev/null && command -v xauth >/dev/null || apt_install xvfb xauth
    command -v chromium >/dev/null || apt_install chromium
fi
# Where the package finds its SWI-Prolog at run time, without sourcing anything.
echo "$swi_home" > "$venv/midca-swi-home"
