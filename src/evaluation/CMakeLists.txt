# Measurements: ground truth, error measures, and the benchmark suites.
vitruvian_module(evaluation
  SOURCES optim_suite.cpp test_functions.cpp ground_truth.cpp pose_errors.cpp keypoint_errors.cpp real_suite.cpp track_suite.cpp localize_metrics.cpp localize_suite.cpp
          localize_real.cpp
  DEPS vitruvian::optim vitruvian::io vitruvian::body vitruvian::pose vitruvian::localize nlohmann_json::nlohmann_json
  TESTS optim_suite_test.cpp test_functions_test.cpp pose_errors_test.cpp keypoint_errors_test.cpp localize_real_test.cpp
        localize_metrics_test.cpp
        ground_truth_test.cpp real_suite_test.cpp
)
