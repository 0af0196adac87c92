# libFuzzer targets, one per reader (issue 19): scripts/fuzz.sh builds the
# `fuzz` preset and runs them. Each target is <name>_fuzz with its seed corpus
# in fuzz/corpus/<name>/.
set(VITRUVIAN_FUZZERS model_toml tracker_config localize_config pose_jsonl ground_truth keypoints
    bvh pcd ply pfm depth_png calibration)
add_custom_target(vitruvian_fuzzers)
foreach(name IN LISTS VITRUVIAN_FUZZERS)
  add_executable(${name}_fuzz ${name}_fuzz.cpp)
  target_link_libraries(${name}_fuzz PRIVATE vitruvian::evaluation vitruvian::pose
                        vitruvian::localize vitruvian::depth vitruvian::body vitruvian::io)
  target_compile_definitions(${name}_fuzz PRIVATE VITRUVIAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
  add_dependencies(vitruvian_fuzzers ${name}_fuzz)
endforeach()

# The preset builds in unity batches (the sanitizers make every translation
# unit slow); sources whose file-scope names clash with a neighbour's stay alone.
foreach(source IN ITEMS evaluation/optim_suite.cpp pose/recovery.cpp)
  get_filename_component(dir ${PROJECT_SOURCE_DIR}/src/${source} DIRECTORY)
  set_source_files_properties(${PROJECT_SOURCE_DIR}/src/${source} DIRECTORY ${dir}
                              PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
endforeach()
