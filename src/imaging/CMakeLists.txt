# Frame preprocessing for the pose cues (5.3.3): pyramid, derivatives, skin, region sums.
vitruvian_module(imaging
  SOURCES color_constancy.cpp feature_maps.cpp skin.cpp
  DEPS vitruvian::core vitruvian::optim Eigen3::Eigen ${OpenCV_LIBS}
  TESTS imaging_test.cpp
)
