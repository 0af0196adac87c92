# Synthetic benchmark sequences with exact ground truth: OpenGL through Mesa's
# OSMesa (llvmpipe), so it renders on machines with no GPU and no display.
find_library(OSMESA_LIBRARY OSMesa REQUIRED)
vitruvian_module(synth
  SOURCES mesh.cpp renderer.cpp figure.cpp gestures.cpp corpus.cpp scene6d.cpp
  DEPS vitruvian::body vitruvian::depth vitruvian::evaluation vitruvian::optim vitruvian::io ${OpenCV_LIBS} ${OSMESA_LIBRARY}
  TESTS synth_test.cpp
)
