# The layering check of the top-level CMakeLists must fail when an algorithm library links the
# runtime: configure a fixture project that does, and expect the error naming the chain.
add_test(NAME LayeringCheck.FailsOnAlgorithmLinkingCli11
         COMMAND ${CMAKE_COMMAND} -S ${CMAKE_CURRENT_SOURCE_DIR}/layering_fixture
                 -B ${CMAKE_CURRENT_BINARY_DIR}/layering_fixture -DHMCL_SOURCE_DIR=${HMCL_SOURCE_DIR})
set_tests_properties(LayeringCheck.FailsOnAlgorithmLinkingCli11 PROPERTIES
  PASS_REGULAR_EXPRESSION "algorithm library fake_algorithm links CLI11::CLI11[ \n]+\\(fake_algorithm -> fake_helper -> CLI11::CLI11\\)")
