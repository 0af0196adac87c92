#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "core/data_dir.hpp"
#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "progress.hpp"
#include "synth/corpus.hpp"
#include "synth/scene6d.hpp"

namespace vitruvian::app {

namespace {

struct SynthArgs {
  std::string out = "vitruvian-out/corpus";
  std::string data;
  std::vector<std::string> only;
  std::uint64_t seed = 1;
  int max_frames = 0;
  bool no_png = false, no_mp4 = false, no_progress = false;
  int supersample = 2;
};

int run_corpus(const SynthArgs& a) {
  const std::string data = find_data_dir(a.data);
  if (data.empty())
    std::fprintf(
        stderr,
        "synth: no data folder (--data or VITRUVIAN_DATA): procedural textures, no mocap takes\n");
  auto corpus = synth::standard_corpus(data, a.seed);
  if (!a.only.empty()) {
    std::vector<synth::SequenceSpec> chosen;
    for (const auto& name : a.only) {
      bool found = false;
      for (const auto& s : corpus)
        if (s.name == name) chosen.push_back(s), found = true;
      if (!found) throw OptionError("--only", "no sequence '" + name + "' in the corpus");
    }
    corpus = chosen;
  }
  synth::RenderOptions o;
  o.data_dir = data;
  o.write_png = !a.no_png;
  o.write_mp4 = !a.no_mp4;
  o.supersample = a.supersample;
  Progress progress(!a.no_progress);
  o.progress = [&](const std::string& s, int d, int t) { progress.update(s, d, t); };
  nlohmann::ordered_json index = {
      {"seed", a.seed}, {"data_dir", data}, {"sequences", nlohmann::ordered_json::array()}};
  for (auto spec : corpus) {
    if (a.max_frames > 0)
      spec.max_frames =
          spec.max_frames > 0 ? std::min(spec.max_frames, a.max_frames) : a.max_frames;
    const auto r = synth::render_sequence(spec, a.out, o);
    progress.finish();
    std::printf("%-36s %4d frames  %5.1f s  %s\n", spec.name.c_str(), r.frames, r.seconds,
                spec.description.c_str());
    index["sequences"].push_back({{"name", spec.name},
                                  {"frames", r.frames},
                                  {"description", spec.description},
                                  {"dir", r.dir.string()}});
  }
  io::write_text_file(std::filesystem::path(a.out) / "corpus.json", index.dump(2) + "\n");
  std::printf("Wrote %s\n", (std::filesystem::path(a.out) / "corpus.json").string().c_str());
  return 0;
}

int run_scenes(const SynthArgs& a) {
  const std::string data = find_data_dir(a.data);
  if (data.empty() && a.only.empty())
    std::fprintf(stderr,
                 "synth: no data folder (--data or VITRUVIAN_DATA): no ETH corridor sequence\n");
  auto corpus = synth::standard_localize_corpus(data, a.seed);
  if (!a.only.empty()) {
    std::vector<synth::LocalizeSceneSpec> chosen;
    for (const auto& name : a.only) {
      bool found = false;
      for (const auto& s : corpus)
        if (s.name == name) chosen.push_back(s), found = true;
      if (!found && name == "corridor")
        throw OptionError("--only",
                          "scene 'corridor' needs the ETH trajectories of the data "
                          "folder (--data or VITRUVIAN_DATA)");
      if (!found) throw OptionError("--only", "no scene '" + name + "' in the localization set");
    }
    corpus = chosen;
  }
  make_output_dir(a.out);
  Progress progress(!a.no_progress);
  synth::SceneRenderOptions o;
  o.max_frames = a.max_frames;
  o.progress = [&](const std::string& s, int d, int t) { progress.update(s, d, t); };
  nlohmann::ordered_json index = {{"seed", a.seed}, {"scenes", nlohmann::ordered_json::array()}};
  for (const auto& spec : corpus) {
    const auto dir = synth::render_localize_scene(spec, a.out, o);
    progress.finish();
    std::printf("%-12s %s\n", spec.name.c_str(), spec.description.c_str());
    index["scenes"].push_back(
        {{"name", spec.name}, {"description", spec.description}, {"dir", dir.string()}});
  }
  io::write_text_file(std::filesystem::path(a.out) / "scenes.json", index.dump(2) + "\n");
  std::printf("Wrote %s\n", (std::filesystem::path(a.out) / "scenes.json").string().c_str());
  return 0;
}

}  // namespace

void register_synth(CLI::App& app, Action& action) {
  auto* synth = app.add_subcommand("synth", "Render benchmark sequences with exact ground truth");
  synth->require_subcommand(1);
  auto args = std::make_shared<SynthArgs>();
  auto* corpus = synth->add_subcommand(
      "corpus", "The standard set: A, B, C, clutter, subjects, lighting, mocap");
  corpus->add_option("--out", args->out, "Output folder")->capture_default_str();
  corpus->add_option("--data", args->data,
                     "Data folder (textures, backgrounds, mocap); default $VITRUVIAN_DATA");
  corpus->add_option("--only", args->only, "Render only these sequences (e.g. A,B)")
      ->delimiter(',');
  corpus->add_option("--seed", args->seed, "Seed of the noise and textures")->capture_default_str();
  corpus->add_option("--max-frames", args->max_frames, "Cut every sequence to this many frames")
      ->check(CLI::Range(1, 100000));
  corpus->add_option("--supersample", args->supersample, "Anti-aliasing factor")
      ->capture_default_str()
      ->check(CLI::Range(1, 4));
  corpus->add_flag("--no-png", args->no_png, "Do not write the PNG frames");
  corpus->add_flag("--no-mp4", args->no_mp4, "Do not write the MP4 videos");
  corpus->add_flag("--no-progress", args->no_progress, "No progress bar");
  corpus->callback([&action, args] { action = [args] { return run_corpus(*args); }; });

  auto sargs = std::make_shared<SynthArgs>();
  sargs->out = "vitruvian-out/scenes";
  auto* scenes = synth->add_subcommand(
      "scenes",
      "Localization scenes: robot cell (stereo) and mobile robot (stereo + ToF), with tracks");
  scenes->add_option("--out", sargs->out, "Output folder")->capture_default_str();
  scenes->add_option("--data", sargs->data,
                     "Data folder (ETH trajectories); default $VITRUVIAN_DATA");
  scenes->add_option("--only", sargs->only, "Render only these scenes (e.g. industry1,crossing)")
      ->delimiter(',');
  scenes->add_option("--seed", sargs->seed, "Seed of the noise and textures")
      ->capture_default_str();
  scenes->add_option("--max-frames", sargs->max_frames, "Cut every scene to this many frames")
      ->check(CLI::Range(1, 100000));
  scenes->add_flag("--no-progress", sargs->no_progress, "No progress bar");
  scenes->callback([&action, sargs] { action = [sargs] { return run_scenes(*sargs); }; });
}

}  // namespace vitruvian::app
