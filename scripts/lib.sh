# Helpers shared by the scripts in this folder (sourced, not run).

# One "==> ..." line per step.
step() { printf '\n==> %s\n' "$*"; }

# apt_install [APT-GET ARGS] PACKAGE...: Debian packages, as root or through sudo.
apt_install() {
    local sudo=""
    [ "$(id -u)" = 0 ] || sudo=sudo
    $sudo apt-get update -q && $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -q "$@"
}
