#!/bin/bash
# Two "hosts" on one machine: network namespaces <tag>-a and <tag>-b joined by a veth pair, with
# a multicast route on each side, for testing LCM UDP multicast between hosts (docs/distributed.md).
# Nothing leaves the machine: the veth pair is the only link either namespace has.
#
#   netns_two_hosts.sh up TAG [LOSS_PERCENT]   # create (replacing stale ones); netem loss on both ends
#   netns_two_hosts.sh down TAG                # remove (also removes the veth pair)
#
# TAG: up to 8 letters/digits. Hosts: hmcl-TAG-a (10.231.0.1), hmcl-TAG-b (10.231.0.2). Needs root.
set -euo pipefail

usage() { echo "usage: $0 up TAG [LOSS_PERCENT] | down TAG" >&2; exit 2; }
[ $# -ge 2 ] || usage
action=$1 tag=$2 loss=${3:-0}
[[ $tag =~ ^[A-Za-z0-9]{1,8}$ ]] || { echo "$0: TAG must be 1-8 letters/digits" >&2; exit 2; }
ns_a=hmcl-$tag-a ns_b=hmcl-$tag-b
veth_a=hv$tag-a veth_b=hv$tag-b  # at most 15 characters

down() {
  ip netns del "$ns_a" 2>/dev/null || true
  ip netns del "$ns_b" 2>/dev/null || true
  ip link del "$veth_a" 2>/dev/null || true
}

# Drops LOSS % of the packets leaving `dev`: tc netem where the kernel has it, else (kernels without
# sch_netem, e.g. some CI containers) a tc clsact egress filter in classic BPF that drops a packet
# when a kernel random number falls below LOSS % of 2^32 (ld rand; jgt T; ret OK | ret SHOT).
add_loss() {
  local ns=$1 dev=$2
  if ip netns exec "$ns" tc qdisc add dev "$dev" root netem loss "$loss%" 2>/dev/null; then
    loss_how="tc netem"
  else
    local threshold
    threshold=$(awk -v p="$loss" 'BEGIN { printf "%d", p / 100 * 4294967296 }')
    ip netns exec "$ns" tc qdisc add dev "$dev" clsact
    ip netns exec "$ns" tc filter add dev "$dev" egress bpf da bytecode "4,32 0 0 4294963256,37 0 1 $threshold,6 0 0 0,6 0 0 2"
    loss_how="tc bpf random drop (no netem in this kernel)"
  fi
}
loss_how=""

case $action in
  down) down ;;
  up)
    down
    trap 'echo "$0: set-up failed, removing $ns_a and $ns_b" >&2; down' ERR
    ip netns add "$ns_a"
    ip netns add "$ns_b"
    ip link add "$veth_a" netns "$ns_a" type veth peer name "$veth_b" netns "$ns_b"
    i=1
    for pair in "$ns_a:$veth_a" "$ns_b:$veth_b"; do
      ns=${pair%%:*} dev=${pair##*:}
      ip -n "$ns" link set lo up
      ip -n "$ns" addr add "10.231.0.$i/24" dev "$dev"
      ip -n "$ns" link set "$dev" up
      # LCM joins its group on the interface the multicast route names.
      ip -n "$ns" route add 224.0.0.0/4 dev "$dev"
      if [ "$loss" != 0 ]; then add_loss "$ns" "$dev"; fi
      i=$((i + 1))
    done
    trap - ERR
    echo "$ns_a (10.231.0.1, $veth_a) <-> $ns_b (10.231.0.2, $veth_b); loss $loss% each way${loss_how:+ by $loss_how}"
    ;;
  *) usage ;;
esac
