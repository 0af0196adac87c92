# vitruvian_module(NAME SOURCES ... [DEPS ...] [TESTS ...] [BENCHMARKS ...])
#
# Declares the library target vitruvian_NAME (alias vitruvian::NAME) of one module
# under src/NAME, its GoogleTest suite (one executable per module, registered with
# CTest test by test) and its Google Benchmark executable.
function(vitruvian_module name)
  cmake_parse_arguments(M "" "" "SOURCES;DEPS;TESTS;BENCHMARKS" ${ARGN})
  set(target vitruvian_${name})
  if(M_SOURCES)
    add_library(${target} ${M_SOURCES})
    target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR}/src)
    target_link_libraries(${target} PUBLIC ${M_DEPS})
  else()
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE ${PROJECT_SOURCE_DIR}/src)
    target_link_libraries(${target} INTERFACE ${M_DEPS})
  endif()
  add_library(vitruvian::${name} ALIAS ${target})

  if(VITRUVIAN_BUILD_TESTS AND M_TESTS)
    add_executable(${target}_tests ${M_TESTS})
    target_link_libraries(${target}_tests PRIVATE ${target} GTest::gmock GTest::gtest GTest::gtest_main)
    target_compile_definitions(${target}_tests PRIVATE VITRUVIAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    gtest_discover_tests(${target}_tests
      PROPERTIES ENVIRONMENT "VITRUVIAN_DATA=${VITRUVIAN_DATA_DIR}"
      DISCOVERY_TIMEOUT 60)
  endif()
  if(VITRUVIAN_BUILD_BENCHMARKS AND M_BENCHMARKS)
    add_executable(${target}_benchmarks ${M_BENCHMARKS})
    target_link_libraries(${target}_benchmarks PRIVATE ${target} benchmark::benchmark benchmark::benchmark_main)
  endif()
endfunction()
