# A project whose "algorithm" library links CLI11 through a helper: configuring it must fail
# with hmcl's layering message (test LayeringCheck.FailsOnAlgorithmLinkingCli11).
cmake_minimum_required(VERSION 3.16)
project(hmcl_layering_fixture NONE)
include(${HMCL_SOURCE_DIR}/cmake/HmclLayering.cmake)
add_library(fake_cli11 INTERFACE)
add_library(CLI11::CLI11 ALIAS fake_cli11)
add_library(fake_helper INTERFACE)
target_link_libraries(fake_helper INTERFACE CLI11::CLI11)
add_library(fake_algorithm INTERFACE)
target_link_libraries(fake_algorithm INTERFACE fake_helper)
add_library(fake_clean INTERFACE)
hmcl_check_layering(TARGETS fake_clean FORBIDDEN CLI11::CLI11)
hmcl_check_layering(TARGETS fake_algorithm FORBIDDEN CLI11::CLI11)
