#!/usr/bin/env bash
# Runs a command confined to a private network namespace with only loopback, so that no DDS
# traffic (discovery multicast included) can leave the machine:
#   - re-executes itself under `unshare -n` unless already in a private netns;
#   - brings lo up with multicast and routes 224.0.0.0/4 to lo;
#   - exports CYCLONEDDS_URI pinning Cyclone DDS to lo (unless GCS_NETNS_KEEP_CYCLONEDDS_URI=1
#     and CYCLONEDDS_URI is already set), and ROS_DOMAIN_ID (default 0) if unset;
#   - exec "$@".
# Usage: launch_scripts/netns.sh CMD [ARGS...]   (GCS_NETNS=name: a shared, named namespace)
# Every process that starts a DDS participant (tests, demo, benchmarks, CI) must run through this.
set -euo pipefail

die() { echo "netns.sh: $*" >&2; exit 1; }

[ "$#" -ge 1 ] || die "usage: $0 CMD [ARGS...]"
command -v ip >/dev/null 2>&1 || die "ip (iproute2) not found"

self="$(readlink -f "$0")"

# Interface names in this netns (not /sys/class/net: sysfs shows the netns that mounted it).
list_ifaces() {
    ip -o link show 2>/dev/null | awk -F': ' '{ sub(/@.*/, "", $2); print $2 }'
}

# Are we already in a private network namespace? Compare with init's (pid 1) netns when we can
# read it; otherwise trust the marker set by our own re-exec.
in_private_netns() {
    [ "${GCS_NETNS_CONFINED:-}" = "$$" ] && return 0
    local mine init
    mine="$(readlink /proc/self/ns/net 2>/dev/null || true)"
    init="$(readlink /proc/1/ns/net 2>/dev/null || true)"
    [ -n "${mine}" ] && [ -n "${init}" ] && [ "${mine}" != "${init}" ] || return 1
    # A different netns than pid 1's: private only if nothing but lo is in it.
    [ "$(list_ifaces)" = "lo" ]
}

# A named namespace (GCS_NETNS=name) is shared: a node started in it can be reached by a client
# started later in the same one (launch_scripts/run_node.sh and demo.sh use "gcs_planner").
if [ -n "${GCS_NETNS:-}" ] && ! in_private_netns; then
    command -v ip >/dev/null 2>&1 || die "ip (iproute2) not found"
    if ! ip netns list 2>/dev/null | awk '{print $1}' | grep -qx "${GCS_NETNS}"; then
        ip netns add "${GCS_NETNS}" 2>/dev/null || die "cannot create the network namespace ${GCS_NETNS} (needs root)"
    fi
    exec ip netns exec "${GCS_NETNS}" bash -c 'export GCS_NETNS_CONFINED=$$; exec "$@"' netns.sh "${self}" "$@"
fi

if ! in_private_netns; then
    command -v unshare >/dev/null 2>&1 || die "unshare (util-linux) not found; cannot confine DDS to loopback"
    # Probe first so that a refusal gives a clear message rather than the command's failure.
    if ! unshare -n true 2>/dev/null; then
        die "unshare -n is not permitted here (needs root or CAP_SYS_ADMIN);" \
            "refusing to run '$1' with DDS on the host network"
    fi
    # exec inside: the child sees GCS_NETNS_CONFINED equal to its own pid (exec keeps the pid).
    exec unshare -n -- bash -c 'export GCS_NETNS_CONFINED=$$; exec "$@"' netns.sh "${self}" "$@"
fi

ip link set lo up || die "cannot bring lo up"
ip link set lo multicast on || die "cannot enable multicast on lo"
if ! ip route show 224.0.0.0/4 dev lo 2>/dev/null | grep -q .; then
    ip route add 224.0.0.0/4 dev lo || die "cannot add route 224.0.0.0/4 dev lo"
fi

# Refuse to go on if anything but loopback is present (e.g. a netns shared with another device).
for ifc in $(list_ifaces); do
    [ "${ifc}" = "lo" ] || die "unexpected interface ${ifc} in the namespace"
done

if [ "${GCS_NETNS_KEEP_CYCLONEDDS_URI:-0}" != "1" ] || [ -z "${CYCLONEDDS_URI:-}" ]; then
    CYCLONEDDS_URI='<CycloneDDS><Domain Id="any"><General><Interfaces><NetworkInterface name="lo" multicast="true"/></Interfaces><AllowMulticast>true</AllowMulticast></General></Domain></CycloneDDS>'
fi
export CYCLONEDDS_URI
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-0}"
unset GCS_NETNS_CONFINED

exec "$@"
