# The articulated upper-body model (5.3.1), cameras, projection, motion files.
vitruvian_module(body
  SOURCES transform.cpp model.cpp kinematics.cpp camera.cpp projection.cpp validity.cpp
          retarget.cpp motion_file.cpp
  DEPS vitruvian::core vitruvian::io Eigen3::Eigen tomlplusplus::tomlplusplus
       nlohmann_json::nlohmann_json ${OpenCV_LIBS}
  TESTS body_test.cpp camera_test.cpp motion_file_test.cpp
)
