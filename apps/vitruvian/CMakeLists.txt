add_executable(vitruvian main.cpp bench_command.cpp progress.cpp)
target_link_libraries(vitruvian PRIVATE vitruvian::evaluation vitruvian::io CLI11::CLI11)
if(VITRUVIAN_BUILD_TESTS)
  # The command line's contract: help, JSON output, one-line errors.
  add_test(NAME cli.help COMMAND vitruvian bench optim --help)
  add_test(NAME cli.bad_option COMMAND vitruvian bench optim --threads -3)
  set_tests_properties(cli.bad_option PROPERTIES WILL_FAIL TRUE)
  add_test(NAME cli.bench_optim_quick_json
           COMMAND vitruvian bench optim --quick --json --runs 3 --seeds 1 --particles 50,100
                   --no-progress --out ${CMAKE_CURRENT_BINARY_DIR}/cli-test-out)
  set_tests_properties(cli.bench_optim_quick_json PROPERTIES
    PASS_REGULAR_EXPRESSION "\"levy5\".*\"mean_shift\".*\"kpf_vs_pf\".*\"throughput\"")
endif()
