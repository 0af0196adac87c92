# Synthetic benchmark sequences with exact ground truth: OpenGL through Mesa's
# OSMesa (llvmpipe), so it renders on machines with no GPU and no display.
find_library(OSMESA_LIBRARY OSMesa REQUIRED)
# The corpus' scenes and subjects are data (data/*.toml), compiled into the
# library (synth/detail/data.hpp); editing one re-runs CMake.
set(synth_data ${CMAKE_CURRENT_SOURCE_DIR}/data/localize_scenes.toml
               ${CMAKE_CURRENT_SOURCE_DIR}/data/subjects.toml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${synth_data})
file(READ data/localize_scenes.toml VITRUVIAN_LOCALIZE_SCENES_TOML)
file(READ data/subjects.toml VITRUVIAN_SUBJECTS_TOML)
configure_file(data/data.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/synth_data.cpp @ONLY)
vitruvian_module(synth
  SOURCES mesh.cpp renderer.cpp figure.cpp gestures.cpp corpus.cpp scene6d.cpp
          ${CMAKE_CURRENT_BINARY_DIR}/synth_data.cpp
  DEPS vitruvian::body vitruvian::depth vitruvian::evaluation vitruvian::optim vitruvian::io ${OpenCV_LIBS} ${OSMESA_LIBRARY}
  TESTS synth_test.cpp
)
