# From 6D points to tracked objects (chapter 4.4): clustering, cylinder
# hypotheses, the kernel particle filter per object, safety zones.
vitruvian_module(localize
  SOURCES clustering.cpp cylinder.cpp object_tracker.cpp safety.cpp
  DEPS vitruvian::depth vitruvian::optim ${OpenCV_LIBS}
  TESTS localize_test.cpp
)
