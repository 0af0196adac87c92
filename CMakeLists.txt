cmake_minimum_required(VERSION 3.25)
project(vitruvian VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Vision-based person localization and upper-body posture tracking")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(VITRUVIAN_BUILD_TESTS "Build the GoogleTest suites" ON)
option(VITRUVIAN_BUILD_BENCHMARKS "Build the Google Benchmark micro-benchmarks" OFF)
option(VITRUVIAN_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(VITRUVIAN_BUILD_FUZZERS "Build the libFuzzer targets under fuzz/ (clang; preset fuzz)" OFF)
option(VITRUVIAN_NATIVE "Optimise for this machine's CPU (-march=native)" OFF)

if(VITRUVIAN_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(VITRUVIAN_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "VITRUVIAN_BUILD_FUZZERS needs clang (libFuzzer): use the preset fuzz")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(VITRUVIAN_NATIVE)
  add_compile_options(-march=native)
endif()
add_compile_options(-Wall -Wextra -Wpedantic)
# GCC 12's -Wrestrict misfires inside libstdc++'s std::string at -O2 (GCC bug
# 105329): a warning about code that is not ours hides the ones that are.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-restrict)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
if(TARGET NLopt::nlopt_cxx)
  set(VITRUVIAN_NLOPT NLopt::nlopt_cxx)
else()
  set(VITRUVIAN_NLOPT NLopt::nlopt)
endif()
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d video videoio highgui objdetect)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(Threads REQUIRED)

if(VITRUVIAN_BUILD_TESTS)
  enable_testing()
  # The test presets point TMPDIR here: each build's suite has its own
  # temporary folders (two suites at once, release and debug, do not collide).
  file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/test-tmp)
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()
if(VITRUVIAN_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# Data the project did not make itself (../shared/data beside the checkout by default);
# the environment variable VITRUVIAN_DATA overrides it at run time.
set(VITRUVIAN_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Folder of external data sets")

include(cmake/VitruvianModule.cmake)

add_subdirectory(src/core)
add_subdirectory(src/optim)
add_subdirectory(src/io)
add_subdirectory(src/imaging)
add_subdirectory(src/body)
add_subdirectory(src/depth)
add_subdirectory(src/localize)
add_subdirectory(src/evaluation)
add_subdirectory(src/synth)
add_subdirectory(src/pose)
add_subdirectory(apps/vitruvian)

# Code checks: no function in src/ or apps/ over 80 lines (scripts/function_lengths.py);
# no module includes another's detail/ headers (scripts/module_faces.py).
if(VITRUVIAN_BUILD_TESTS)
  find_package(Python3 COMPONENTS Interpreter)
  if(Python3_FOUND)
    add_test(NAME code.function_lengths
             COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/scripts/function_lengths.py --check
                     --allow ${PROJECT_SOURCE_DIR}/scripts/function_lengths.allow)
    add_test(NAME code.module_faces
             COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/scripts/module_faces.py --check)
  endif()
endif()

if(VITRUVIAN_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
