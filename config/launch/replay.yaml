# A recording replayed through the live modules on one machine (docs/distributed.md):
#   hmcl-launch config/launch/replay.yaml --set LOG=run.lcmlog --set MAP=office.bt \
#       --set INIT=--initial-pose=0.9,2.1,0.33,0,0,0 --set RECORD=result.lcmlog [--set SPEED=2]
# The player starts once the filter has loaded its map, keeps the recording's own outputs out of
# the replay, and ends the run stop_all_delay_s after the end of the log. RECORD gets every
# channel (inputs and outputs, like batch mode's --out), for hmcl-eval.
# ttl=0: this machine only; --set LCM_URL=... to change
variables: {LCM_URL: "udpm://239.255.76.67:7667?ttl=0", SPEED: "1"}
lcm_url: ${LCM_URL}
stop_all_delay_s: 2
modules:
  - name: recorder        # hmcl-record, not lcm-logger: it keeps every message when it lags
    program: hmcl-record
    args: [--force, "${RECORD}"]
  - name: odometry
    program: hmcl-odometry
    config: ../robots/nao/odometry.yaml
  - name: localize
    program: hmcl-localize
    config: ../localization/nao_laser.yaml
    args: [--map, "${MAP}", "${INIT}"]
  - name: player
    program: lcm-logplayer
    args: ["--speed=${SPEED}", "--regexp=(?!(ODOMETRY|POSE_ESTIMATE|PARTICLES|LOCALIZATION_STATUS)$).*", "${LOG}"]
    start_delay_s: 3
    restart: never
    stops_all: true
