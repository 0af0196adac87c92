// The synthetic corpus' data files (src/synth/data/*.toml), compiled into the
// library by src/synth/CMakeLists.txt so that it renders the same corpus
// wherever it runs. Internal to synth: the scenes and subjects they describe
// are offered by synth/scene6d.hpp and synth/figure.hpp.
#pragma once

#include <string_view>

namespace vitruvian::synth::detail {

extern const std::string_view kLocalizeScenesToml;  ///< data/localize_scenes.toml
extern const std::string_view kSubjectsToml;        ///< data/subjects.toml

}  // namespace vitruvian::synth::detail
