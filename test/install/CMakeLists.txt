# The installed tree works for another project: find_package(hmcl), hmcl::localization, configs.
add_test(NAME Install.ConsumerProjectBuildsAgainstAMovedInstall
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(Install.ConsumerProjectBuildsAgainstAMovedInstall PROPERTIES
  TIMEOUT 600
  PASS_REGULAR_EXPRESSION "noise_matrix\\[0\\]\\[0\\] 0.15 z_noise_per_m 0.07.*hmcl-view: without a venv: exit 3.*hmcl-view: (runs from the moved prefix|SKIP)[^\n]*\ninstalled tree OK")

# scripts/demo.sh's build progress: Ninja's [n/N] lines become a line per tenth, all into the log.
add_test(NAME DemoScript.BuildProgressPrintsATenthAtATimeAndLogsEverything
         COMMAND bash -c "log=$(mktemp); for i in $(seq 1 58); do echo \"[$i/58] Building CXX object x$i.o\"; echo warning $i; done | bash ${CMAKE_SOURCE_DIR}/scripts/build_progress.sh $log 'demo: ' && echo log lines $(wc -l < $log); rm -f $log")
set_tests_properties(DemoScript.BuildProgressPrintsATenthAtATimeAndLogsEverything PROPERTIES
  PASS_REGULAR_EXPRESSION "^demo:  built 1 of 58 steps \\(0 min 0[0-9] s\\)\ndemo:  built 6 of 58 steps.*demo:  built 53 of 58 steps[^\n]*\ndemo:  built 58 of 58 steps[^\n]*\nlog lines 116\n$")

# scripts/demo.sh does not wait for the viewer venv: install_deps.sh with HMCL_VIEWER_VENV=skip
# makes no venv and says how to get it (the packages are present on a test machine; PIP_NO_INDEX:
# should it try, pip fails at once instead of downloading).
add_test(NAME DemoScript.InstallDepsCanLeaveTheViewerVenvForLater
         COMMAND bash -c "venv=$(mktemp -d)/venv; PIP_NO_INDEX=1 HMCL_VIEWER_VENV=skip HMCL_VENV=$venv bash ${CMAKE_SOURCE_DIR}/scripts/install_deps.sh && if [ -e $venv ]; then echo venv made; else echo no venv; fi; grep -c 'HMCL_VIEWER_VENV=skip bash scripts/install_deps.sh' ${CMAKE_SOURCE_DIR}/scripts/demo.sh")
set_tests_properties(DemoScript.InstallDepsCanLeaveTheViewerVenvForLater PROPERTIES
  PASS_REGULAR_EXPRESSION "install_deps: all [0-9]+ packages present\ninstall_deps: viewer venv [^\n]*/venv skipped \\(HMCL_VIEWER_VENV=skip\\)[^\n]*\nno venv\n1\n$")
