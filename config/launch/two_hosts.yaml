# Odometry and a recorder on the robot, the particle filter on a base station (docs/distributed.md).
# The same file on both machines; each starts its own part:
#   robot$ hmcl-launch config/launch/two_hosts.yaml --host robot --set RECORD=estimates.lcmlog
#   base$  hmcl-launch config/launch/two_hosts.yaml --host base --set MAP=office.bt \
#              --set INIT=--initial-pose=0.9,2.1,0.33,0,0,0        # or --set INIT=--global
# Stop the base first (Ctrl-C), then the robot, so the recorder sees the last estimates.
# ttl=1: one hop, robot and base on the same subnet; --set LCM_URL=... to change
variables: {LCM_URL: "udpm://239.255.76.67:7667?ttl=1"}
lcm_url: ${LCM_URL}
hosts:
  robot:
  base:
stop_timeout_s: 5
restart: {initial_backoff_s: 0.5, max_backoff_s: 10, reset_after_s: 30, max_restarts: 10}
modules:
  - name: recorder        # first in the file: stopped last
    host: robot
    program: hmcl-record  # not lcm-logger: it keeps every message when it lags (docs/reliability.md)
    args: ["--channel=POSE_ESTIMATE|LOCALIZATION_STATUS", --force, "${RECORD}"]
  - name: odometry
    host: robot
    program: hmcl-odometry
    config: ../robots/nao/odometry.yaml
  - name: localize
    host: base
    program: hmcl-localize
    config: ../localization/nao_laser.yaml
    args: [--map, "${MAP}", "${INIT}"]
