# From 6D points to tracked objects (chapter 4.4): clustering, cylinder
# hypotheses, the kernel particle filter per object, safety zones.
vitruvian_module(localize
  SOURCES clustering.cpp cylinder.cpp footprint.cpp heads.cpp object_tracker.cpp safety.cpp localize_config.cpp pipeline.cpp
  DEPS vitruvian::depth vitruvian::optim vitruvian::io tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json ${OpenCV_LIBS}
  TESTS localize_test.cpp
)
