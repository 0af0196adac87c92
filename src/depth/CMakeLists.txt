# From sensors to 6D point clouds (chapter 4.3): stereo block matching,
# spacetime stereo, time-of-flight filtering, optical flow, ground plane.
vitruvian_module(depth
  SOURCES disparity.cpp block_matcher.cpp spacetime.cpp stereo_rig.cpp point_cloud.cpp tof.cpp
          ground.cpp background_model.cpp cloud_builder.cpp
  DEPS vitruvian::core vitruvian::io Eigen3::Eigen nlohmann_json::nlohmann_json ${OpenCV_LIBS}
  TESTS depth_test.cpp readers_test.cpp
)
