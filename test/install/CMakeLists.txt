# The installed tree works for another project: find_package(hmcl), hmcl::localization, configs.
add_test(NAME Install.ConsumerProjectBuildsAgainstAMovedInstall
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(Install.ConsumerProjectBuildsAgainstAMovedInstall PROPERTIES
  TIMEOUT 600
  PASS_REGULAR_EXPRESSION "noise_matrix\\[0\\]\\[0\\] 0.15 z_noise_per_m 0.07.*installed tree OK")

# scripts/demo.sh's build progress: Ninja's [n/N] lines become a line per tenth, all into the log.
add_test(NAME DemoScript.BuildProgressPrintsATenthAtATimeAndLogsEverything
         COMMAND bash -c "log=$(mktemp); for i in $(seq 1 58); do echo \"[$i/58] Building CXX object x$i.o\"; echo warning $i; done | bash ${CMAKE_SOURCE_DIR}/scripts/build_progress.sh $log 'demo: ' && echo log lines $(wc -l < $log); rm -f $log")
set_tests_properties(DemoScript.BuildProgressPrintsATenthAtATimeAndLogsEverything PROPERTIES
  PASS_REGULAR_EXPRESSION "^demo:  built 1 of 58 steps \\(0 min 0[0-9] s\\)\ndemo:  built 6 of 58 steps.*demo:  built 53 of 58 steps[^\n]*\ndemo:  built 58 of 58 steps[^\n]*\nlog lines 116\n$")
