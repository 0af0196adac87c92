# Monocular upper-body pose tracking (chapter 5): cues, fusion, the KPF tracker.
vitruvian_module(pose
  SOURCES cues.cpp likelihood.cpp body_size.cpp motion_models.cpp tracker.cpp tracker_config.cpp velocity_templates.cpp keypoints.cpp keypoint_init.cpp auto_init.cpp auto_tracker.cpp frame_record.cpp video_run.cpp recovery.cpp skin_learning.cpp mode_refinement.cpp
  DEPS vitruvian::body vitruvian::imaging vitruvian::optim vitruvian::io tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json ${OpenCV_LIBS}
  TESTS pose_test.cpp velocity_templates_test.cpp keypoints_test.cpp keypoint_init_test.cpp auto_tracker_test.cpp tracker_config_test.cpp
)
if(VITRUVIAN_BUILD_TESTS)
  # The tests track rendered sequences.
  target_link_libraries(vitruvian_pose_tests PRIVATE vitruvian::synth vitruvian::evaluation)
endif()
