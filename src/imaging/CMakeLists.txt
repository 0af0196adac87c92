# Frame preprocessing for the pose cues (5.3.3): pyramid, derivatives, skin, region sums.
vitruvian_module(imaging
  SOURCES color_constancy.cpp face_detection.cpp feature_maps.cpp resize.cpp skin.cpp
  DEPS vitruvian::core vitruvian::optim Eigen3::Eigen ${OpenCV_LIBS}
  TESTS imaging_test.cpp
)

# The normalisation's AVX2 build may fuse multiply-adds (see optim's pair sums).
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(feature_maps.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=fast")
endif()
